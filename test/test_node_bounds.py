"""No message can stop a node (issue 15 item 1, D43): a rogue publisher, then a valid stream.

Each node runs as its own process on the session's isolated domain. A rogue publisher in this
process sends the absurd messages of the issue (a 20 kB block with ``sample_rate_hz`` 0.01,
``speed_mps`` 1e12, an angle jump of 1e9 rad between two samples) and others (lengths that
differ from the declared shape, channel and wheel ids of no configured wheel). Every one must
give an ERROR on the node's ``input`` (or wheel) status with the reason; then the valid stream
must still give the right result (the monitor: 2L/2R ERROR and the other wheels OK, as in
test_node_monitor; oor_estimator: the library's profile after one iteration), with no state
for any rogue id, and the node must stop cleanly (exit 0).
"""

from __future__ import annotations

import array
import math
import signal
from pathlib import Path
from typing import Any

import monitor_synth as ms
import numpy as np
from conftest import polywear, start_polywear, wait_for_text
from test_node_monitor import Graph as MonitorGraph
from test_node_oor_estimator import CSV, _blocks, _check, _expected, _params_file, _start, _stop
from test_node_oor_estimator import Graph as EstimatorGraph

ERROR = 2
BAD_WHEELS = ("", "0R", "9" * 20 + "L", "65L")


def _input_messages(statuses: list[Any], name: str) -> list[str]:
    return [s.message for s in statuses if s.name == name and s.level[0] == ERROR]


class _RogueMonitorGraph(MonitorGraph):
    """The monitor test's graph, keeping every status, with an OorProfile publisher."""

    def __init__(self) -> None:
        super().__init__()
        from polywear_msgs.msg import OorProfile

        from polywear_ros.nodes.base import LATCHED_INPUT_QOS

        self.history: list[Any] = []
        self.OorProfile = OorProfile
        self.estimated = self.node.create_publisher(
            OorProfile, "/polywear/oor/estimated", LATCHED_INPUT_QOS
        )

    def _on_diag(self, msg: Any) -> None:
        super()._on_diag(msg)
        self.history.extend(msg.status)


def _rogue_blocks(g: _RogueMonitorGraph) -> list[tuple[Any, str]]:
    """(message, a text its rejection must name)."""
    n = 625  # 8 x 625 float32: the 20 kB block
    out = []
    for field, value, text in [
        ("sample_rate_hz", 0.01, "sample_rate_hz"),
        ("speed_mps", 1e12, "speed_mps"),
        ("samples_per_channel", 10**9, "samples_per_channel"),
        ("samples_per_channel", n + 1, "data"),
        ("distance_m", math.inf, "distance_m"),
    ]:
        msg = g.AxleBoxAcceleration()
        msg.channels = list(ms.CHANNELS)
        msg.sample_rate_hz = ms.RATE_HZ
        msg.samples_per_channel = n
        msg.speed_mps = ms.SPEED_MPS
        msg.distance_m = 0.0
        msg.data = array.array("f", bytes(4 * 8 * n))
        setattr(msg, field, value)
        out.append((msg, text))
    for channel in ("axle0_right_z", "axle99999999999999999999_left_z"):
        msg = g.block(channel, np.zeros(200), 1.0)
        out.append((msg, channel))
    return out


def test_monitor_survives_a_rogue_publisher(ros_env: dict[str, str], tmp_path: Path) -> None:
    bag = ms.write_bag(tmp_path / "bag", duration_s=8.0)
    alert_log = tmp_path / "alerts.jsonl"
    cfg = ms.monitor_config(
        tmp_path / "monitor.yaml", alert_log=str(alert_log), stale_timeout_s=60.0
    )
    log = tmp_path / "monitor.log"
    node = start_polywear(["run", "monitor", "--ros-args", "--params-file", str(cfg)], ros_env, log)
    g: _RogueMonitorGraph | None = None
    try:
        wait_for_text(log, "subscribed to /polywear/axlebox/measured", timeout=60)
        g = _RogueMonitorGraph()
        g.spin_until(
            lambda: (
                g.measured.get_subscription_count() >= 1
                and g.estimated.get_subscription_count() >= 1
            )
        )
        for msg, text in _rogue_blocks(g):
            mark = len(g.history)
            g.measured.publish(msg)
            g.spin_until(
                lambda text=text, mark=mark: any(
                    text in m for m in _input_messages(g.history[mark:], "/monitor: input")
                )
            )
        for wheel in BAD_WHEELS:
            mark = len(g.history)
            profile = g.OorProfile()
            profile.wheel_id = wheel
            profile.runout_m = 0.0
            profile.order_level_db = [0.0] * 40
            g.estimated.publish(profile)
            g.spin_until(
                lambda mark=mark: any(
                    "wheel_id" in m for m in _input_messages(g.history[mark:], "/monitor: input")
                )
            )
        assert max(len(m) for m in _input_messages(g.history, "/monitor: input")) <= 450
        assert node.poll() is None, log.read_text()
        # the valid stream: the alerts of test_node_monitor
        played = polywear(["bag", "play", str(bag), "--rate", "4"], env=ros_env, timeout=90)
        assert played.returncode == 0, played.stderr + played.stdout
        g.spin_until(lambda: set(g.alerts) >= set(ms.WHEELS), timeout=60)
        expected = {w: (ERROR if w in ms.POLYGON_WHEELS else 0) for w in ms.WHEELS}
        assert g.levels() == expected  # and no alert of a rogue id
        assert not any(s.name.endswith(("wheel 0R", "wheel 65L")) for s in g.history)
    finally:
        if g is not None:
            g.close()
        node.send_signal(signal.SIGINT)
        assert node.wait(timeout=30) == 0, log.read_text()
    assert "Traceback" not in log.read_text()


def test_oor_estimator_survives_a_rogue_publisher(ros_env: dict[str, str], tmp_path: Path) -> None:
    params = _params_file(
        tmp_path, tmp_path / "state.npz", initial_profiles=f'["3L={CSV}"]', wheels='["1L"]'
    )
    log = tmp_path / "oor_estimator.log"
    process = _start(ros_env, params, log)
    g = EstimatorGraph()
    try:
        g.connect()
        blocks = _blocks(0.0, 2)
        for wheel in BAD_WHEELS:
            mark = len(g.statuses)
            g.send(wheel, *blocks[0])
            g.spin_until(
                lambda mark=mark: any(
                    "wheel id" in m
                    for m in _input_messages(g.statuses[mark:], "/oor_estimator: input")
                )
            )
        # the angle jump: 1e9 rad between two samples of one block
        phi, w = blocks[0]
        jump = phi.copy()
        jump[50:] += 1e9
        mark = len(g.statuses)
        g.send("1L", jump, w)
        g.wait_status("1L", ERROR, "rolling_angle_rad", after=mark)
        assert process.poll() is None, log.read_text()
        # the valid stream completes the iteration as if nothing had come before it
        for phi, w in blocks:
            g.send("1L", phi, w)
        _check(g.profile("1L", 1), _expected(blocks, np.zeros(4096)), 1)
        assert not {p.wheel_id for p in g.profiles} & set(BAD_WHEELS)
    finally:
        g.close()
        _stop(process, log)
    assert "Traceback" not in log.read_text()
