"""Time (issue 14 item 7, docs/decisions.md D32), on an in-process graph.

- Under ``use_sim_time`` track_excitation publishes nothing (no block, no /diagnostics) before
  the first /clock; after it every block is stamped with the clock's time, never 0.
- bag_record stamps with the node's clock (sim time: the log time is exactly the /clock value),
  drops what came before the first /clock, stores the publishers' offered QoS, and writes the
  real distro (``$ROS_DISTRO``, else "jazzy").
- The monitor's alerts and the measured oor_estimator's profiles carry the end of the last block
  of their window: at 70 km/h on 0.625 m wheels 16 revolutions take 3.23 s, so the first
  estimate comes with the block that ends at 3.3 s after the record's start, and every stamp
  lies on the block grid.
- The oor_estimator's profile carries the stamp of the WearIncrement block that completed the
  iteration.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import monitor_synth as ms
import numpy as np
import pytest
import yaml
from ros_graph import Graph, axlebox_blocks

ANALYTIC_FRF = {"frf_kind": "analytic_sdof", "frf_f0_hz": ms.F0_HZ, "frf_zeta": ms.ZETA}


@pytest.fixture
def graph(ros_env: dict[str, str]) -> Any:
    g = Graph()
    yield g
    g.close()


def _ns(stamp: Any) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _clock(graph: Graph) -> Any:
    from rosgraph_msgs.msg import Clock

    publisher = graph.tap.create_publisher(Clock, "/clock", 10)

    def publish(seconds: float) -> None:
        msg = Clock()
        msg.clock.sec = int(seconds)
        msg.clock.nanosec = round((seconds - int(seconds)) * 1e9)
        publisher.publish(msg)

    return publisher, publish


def test_sim_time_nothing_stamped_before_the_first_clock(graph: Graph) -> None:
    from diagnostic_msgs.msg import DiagnosticArray
    from polywear_msgs.msg import TrackIrregularity

    from polywear_ros.nodes.base import SAMPLE_QOS, STATUS_QOS
    from polywear_ros.nodes.track_excitation import TrackExcitationNode

    blocks: list[Any] = []
    statuses: list[Any] = []
    graph.tap.create_subscription(
        TrackIrregularity, "/polywear/track/irregularity", blocks.append, SAMPLE_QOS
    )
    graph.tap.create_subscription(DiagnosticArray, "/diagnostics", statuses.append, STATUS_QOS)
    node = graph.add(
        TrackExcitationNode, use_sim_time=True, length_m=20.0, lookahead_m=10.0, spacing_m=0.25
    )
    graph.spin_until(lambda: node.publisher.get_subscription_count() == 1, what="the match")
    graph.spin_for(1.0)
    assert blocks == []
    assert statuses == []
    clock_publisher, publish = _clock(graph)
    graph.spin_until(lambda: clock_publisher.get_subscription_count() >= 1, what="/clock match")
    t_ns = 1234_500_000_000
    publish(1234.5)
    graph.spin_until(lambda: len(blocks) >= 2 and statuses, what="blocks after /clock")
    assert {_ns(b.header.stamp) for b in blocks} == {t_ns}
    assert {_ns(a.header.stamp) for a in statuses} == {t_ns}


def test_bag_record_clock_offered_qos_and_distro(
    graph: Graph, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from geometry_msgs.msg import TwistStamped
    from polywear_msgs.msg import ReprofilingAlert
    from rclpy.qos import qos_profile_sensor_data

    from polywear_ros.io.bags import bag_info, iter_messages
    from polywear_ros.nodes.bag_record import BagRecordNode
    from polywear_ros.nodes.base import ALERT_QOS

    monkeypatch.setenv("ROS_DISTRO", "rolling")  # read from the environment, not assumed
    speed_topic, alert_topic = "/polywear/vehicle/speed", "/polywear/alerts"
    speed = graph.tap.create_publisher(TwistStamped, speed_topic, qos_profile_sensor_data)
    alert = graph.tap.create_publisher(ReprofilingAlert, alert_topic, ALERT_QOS)
    node = graph.add(
        BagRecordNode,
        use_sim_time=True,
        output=str(tmp_path / "bag"),
        topics=[speed_topic, alert_topic],
        discovery_period_s=0.05,
    )
    graph.spin_until(
        lambda: speed.get_subscription_count() == 1 and alert.get_subscription_count() == 1,
        what="bag_record subscribed",
    )
    speed.publish(TwistStamped())
    graph.spin_until(lambda: node.before_clock == 1, what="a message before /clock")
    clock_publisher, publish = _clock(graph)
    graph.spin_until(lambda: clock_publisher.get_subscription_count() >= 1, what="/clock match")
    publish(5000.25)
    graph.spin_until(node.clock_ready, what="the clock")
    for _ in range(3):
        speed.publish(TwistStamped())
    alert.publish(ReprofilingAlert())
    graph.spin_until(lambda: node.recorded == 4, what="4 messages recorded")
    node.on_shutdown()  # closes the bag
    bag = tmp_path / "bag"
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["ros_distro"] == "rolling"
    log_times = [m.log_time_ns for m in iter_messages(bag, [speed_topic, alert_topic])]
    assert log_times == [5000_250_000_000] * 4
    topics = {t.name: t for t in bag_info(bag).topics}
    (speed_qos,) = topics[speed_topic].offered_qos
    (alert_qos,) = topics[alert_topic].offered_qos
    # SensorDataQoS: best effort, volatile; the alerts: reliable, transient local
    assert (speed_qos.reliability.name, speed_qos.durability.name) == ("BEST_EFFORT", "VOLATILE")
    assert (alert_qos.reliability.name, alert_qos.durability.name) == (
        "RELIABLE",
        "TRANSIENT_LOCAL",
    )


def test_bag_record_distro_defaults_to_jazzy(
    graph: Graph, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from polywear_ros.nodes.bag_record import BagRecordNode

    monkeypatch.delenv("ROS_DISTRO", raising=False)
    node = graph.add(BagRecordNode, output=str(tmp_path / "bag"))
    node.on_shutdown()
    meta = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())
    assert meta["rosbag2_bagfile_information"]["ros_distro"] == "jazzy"


@pytest.mark.parametrize("node_kind", ["monitor", "oor_estimator"])
def test_outputs_carry_the_stamp_of_their_last_block(graph: Graph, node_kind: str) -> None:
    """The monitor's alerts and the measured oor_estimator's OorProfiles."""
    from polywear_msgs.msg import AxleBoxAcceleration, OorProfile, ReprofilingAlert

    from polywear_ros.nodes.base import ALERT_QOS, SAMPLE_QOS
    from polywear_ros.nodes.monitor import MonitorNode
    from polywear_ros.nodes.oor_estimator import create_node

    outputs: list[Any] = []
    if node_kind == "monitor":
        graph.add(MonitorNode, **ANALYTIC_FRF)
        graph.tap.create_subscription(
            ReprofilingAlert, "/polywear/alerts", outputs.append, ALERT_QOS
        )
    else:
        graph.add(create_node, mode="measured", **ANALYTIC_FRF)
        graph.tap.create_subscription(
            OorProfile, "/polywear/oor/estimated", outputs.append, ALERT_QOS
        )
    measured = graph.tap.create_publisher(
        AxleBoxAcceleration, "/polywear/axlebox/measured", SAMPLE_QOS
    )
    graph.spin_until(lambda: measured.get_subscription_count() == 1, what="the match")
    start_s = 1000.0
    for msg in axlebox_blocks(
        ms.acceleration(4.0),
        rate_hz=ms.RATE_HZ,
        block_s=ms.BLOCK_S,
        start_s=start_s,
        speed_mps=ms.SPEED_MPS,
        channels=ms.CHANNELS,
    ):
        measured.publish(msg)
        graph.spin_for(0.002)
    graph.spin_until(lambda: {a.wheel_id for a in outputs} == set(ms.WHEELS), what="outputs")
    revolution_s = 2.0 * math.pi * ms.RADIUS_M / ms.SPEED_MPS
    first_end = math.ceil(16 * revolution_s / ms.BLOCK_S) * ms.BLOCK_S  # 3.3 s
    first = {}
    for a in outputs:
        first.setdefault(a.wheel_id, a)
        blocks_after_start = (_ns(a.header.stamp) * 1e-9 - start_s) / ms.BLOCK_S
        assert blocks_after_start == pytest.approx(round(blocks_after_start), abs=1e-6)
        assert 0 < blocks_after_start <= 40
    for a in first.values():
        assert _ns(a.header.stamp) * 1e-9 == pytest.approx(start_s + first_end, abs=1e-6)


def test_oor_profile_carries_the_stamp_of_the_completing_wear_block(graph: Graph) -> None:
    from polywear_msgs.msg import OorProfile, WearIncrement
    from std_msgs.msg import Header

    from polywear_ros.nodes.base import OOR_QOS, SAMPLE_QOS
    from polywear_ros.nodes.messages import wear_increment_message
    from polywear_ros.nodes.oor_estimator import SimulationOorEstimatorNode

    graph.add(SimulationOorEstimatorNode, revolutions_per_iteration=1, wheels=["1L"])
    profiles: list[Any] = []
    graph.tap.create_subscription(OorProfile, "/polywear/oor", profiles.append, OOR_QOS)
    wear = graph.tap.create_publisher(WearIncrement, "/polywear/wear", SAMPLE_QOS)
    graph.spin_until(lambda: wear.get_subscription_count() == 1, what="the match")
    # blocks of 0.75 revolution: 2 pi falls inside block 1 (1.5 pi .. 3 pi)
    n = 96
    for k in range(3):
        angles = (k + np.arange(n) / n) * 1.5 * np.pi
        header = Header()
        header.stamp.sec = 500 + k
        wear.publish(wear_increment_message(header, "1L", "kth/local", angles, np.full(n, 1e-9)))
    graph.spin_until(lambda: any(p.iteration == 1 for p in profiles), what="iteration 1")
    (done,) = [p for p in profiles if p.iteration == 1][:1]
    assert _ns(done.header.stamp) == 501 * 1_000_000_000
