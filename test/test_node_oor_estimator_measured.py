"""Node oor_estimator, measured mode, over a real ROS 2 graph: a replayed bag in, OorProfiles out.

The synthetic bag of test/monitor_synth.py (analytic SDOF FRF applied to a known OOR: 0.25 mm
19th-order polygon on 2L and 2R, healthy other wheels) is replayed by ``polywear bag play`` into
``polywear run oor_estimator`` (mode measured, frf_kind analytic_sdof, the bag's own FRF). This
process listens on /polywear/oor/estimated: every wheel must get estimated profiles (source
``estimated``, increasing iteration), 2L/2R with a run-out within 5 % of 0.25 mm and dominant
order 19, the others well below the limit. A block with a NaN sample turns the wheel ERROR on
/diagnostics and the node goes on; a block without speed takes the /polywear/vehicle/speed value.
"""

from __future__ import annotations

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

READY = "publishing /polywear/oor/estimated"
ERROR = 2


def _params(path: Path, **extra: object) -> Path:
    lines = [
        "oor_estimator:",
        "  ros__parameters:",
        "    mode: measured",
        "    frf_kind: analytic_sdof",
        f"    frf_f0_hz: {ms.F0_HZ}",
        f"    frf_zeta: {ms.ZETA}",
    ]
    lines += [f"    {k}: {v}" for k, v in extra.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


class Graph:
    """This test process's side: OorProfile and /diagnostics taps, block and speed publishers."""

    def __init__(self) -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import TwistStamped
        from polywear_msgs.msg import AxleBoxAcceleration, OorProfile
        from rclpy.executors import SingleThreadedExecutor

        from polywear_ros.nodes.base import SAMPLE_QOS, STATUS_QOS
        from polywear_ros.nodes.oor_estimator import OOR_QOS

        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("oor_estimator_measured_test", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.profiles: list[Any] = []
        self.statuses: dict[str, Any] = {}
        self.AxleBoxAcceleration = AxleBoxAcceleration
        self.TwistStamped = TwistStamped
        self.node.create_subscription(
            OorProfile, "/polywear/oor/estimated", self.profiles.append, OOR_QOS
        )
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, STATUS_QOS)
        self.blocks = self.node.create_publisher(
            AxleBoxAcceleration, "/polywear/axlebox/measured", SAMPLE_QOS
        )
        self.speed = self.node.create_publisher(TwistStamped, "/polywear/vehicle/speed", SAMPLE_QOS)

    def _on_diag(self, msg: Any) -> None:
        for s in msg.status:
            self.statuses[s.name] = s

    def spin_until(self, condition: Callable[[], bool], timeout: float = 30.0) -> None:
        deadline = time.monotonic() + timeout
        while not condition():
            assert time.monotonic() < deadline, f"timed out; {len(self.profiles)} profiles"
            self.executor.spin_once(timeout_sec=0.05)

    def latest(self) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for p in self.profiles:
            out[p.wheel_id] = p
        return out

    def block(self, data: np.ndarray, stamp_s: float, speed: float) -> Any:
        msg = self.AxleBoxAcceleration()
        msg.header.stamp.sec = int(stamp_s)
        msg.header.stamp.nanosec = round((stamp_s % 1) * 1e9)
        msg.channels = ["axle2_left_z"]
        msg.sample_rate_hz = ms.RATE_HZ
        msg.samples_per_channel = data.size
        msg.data = data.astype(np.float32).tolist()
        msg.speed_mps = speed
        msg.distance_m = float("nan")
        return msg

    def close(self) -> None:
        self.node.destroy_node()
        self.context.try_shutdown()


def _stop(process: subprocess.Popen[bytes], log: Path) -> None:
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=30) == 0, log.read_text()


def test_replayed_bag_gives_estimated_profiles(ros_env: dict[str, str], tmp_path: Path) -> None:
    bag = ms.write_bag(tmp_path / "bag", duration_s=8.0)
    params = _params(tmp_path / "oor_estimator.yaml")
    log = tmp_path / "oor_estimator.log"
    node = start_polywear(
        ["run", "oor_estimator", "--ros-args", "--params-file", str(params)], ros_env, log
    )
    graph: Graph | None = None
    try:
        wait_for_text(log, READY, timeout=60)
        graph = g = Graph()  # transient local: a subscriber from before the replay gets all
        played = polywear(["bag", "play", str(bag), "--rate", "4"], env=ros_env, timeout=90)
        assert played.returncode == 0, played.stderr + played.stdout
        # 8 s at 19.44 m/s is 39.6 revolutions: estimates at 16, 24, 32 revolutions
        g.spin_until(
            lambda: all(sum(p.wheel_id == w for p in g.profiles) >= 3 for w in ms.WHEELS),
            timeout=60,
        )
        latest = g.latest()
        assert set(latest) == set(ms.WHEELS)
        for wheel, msg in latest.items():
            assert msg.source == "estimated"
            assert len(msg.radius_deviation_m) == 4096
            assert len(msg.order_level_db) == 40
            assert msg.nominal_radius_m == pytest.approx(ms.RADIUS_M)
            assert np.isfinite(msg.distance_m)
            if wheel in ms.POLYGON_WHEELS:
                assert msg.runout_m == pytest.approx(ms.POLYGON_RUNOUT_M, rel=0.05), wheel
                assert msg.dominant_order == 19, wheel
                assert msg.order_level_db[18] == pytest.approx(
                    ms.expected_dominant_level_db(wheel), abs=0.5
                )
            else:
                assert msg.runout_m < 0.5 * ms.POLYGON_RUNOUT_M, wheel
        iterations = [p.iteration for p in g.profiles if p.wheel_id == "2L"]
        assert iterations == list(range(1, len(iterations) + 1))
        g.spin_until(lambda: "/oor_estimator: wheel 2L" in g.statuses)
        assert g.statuses["/oor_estimator: wheel 2L"].level[0] == 0

        # a NaN sample: the wheel's status turns ERROR, the node goes on
        t0 = 1000.0
        bad = np.zeros(200)
        bad[7] = np.nan
        g.blocks.publish(g.block(bad, t0, ms.SPEED_MPS))
        g.spin_until(
            lambda: (
                g.statuses.get("/oor_estimator: wheel 2L") is not None
                and g.statuses["/oor_estimator: wheel 2L"].level[0] == ERROR
            )
        )
        assert "sample 7" in g.statuses["/oor_estimator: wheel 2L"].message
        # blocks without speed use /polywear/vehicle/speed: 2L is estimated again from them
        speed = g.TwistStamped()
        speed.twist.linear.x = ms.SPEED_MPS
        g.speed.publish(speed)
        time.sleep(0.5)
        n_before = len(g.profiles)
        data = ms.acceleration(4.0)[ms.WHEELS.index("2L")]
        per = round(ms.BLOCK_S * ms.RATE_HZ)
        for k in range(data.size // per):
            g.blocks.publish(
                g.block(data[k * per : (k + 1) * per], t0 + 1 + k * ms.BLOCK_S, float("nan"))
            )
        g.spin_until(lambda: len(g.profiles) > n_before, timeout=30)
        again = g.profiles[-1]
        assert again.wheel_id == "2L"
        assert again.runout_m == pytest.approx(ms.POLYGON_RUNOUT_M, rel=0.05)
        assert again.dominant_order == 19
    finally:
        if graph is not None:
            graph.close()
        _stop(node, log)


def test_measured_mode_bad_max_order_is_one_line_exit_2(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    params = _params(tmp_path / "p.yaml", max_order=100)
    result = polywear(
        ["run", "oor_estimator", "--ros-args", "--params-file", str(params)],
        env=ros_env,
        timeout=60,
    )
    assert result.returncode == 2, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    assert "max_order" in lines[0]
    assert "samples_per_revolution / 4" in lines[0]


def test_mode_given_on_the_command_line_picks_the_measured_node(ros_env: dict[str, str]) -> None:
    """``-p mode:=measured`` (no parameter file) starts the measured-mode node class.

    A channel map with a channel twice is refused only when the measured pipeline is built
    (``ChannelMap.parse``), so its error shows that the measured class was started; the
    start-up constraint of D49 on ``max_order`` applies in the measured mode only.
    """
    twice = "channel_map:=['axle1_left_z=1L','axle1_left_z=1R']"
    for extra, expected in (
        (twice, "each channel once"),
        ("max_order:=100", "samples_per_revolution / 4"),
    ):
        result = polywear(
            ["run", "oor_estimator", "--ros-args", "-p", "mode:=measured", "-p", extra],
            env=ros_env,
            timeout=60,
        )
        assert result.returncode == 2, result.stderr
        lines = [line for line in result.stderr.splitlines() if line.strip()]
        assert len(lines) == 1, result.stderr
        assert expected in lines[0]


def test_encoder_joint_states_reach_the_pipeline(ros_env: dict[str, str]) -> None:
    from rclpy.parameter import Parameter
    from test_node_monitor import _encoder_reaches_pipeline

    from polywear_ros.nodes.oor_estimator import MeasuredOorEstimatorNode

    _encoder_reaches_pipeline(
        lambda context: MeasuredOorEstimatorNode(
            context=context,
            parameter_overrides=[
                Parameter("mode", Parameter.Type.STRING, "measured"),
                Parameter("frf_kind", Parameter.Type.STRING, "analytic_sdof"),
            ],
        ),
        "input",  # the task of the "/oor_estimator: input" status
    )
