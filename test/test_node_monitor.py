"""Node monitor over a real ROS 2 graph: a replayed bag in, latched alerts and diagnostics out.

The node runs as a separate process (``polywear run monitor --ros-args --params-file ...``) with
the analytic FRF of the synthetic bag (test/monitor_synth.py: 0.25 mm 19th-order polygon on 2L
and 2R); ``polywear bag play`` replays the bag into it. A late subscriber to /polywear/alerts
(transient local) must get every wheel's alert with the right level; after SIGKILL and a restart
the alert log's state must give the same levels before any new data; then, without data, every
wheel must turn STALE (alert and /diagnostics).
"""

from __future__ import annotations

import json
import signal
import subprocess
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import monitor_synth as ms
import numpy as np
import pytest
from conftest import polywear, start_polywear, wait_for_text

STALE_TIMEOUT_S = 15.0
OK, ERROR, STALE = 0, 2, 3
READY = "subscribed to /polywear/axlebox/measured"


class Graph:
    """This test process's side: a late alert subscriber, /diagnostics and comparison taps."""

    def __init__(self) -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from polywear_msgs.msg import AccelerationComparison, AxleBoxAcceleration, ReprofilingAlert
        from rclpy.executors import SingleThreadedExecutor

        from polywear_ros.nodes.base import ALERT_QOS, SAMPLE_QOS, STATUS_QOS

        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("monitor_test", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.alerts: dict[str, Any] = {}
        self.statuses: dict[str, Any] = {}
        self.comparisons: list[Any] = []
        self.AxleBoxAcceleration = AxleBoxAcceleration
        self.node.create_subscription(
            ReprofilingAlert, "/polywear/alerts", self._on_alert, ALERT_QOS
        )
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, STATUS_QOS)
        self.node.create_subscription(
            AccelerationComparison, "/polywear/comparison", self.comparisons.append, SAMPLE_QOS
        )
        self.measured = self.node.create_publisher(
            AxleBoxAcceleration, "/polywear/axlebox/measured", SAMPLE_QOS
        )
        self.simulated = self.node.create_publisher(
            AxleBoxAcceleration, "/polywear/axlebox/simulated", SAMPLE_QOS
        )

    def _on_alert(self, msg: Any) -> None:
        self.alerts[msg.wheel_id] = msg

    def _on_diag(self, msg: Any) -> None:
        for s in msg.status:
            self.statuses[s.name] = s

    def spin_until(self, condition: Callable[[], bool], timeout: float = 30.0) -> None:
        deadline = time.monotonic() + timeout
        while not condition():
            assert time.monotonic() < deadline, f"timed out; alerts {self.levels()}"
            self.executor.spin_once(timeout_sec=0.05)

    def levels(self) -> dict[str, int]:
        return {w: int(a.level) for w, a in self.alerts.items()}

    def block(self, channel: str, data: np.ndarray, stamp_s: float) -> Any:
        msg = self.AxleBoxAcceleration()
        msg.header.stamp.sec = int(stamp_s)
        msg.header.stamp.nanosec = round((stamp_s % 1) * 1e9)
        msg.channels = [channel]
        msg.sample_rate_hz = ms.RATE_HZ
        msg.samples_per_channel = data.size
        msg.data = data.astype(np.float32).tolist()
        msg.speed_mps = ms.SPEED_MPS
        msg.distance_m = float("nan")
        return msg

    def close(self) -> None:
        self.node.destroy_node()
        self.context.try_shutdown()


def _expected() -> dict[str, int]:
    return {w: (ERROR if w in ms.POLYGON_WHEELS else OK) for w in ms.WHEELS}


def _start(env: dict[str, str], cfg: Path, log: Path) -> subprocess.Popen[bytes]:
    process = start_polywear(["run", "monitor", "--ros-args", "--params-file", str(cfg)], env, log)
    wait_for_text(log, READY, timeout=60)
    return process


def _logged_wheels(path: Path) -> set[str]:
    if not path.exists():
        return set()
    return {json.loads(line)["wheel_id"] for line in path.read_text().splitlines() if line}


def test_alerts_latched_survive_kill_and_go_stale(ros_env: dict[str, str], tmp_path: Path) -> None:
    bag = ms.write_bag(tmp_path / "bag", duration_s=8.0)
    alert_log = tmp_path / "alerts.jsonl"
    cfg = ms.monitor_config(
        tmp_path / "monitor.yaml",
        alert_log=str(alert_log),
        stale_timeout_s=STALE_TIMEOUT_S,
        alert_period_s=1.0,
        comparison_window_s=0.5,
    )
    log1, log2 = tmp_path / "monitor1.log", tmp_path / "monitor2.log"
    node = _start(ros_env, cfg, log1)
    graph: Graph | None = None
    try:
        played = polywear(["bag", "play", str(bag), "--rate", "4"], env=ros_env, timeout=90)
        assert played.returncode == 0, played.stderr + played.stdout
        deadline = time.monotonic() + 30
        while _logged_wheels(alert_log) != set(ms.WHEELS):
            assert time.monotonic() < deadline, log1.read_text()
            time.sleep(0.1)
        # a late subscriber gets every wheel's latched alert
        graph = g = Graph()
        g.spin_until(lambda: set(g.alerts) == set(ms.WHEELS))
        assert g.levels() == _expected()
        a2l = g.alerts["2L"]
        assert a2l.runout_m == pytest.approx(ms.POLYGON_RUNOUT_M, rel=0.05)
        assert a2l.dominant_order == 19
        assert a2l.runout_limit_m == pytest.approx(0.2e-3)
        g.spin_until(lambda: "/monitor: wheel 2L" in g.statuses)
        status = g.statuses["/monitor: wheel 2L"]
        assert status.level[0] == ERROR
        assert {kv.key for kv in status.values} >= {
            "runout_m",
            "dominant_order",
            "distance_to_limit_m",
        }
        # measured against simulated on one channel at the same speed
        rng = np.random.default_rng(5)
        g.spin_until(
            lambda: (
                g.simulated.get_subscription_count() >= 1
                and g.measured.get_subscription_count() >= 1
            )
        )
        for k in range(6):
            g.measured.publish(g.block("cmp_z", rng.standard_normal(200), 50 + k / 10))
            g.simulated.publish(g.block("cmp_z", rng.standard_normal(200), 50 + k / 10))
        g.spin_until(lambda: any(c.channel == "cmp_z" for c in g.comparisons))
        comp = next(c for c in g.comparisons if c.channel == "cmp_z")
        assert comp.measured_rms_mps2 == pytest.approx(1.0, rel=0.2)
        assert len(comp.band_center_hz) == len(comp.measured_band_db) > 5
        g.close()
        graph = None

        # SIGKILL: nothing is lost; the restarted node republishes the logged states
        node.send_signal(signal.SIGKILL)
        node.wait(timeout=10)
        killed_at = time.monotonic()
        node = _start(ros_env, cfg, log2)
        assert "8 wheel state(s) restored" in log2.read_text()
        graph = g = Graph()
        g.spin_until(lambda: set(g.alerts) == set(ms.WHEELS))
        # before any new data and before the STALE timeout: the same levels as before the kill
        assert time.monotonic() - killed_at < STALE_TIMEOUT_S - 2, "restart slower than the test"
        assert g.levels() == _expected()
        # no new data: every wheel turns STALE, alert and diagnostics
        g.spin_until(lambda: set(g.levels().values()) == {STALE}, timeout=STALE_TIMEOUT_S + 15)
        g.spin_until(
            lambda: (
                g.statuses.get("/monitor: wheel 2R") is not None
                and g.statuses["/monitor: wheel 2R"].level[0] == STALE
            )
        )
        assert "STALE" in log2.read_text()
    finally:
        if graph is not None:
            graph.close()
        node.send_signal(signal.SIGINT)
        assert node.wait(timeout=30) == 0, log2.read_text() if log2.exists() else ""


def _encoder_reaches_pipeline(node_factory: Callable[..., Any], input_status: str) -> None:
    """Publish JointStates on the encoder topic; the node's pipeline must buffer them."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from sensor_msgs.msg import JointState

    from polywear_ros.io.typestore import ENCODER_TOPIC
    from polywear_ros.nodes.base import SAMPLE_QOS

    context = rclpy.Context()
    rclpy.init(context=context, args=[])
    executor = SingleThreadedExecutor(context=context)
    node = node_factory(context)
    tap = rclpy.create_node("encoder_test", context=context)
    try:
        executor.add_node(node)
        executor.add_node(tap)
        pub = tap.create_publisher(JointState, ENCODER_TOPIC, SAMPLE_QOS)
        deadline = time.monotonic() + 30
        while pub.get_subscription_count() < 1:
            assert time.monotonic() < deadline, "the node did not subscribe to the encoder topic"
            executor.spin_once(timeout_sec=0.05)
        for k in range(5):
            msg = JointState()
            msg.header.stamp.sec = 100
            msg.header.stamp.nanosec = k * 10_000_000
            # axle2 by the naming rule, axle3_joint too; "door" is no axle: ignored
            msg.name = ["axle2", "axle3_joint", "door"]
            msg.position = [0.3 * k, 0.31 * k, 1.0]
            pub.publish(msg)
        bad = JointState()
        bad.name = ["axle1", "axle4"]
        bad.position = [1.0]  # one angle for two joints: rejected, the node goes on
        pub.publish(bad)
        pipeline = node.pipeline
        while len(pipeline.encoders._t.get(3, ())) < 5:
            assert time.monotonic() < deadline, pipeline.encoders.axles()
            executor.spin_once(timeout_sec=0.05)
        assert pipeline.encoders.axles() == (2, 3)
        assert list(pipeline.encoders._t[2]) == pytest.approx([100 + 0.01 * k for k in range(5)])
        assert list(pipeline.encoders._phi[3]) == pytest.approx([0.31 * k for k in range(5)])
        while node.health.level(input_status) != ERROR:
            assert time.monotonic() < deadline, "the bad JointState was not reported"
            executor.spin_once(timeout_sec=0.05)
    finally:
        executor.shutdown()
        node.on_shutdown()
        node.destroy_node()
        tap.destroy_node()
        context.try_shutdown()


def test_encoder_joint_states_reach_the_pipeline(ros_env: dict[str, str]) -> None:
    from rclpy.parameter import Parameter

    from polywear_ros.nodes.monitor import MonitorNode

    _encoder_reaches_pipeline(
        lambda context: MonitorNode(
            context=context,
            parameter_overrides=[Parameter("frf_kind", Parameter.Type.STRING, "analytic_sdof")],
        ),
        "input",  # the task of the "/monitor: input" status
    )


def test_channel_faults_on_diagnostics(ros_env: dict[str, str], tmp_path: Path) -> None:
    """A frozen channel: ERROR on "/monitor: channel <channel>", its wheel STALE with the reason."""
    cfg = ms.monitor_config(tmp_path / "monitor.yaml", stale_timeout_s=600.0)
    log = tmp_path / "monitor.log"
    node = _start(ros_env, cfg, log)
    graph: Graph | None = None
    try:
        graph = g = Graph()
        g.spin_until(lambda: g.measured.get_subscription_count() >= 1)
        per = round(ms.BLOCK_S * ms.RATE_HZ)
        data = ms.acceleration(1.0)
        data[4] = 0.75  # axle3_left_z frozen at 0.75 m/s^2
        for k in range(data.shape[1] // per):
            msg = g.block("x", data[0, :per], k * ms.BLOCK_S)
            msg.channels = list(ms.CHANNELS)
            msg.data = data[:, k * per : (k + 1) * per].astype(np.float32).ravel().tolist()
            msg.samples_per_channel = per
            g.measured.publish(msg)
        frozen, clean = "/monitor: channel axle3_left_z", "/monitor: channel axle1_left_z"
        g.spin_until(lambda: frozen in g.statuses and clean in g.statuses)
        status = g.statuses[frozen]
        assert status.level[0] == ERROR
        assert status.message.startswith("ERROR: frozen (left out")
        assert {kv.key for kv in status.values} == {"frozen", "frozen_action"}
        assert g.statuses[clean].level[0] == OK
        g.spin_until(lambda: "3L" in g.alerts)
        assert int(g.alerts["3L"].level) == STALE
        assert "axle3_left_z" in g.alerts["3L"].reason
        assert "frozen" in g.alerts["3L"].reason
        g.spin_until(lambda: "/monitor: wheel 3L" in g.statuses)
        assert g.statuses["/monitor: wheel 3L"].level[0] == STALE
        g.spin_until(lambda: "channel axle3_left_z: frozen" in log.read_text())
    finally:
        if graph is not None:
            graph.close()
        node.send_signal(signal.SIGINT)
        assert node.wait(timeout=30) == 0, log.read_text()
