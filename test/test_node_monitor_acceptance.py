"""Acceptance of the monitor node (issue 6) over a real ROS 2 graph.

Complements test/test_node_monitor.py (late subscriber, kill BEFORE the timeout, STALE at
some point) with the issue's timings and bad input:

- replay at rate 1.0 (``polywear bag play``) of the synthetic bag (test/monitor_synth.py,
  analytic FRF: 0.25 mm order-19 polygon on 2L/2R); every wheel turns STALE within
  ``stale_timeout_s`` + 1 s of the last replayed block (received by this process); the
  monitor is then SIGKILLed and restarted: every wheel's alert comes back unchanged (level,
  reason, run-out, order, limit, source), the log holds every alert published before the kill,
  and new data for 2L leaves STALE to the remembered ERROR.
- bad input published from this process (blocks of the synthetic data, an explicit
  channel_map): a NaN sample, a speed of zero and a negative one, a sample-rate change and a
  channel outside the map each give an ERROR on /diagnostics naming it; the node does not crash
  and the untouched wheels reach their expected levels.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import monitor_synth as ms
import numpy as np
from conftest import start_polywear, wait_for_text
from test_node_monitor import Graph

OK, ERROR, STALE = 0, 2, 3
READY = "subscribed to /polywear/axlebox/measured"
INPUT_STATUS = "/monitor: input"
FIELDS = ("level", "reason", "runout_m", "runout_limit_m", "dominant_order", "source")


class Tap(Graph):
    """:class:`Graph` plus the receive time of every measured block and every input status."""

    def __init__(self) -> None:
        super().__init__()
        from diagnostic_msgs.msg import DiagnosticArray

        from polywear_ros.nodes.base import SAMPLE_QOS, STATUS_QOS

        self.last_block_s = float("nan")
        self.alert_times: dict[str, list[tuple[float, int]]] = {}
        self.input_errors: list[str] = []
        self.node.create_subscription(
            self.AxleBoxAcceleration, "/polywear/axlebox/measured", self._on_block, SAMPLE_QOS
        )
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_input, STATUS_QOS)

    def close(self) -> None:
        if not getattr(self, "_closed", False):
            self._closed = True
            super().close()

    def _on_block(self, _msg: Any) -> None:
        self.last_block_s = time.monotonic()

    def _on_alert(self, msg: Any) -> None:
        super()._on_alert(msg)
        self.alert_times.setdefault(msg.wheel_id, []).append((time.monotonic(), int(msg.level)))

    def _on_input(self, msg: Any) -> None:
        for s in msg.status:
            if s.name == INPUT_STATUS and s.level[0] == ERROR:
                self.input_errors.append(s.message)

    def multi_block(
        self,
        channels: list[str],
        data: np.ndarray,
        stamp_s: float,
        speed_mps: float = ms.SPEED_MPS,
        rate_hz: float = ms.RATE_HZ,
    ) -> Any:
        msg = self.block(channels[0], data[0], stamp_s)
        msg.channels = channels
        msg.samples_per_channel = data.shape[1]
        msg.data = data.astype(np.float32).ravel().tolist()
        msg.speed_mps = float(speed_mps)
        msg.sample_rate_hz = float(rate_hz)
        return msg


def polywear_cmd() -> list[str]:
    """The polywear CLI as a command line (as :func:`conftest.polywear` runs it)."""
    return [sys.executable, "-m", "polywear_ros.cli.main"]


def _start(env: dict[str, str], cfg: Path, log: Path) -> subprocess.Popen[bytes]:
    process = start_polywear(["run", "monitor", "--ros-args", "--params-file", str(cfg)], env, log)
    wait_for_text(log, READY, timeout=60)
    return process


def _stop(node: subprocess.Popen[bytes], log: Path) -> None:
    if node.poll() is None:
        node.send_signal(signal.SIGINT)
    assert node.wait(timeout=30) in (0, -signal.SIGKILL), log.read_text()


def _expected(wheel: str) -> int:
    return ERROR if wheel in ms.POLYGON_WHEELS else OK


def test_stale_after_replay_and_state_survives_kill(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    timeout_s = 4.0
    bag = ms.write_bag(tmp_path / "bag", duration_s=8.0)
    alert_log = tmp_path / "alerts.jsonl"
    cfg = ms.monitor_config(
        tmp_path / "monitor.yaml",
        alert_log=str(alert_log),
        stale_timeout_s=timeout_s,
        alert_period_s=1000.0,
    )
    log1, log2 = tmp_path / "monitor1.log", tmp_path / "monitor2.log"
    node = _start(ros_env, cfg, log1)
    tap = Tap()
    try:
        tap.spin_until(lambda: tap.node.count_publishers("/polywear/alerts") >= 1)
        player = subprocess.Popen(  # replay at rate 1.0 while this process listens
            [*polywear_cmd(), "bag", "play", str(bag), "--rate", "1"],
            env=ros_env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
        )
        tap.spin_until(lambda: player.poll() is not None, timeout=60)
        assert player.returncode == 0, player.stdout.read() if player.stdout else ""
        tap.spin_until(
            lambda: set(tap.levels().values()) == {STALE} and set(tap.alerts) == set(ms.WHEELS),
            timeout=timeout_s + 10,
        )
        stale_after = {
            w: min(t for t, lv in ts if lv == STALE) - tap.last_block_s
            for w, ts in tap.alert_times.items()
        }
        print(
            f"\n[stale] timeout {timeout_s:g} s; STALE after the last replayed block: "
            + ", ".join(f"{w} {d:.2f} s" for w, d in sorted(stale_after.items()))
        )
        # not before the timeout either: every block restarts the clock, not only estimates
        assert all(timeout_s - 0.3 <= d <= timeout_s + 1.0 for d in stale_after.values()), (
            stale_after
        )
        data_levels = {
            w: [
                json.loads(x)
                for x in alert_log.read_text().splitlines()
                if json.loads(x)["wheel_id"] == w
            ][-1]["data_level"]
            for w in ms.WHEELS
        }
        assert data_levels == {w: _expected(w) for w in ms.WHEELS}
        before = {w: {f: getattr(a, f) for f in FIELDS} for w, a in tap.alerts.items()}
        published = sum(len(ts) for ts in tap.alert_times.values())
        tap.close()

        node.send_signal(signal.SIGKILL)
        node.wait(timeout=10)
        logged = [json.loads(x) for x in alert_log.read_text().splitlines() if x]
        assert len(logged) >= published, (len(logged), published)
        node = _start(ros_env, cfg, log2)
        tap = Tap()
        tap.spin_until(lambda: set(tap.alerts) == set(ms.WHEELS))
        after = {w: {f: getattr(a, f) for f in FIELDS} for w, a in tap.alerts.items()}
        assert after == before
        # new data for 2L: it leaves STALE to the level it had before (ERROR, hysteresis kept)
        tap.spin_until(lambda: tap.measured.get_subscription_count() >= 1)
        settle = time.monotonic() + 1.5  # let the node's reader match ours too (volatile QoS)
        tap.spin_until(lambda: time.monotonic() > settle)
        data = ms.acceleration(4.0)
        ch = ms.CHANNELS.index("axle2_left_z")
        per = round(ms.BLOCK_S * ms.RATE_HZ)
        for k in range(data.shape[1] // per):
            tap.measured.publish(
                tap.block("axle2_left_z", data[ch, k * per : (k + 1) * per], 500.0 + k * ms.BLOCK_S)
            )
            tap.executor.spin_once(timeout_sec=0.01)
        tap.spin_until(lambda: tap.levels().get("2L") == ERROR)
        assert tap.alerts["2L"].runout_m > 0.2e-3
    finally:
        tap.close()
        _stop(node, log2 if log2.exists() else log1)


def test_bad_input_is_an_error_naming_it_and_spares_the_other_wheels(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    mapping = [f"{c}={w}" for c, w in zip(ms.CHANNELS, ms.WHEELS, strict=True)]
    cfg = ms.monitor_config(tmp_path / "monitor.yaml", stale_timeout_s=300.0, alert_period_s=1000.0)
    # the channel map as a YAML list (monitor_config writes scalars only)
    cfg.write_text(cfg.read_text() + "    channel_map: " + json.dumps(mapping) + "\n")
    log = tmp_path / "monitor.log"
    node = _start(ros_env, cfg, log)
    tap = Tap()
    try:
        tap.spin_until(
            lambda: (
                tap.measured.get_subscription_count() >= 1
                and tap.node.count_publishers("/polywear/alerts") >= 1
            )
        )
        settle = time.monotonic() + 1.5  # let the node's reader match ours too (volatile QoS)
        tap.spin_until(lambda: time.monotonic() > settle)
        data = ms.acceleration(6.0)
        per = round(ms.BLOCK_S * ms.RATE_HZ)
        good = list(ms.CHANNELS[2:7])  # 2L 2R 3L 3R 4L: never touched
        idx = [ms.CHANNELS.index(c) for c in good]
        n_blocks = data.shape[1] // per
        for k in range(n_blocks):
            t = k * ms.BLOCK_S
            seg = data[:, k * per : (k + 1) * per]
            tap.measured.publish(tap.multi_block(good, seg[idx], t))
            if k == 5:  # 1L: a NaN sample
                bad = seg[[0]].copy()
                bad[0, 17] = np.nan
                tap.measured.publish(tap.multi_block(["axle1_left_z"], bad, t))
            if k == 6:  # 1R: zero speed, then negative speed
                tap.measured.publish(tap.multi_block(["axle1_right_z"], seg[[1]], t, 0.0))
            if k == 7:
                tap.measured.publish(tap.multi_block(["axle1_right_z"], seg[[1]], t, -5.0))
            if k in (8, 9):  # 4R: a block at 2 kHz, then one at 4 kHz
                rate = ms.RATE_HZ * (1 if k == 8 else 2)
                tap.measured.publish(tap.multi_block(["axle4_right_z"], seg[[7]], t, rate_hz=rate))
            if k == 10:  # a channel outside the channel_map
                tap.measured.publish(tap.multi_block(["axle9_left_z"], seg[[0]], t))
            tap.executor.spin_once(timeout_sec=0.02)

        def seen(*words: str) -> bool:
            return any(all(w in m for w in words) for m in tap.input_errors)

        tap.spin_until(
            lambda: (
                seen("axle1_left_z", "nan")
                and seen("speed_mps", "0.0")
                and seen("speed_mps", "-5.0")
                and seen("axle4_right_z", "sample rate")
                and seen("axle9_left_z", "channel_map")
                and {"2L", "2R", "3L", "3R", "4L"} <= set(tap.alerts)
            ),
            timeout=60,
        )
        print(
            "\n[bad input] ERRORs on /diagnostics "
            + INPUT_STATUS
            + ":\n  "
            + "\n  ".join(dict.fromkeys(tap.input_errors))
        )
        for w in ("2L", "2R", "3L", "3R", "4L"):
            assert int(tap.alerts[w].level) == _expected(w), (w, tap.levels())
        assert set(tap.alerts) <= {"2L", "2R", "3L", "3R", "4L"}
        assert node.poll() is None, log.read_text()
    finally:
        _stop(node, log)  # before this process's publishers go away
        tap.close()
    text = log.read_text()
    assert "Traceback" not in text, text
