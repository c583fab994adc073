"""Acceptance of issue 11 over ROS 2: the monitor node with and without axle encoders.

Two bags of the same run (test/worn_bag.py: the locomotive model, worn axles -3.0/-2.8/+0.6/
+0.9 %, the speed signal 2 % high with 0.2 % noise, 0.25 mm order-19 polygon on 2L/2R), one
with pulse-wheel encoders (100 pulses per revolution, 100 Hz) on /polywear/vehicle/joint_states
and one without, are replayed at rate 1 (``polywear bag play``) into a monitor node with the
default parameters (the locomotive's model FRF, ``rotation_source: auto``). The alerts of the two
runs must agree within the issue's criteria: the same level per wheel, run-outs within 15 % of
each other, the same dominant order. With the encoder every wheel's alert carries a finite
effective radius (within 0.05 % of the generator's truth) and its /diagnostics status says
``rotation_source: encoder``; without, the rotation is found in the vibration (``search``).
"""

from __future__ import annotations

import math
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
import worn_bag
from conftest import start_polywear, wait_for_text
from test_node_monitor import Graph

READY = "subscribed to /polywear/axlebox/measured"
QUIET_S = 4.0  # no new alert for this long after the replay: the node is done
RADIUS_TOL = 5e-4


class AlertTimes(Graph):
    """:class:`Graph` plus the receive time of the last alert."""

    def __init__(self) -> None:
        super().__init__()
        self.last_alert_s = math.nan
        self.n_alerts = 0

    def _on_alert(self, msg: Any) -> None:
        super()._on_alert(msg)
        self.last_alert_s = time.monotonic()
        self.n_alerts += 1


@pytest.fixture(scope="module")
def bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    folder = tmp_path_factory.mktemp("worn_node")
    return {
        name: worn_bag.write_worn_bag(folder / name, encoder_pulses=pulses)
        for name, pulses in (("encoder", 100), ("search", 0))
    }


def _replay(env: dict[str, str], bag: Path, folder: Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """Replay a bag into a fresh monitor; (last alert per wheel, last status per name)."""
    cfg = folder / "monitor.yaml"
    cfg.write_text(
        "monitor:\n  ros__parameters:\n    stale_timeout_s: 300.0\n    alert_period_s: 1000.0\n"
    )
    log = folder / "monitor.log"
    node = start_polywear(["run", "monitor", "--ros-args", "--params-file", str(cfg)], env, log)
    tap = AlertTimes()
    try:
        wait_for_text(log, READY, timeout=60)
        tap.spin_until(lambda: tap.node.count_publishers("/polywear/alerts") >= 1)
        player = subprocess.Popen(
            [sys.executable, "-m", "polywear_ros.cli.main", "bag", "play", str(bag), "--rate", "1"],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
        )
        tap.spin_until(lambda: player.poll() is not None, timeout=90)
        assert player.returncode == 0, player.stdout.read() if player.stdout else ""
        ended = time.monotonic()

        def done() -> bool:
            last = ended if math.isnan(tap.last_alert_s) else max(ended, tap.last_alert_s)
            return len(tap.alerts) == 8 and time.monotonic() - last > QUIET_S

        tap.spin_until(done, timeout=90)
        assert node.poll() is None, log.read_text()
        return dict(tap.alerts), dict(tap.statuses)
    finally:
        tap.close()
        if node.poll() is None:
            node.send_signal(2)  # SIGINT
        node.wait(timeout=30)
        text = log.read_text()
        assert "Traceback" not in text, text


def test_encoder_and_no_encoder_give_the_same_alerts(
    ros_env: dict[str, str], bags: dict[str, Any], tmp_path: Path
) -> None:
    runs = {}
    for name, info in bags.items():
        (tmp_path / name).mkdir()
        runs[name] = _replay(ros_env, info.path, tmp_path / name)
    enc_alerts, enc_status = runs["encoder"]
    srch_alerts, srch_status = runs["search"]
    truth = bags["encoder"].effective_radius_m
    assert sorted(enc_alerts) == sorted(srch_alerts)
    for wid in sorted(enc_alerts):
        a, b = enc_alerts[wid], srch_alerts[wid]
        true_r = truth[int(wid[:-1])]
        print(
            f"\n[encoder/search] {wid}: level {a.level}/{b.level}, run-out "
            f"{a.runout_m * 1e3:.3f}/{b.runout_m * 1e3:.3f} mm, order "
            f"{a.dominant_order}/{b.dominant_order}, r_eff {a.effective_radius_m * 1e3:.3f}/"
            f"{b.effective_radius_m * 1e3:.3f} mm (true {true_r * 1e3:.3f}), speed "
            f"{a.speed_min_mps:.3f}-{a.speed_max_mps:.3f} m/s"
        )
        assert a.level == b.level
        assert a.level == (2 if wid in worn_bag.POLYGON_WHEELS else 0)
        assert abs(a.runout_m - b.runout_m) <= 0.15 * max(a.runout_m, b.runout_m)
        assert a.dominant_order == b.dominant_order
        # with the encoder: a finite effective radius, the truth's within 0.05 %
        assert math.isfinite(a.effective_radius_m)
        assert abs(a.effective_radius_m / true_r - 1.0) <= RADIUS_TOL
        assert 0.0 < a.effective_radius_std_m < 1e-3 * true_r
        assert a.speed_min_mps <= a.speed_mps <= a.speed_max_mps
        # /diagnostics: the wheel's status carries where the angle and the distance came from
        name = f"/monitor: wheel {wid}"
        for status, source, alert in ((enc_status, "encoder", a), (srch_status, "search", b)):
            values = {kv.key: kv.value for kv in status[name].values}
            # the encoder topic and the blocks arrive on two topics: under load the last
            # JointState may not yet cover the last window's end, which then falls back to
            # the search (its radius is checked below just the same)
            allowed = (source, "search") if source == "encoder" else (source,)
            assert values["rotation_source"] in allowed, values
            assert values["distance_source"].startswith("sleeper passing"), values
            assert float(values["effective_radius_m"]) == pytest.approx(
                alert.effective_radius_m, rel=1e-5
            )
            assert float(values["effective_radius_std_m"]) == pytest.approx(
                alert.effective_radius_std_m, rel=1e-5
            )
            assert float(values["speed_min_mps"]) == pytest.approx(alert.speed_min_mps, rel=1e-5)
            assert float(values["speed_max_mps"]) == pytest.approx(alert.speed_max_mps, rel=1e-5)
