"""QoS of the nodes (issue 14 item 4, docs/decisions.md D30), on an in-process ROS 2 graph.

- A best-effort (SensorDataQoS) driver of measured samples is matched by the monitor and its
  blocks are processed: the alerts come out with the levels of the synthetic polygons
  (test/monitor_synth.py: 0.25 mm on 2L and 2R against the 0.2 mm depot limit).
- A volatile publisher on a latched input (vehicle_dynamics' OorProfile) is matched and received;
  a late volatile subscriber gets the oor_estimator's profiles from its periodic republication.
- ``qos_overrides.<topic>.<publisher|subscription>.<policy>`` given at start changes the
  endpoint (read back from the graph), and every endpoint of a node offers them.
"""

from __future__ import annotations

from typing import Any

import monitor_synth as ms
import numpy as np
import pytest
from ros_graph import Graph, axlebox_blocks

OK, ERROR = 0, 2
ANALYTIC_FRF = {"frf_kind": "analytic_sdof", "frf_f0_hz": ms.F0_HZ, "frf_zeta": ms.ZETA}
SYNTH_BLOCKS = {
    "rate_hz": ms.RATE_HZ,
    "block_s": ms.BLOCK_S,
    "speed_mps": ms.SPEED_MPS,
    "channels": ms.CHANNELS,
}


@pytest.fixture
def graph(ros_env: dict[str, str]) -> Any:
    g = Graph()
    yield g
    g.close()


def _reliability(infos: list[Any]) -> set[str]:
    return {i.qos_profile.reliability.name for i in infos}


def test_sensor_data_publisher_is_matched_and_its_blocks_processed(graph: Graph) -> None:
    from polywear_msgs.msg import AxleBoxAcceleration, ReprofilingAlert
    from rclpy.qos import qos_profile_sensor_data

    from polywear_ros.nodes.base import ALERT_QOS
    from polywear_ros.nodes.monitor import MonitorNode

    node = graph.add(MonitorNode, **ANALYTIC_FRF)
    alerts: dict[str, Any] = {}
    graph.tap.create_subscription(
        ReprofilingAlert, "/polywear/alerts", lambda m: alerts.__setitem__(m.wheel_id, m), ALERT_QOS
    )
    driver = graph.tap.create_publisher(
        AxleBoxAcceleration, "/polywear/axlebox/measured", qos_profile_sensor_data
    )
    graph.spin_until(lambda: driver.get_subscription_count() == 1, what="the match")
    infos = node.get_subscriptions_info_by_topic("/polywear/axlebox/measured")
    assert _reliability(infos) == {"BEST_EFFORT"}
    blocks = axlebox_blocks(ms.acceleration(5.0), start_s=1000.0, **SYNTH_BLOCKS)
    for msg in blocks:
        driver.publish(msg)
        graph.spin_for(0.005)
    graph.spin_until(lambda: set(alerts) == set(ms.WHEELS), timeout=60, what="every wheel")
    levels = {w: int(a.level) for w, a in alerts.items()}
    assert levels == {w: ERROR if w in ms.POLYGON_WHEELS else OK for w in ms.WHEELS}


def _profile(wheel: str, iteration: int, stamp_s: float) -> Any:
    from polywear_ros.nodes.messages import oor_profile_message, stamp_from_s

    theta = np.arange(256) * 2.0 * np.pi / 256
    values = 20e-6 * np.cos(3 * theta)
    return oor_profile_message(
        stamp=stamp_from_s(stamp_s),
        frame_id="wheel",
        wheel_id=wheel,
        source="simulated",
        iteration=iteration,
        distance_m=0.0,
        nominal_radius_m=0.46,
        radius_deviation_m=values,
        order_level_db=np.zeros(4),
        runout_m=40e-6,
        dominant_order=3,
    )


def test_volatile_publisher_on_the_latched_oor_input_is_received(graph: Graph) -> None:
    from polywear_msgs.msg import OorProfile
    from rclpy.qos import QoSProfile

    from polywear_ros.nodes.vehicle_dynamics import VehicleDynamicsNode

    # wait_for_subscribers: the run never starts, only the inputs are exercised
    node = graph.add(VehicleDynamicsNode, wait_for_subscribers=100)
    wheel = node.model.wheel_ids[0]
    volatile = graph.tap.create_publisher(OorProfile, "/polywear/oor", QoSProfile(depth=10))
    graph.spin_until(lambda: volatile.get_subscription_count() == 1, what="the match")
    infos = node.get_subscriptions_info_by_topic("/polywear/oor")
    assert {i.qos_profile.durability.name for i in infos} == {"VOLATILE"}
    volatile.publish(_profile(wheel, 0, 10.0))
    graph.spin_until(lambda: node.oor_received == 1, what="the profile")
    volatile.publish(_profile(wheel, 0, 10.0))  # a republication: same wheel, iteration, stamp
    volatile.publish(_profile(wheel, 1, 11.0))  # a new profile
    graph.spin_until(lambda: node.oor_received == 2, what="the second profile")
    graph.spin_for(0.3)
    assert node.oor_received == 2


def test_late_volatile_subscriber_gets_the_republished_profiles(graph: Graph) -> None:
    from polywear_msgs.msg import OorProfile

    from polywear_ros.nodes.base import LATCHED_INPUT_QOS
    from polywear_ros.nodes.oor_estimator import SimulationOorEstimatorNode

    graph.add(SimulationOorEstimatorNode, wheels=["1L", "2L"], profile_period_s=0.2)
    graph.spin_for(0.5)  # the start-up profiles are gone for a volatile subscriber
    got: dict[str, Any] = {}
    graph.tap.create_subscription(
        OorProfile, "/polywear/oor", lambda m: got.__setitem__(m.wheel_id, m), LATCHED_INPUT_QOS
    )
    graph.spin_until(lambda: set(got) == {"1L", "2L"}, timeout=10, what="republished profiles")
    assert {int(m.iteration) for m in got.values()} == {0}


def test_qos_override_given_at_start_changes_the_endpoints(graph: Graph) -> None:
    from rclpy.parameter import Parameter

    from polywear_ros.nodes.base import SAMPLE_QOS, SENSOR_QOS
    from polywear_ros.nodes.monitor import MonitorNode

    default = graph.add(MonitorNode, "-r", "__ns:=/a", **ANALYTIC_FRF)
    overridden = graph.add(
        MonitorNode,
        "-r",
        "__ns:=/b",
        **ANALYTIC_FRF,
        **{
            "qos_overrides./b/polywear/axlebox/measured.subscription.reliability": "reliable",
            "qos_overrides./b/polywear/comparison.publisher.reliability": "best_effort",
        },
    )
    graph.spin_for(0.3)
    sub_a = default.get_subscriptions_info_by_topic("/a/polywear/axlebox/measured")
    sub_b = overridden.get_subscriptions_info_by_topic("/b/polywear/axlebox/measured")
    pub_a = default.get_publishers_info_by_topic("/a/polywear/comparison")
    pub_b = overridden.get_publishers_info_by_topic("/b/polywear/comparison")
    assert (_reliability(sub_a), _reliability(sub_b)) == ({"BEST_EFFORT"}, {"RELIABLE"})
    assert (_reliability(pub_a), _reliability(pub_b)) == ({"RELIABLE"}, {"BEST_EFFORT"})
    # rclpy writes the overrides into the profile it is given: the shared ones stay as they are
    assert (SENSOR_QOS.reliability.name, SAMPLE_QOS.reliability.name) == ("BEST_EFFORT", "RELIABLE")
    # the override parameters are read-only once the node runs (rclpy's rule)
    result = overridden.set_parameters(
        [
            Parameter(
                "qos_overrides./b/polywear/axlebox/measured.subscription.reliability",
                value="best_effort",
            )
        ]
    )
    assert not result[0].successful


@pytest.mark.parametrize("mode", ["monitor", "measured", "simulation"])
def test_every_endpoint_offers_the_qos_overriding_parameters(graph: Graph, mode: str) -> None:
    from polywear_ros.nodes.monitor import MonitorNode
    from polywear_ros.nodes.oor_estimator import create_node

    if mode == "monitor":
        node = graph.add(MonitorNode, **ANALYTIC_FRF)
    else:
        node = graph.add(create_node, mode=mode, **ANALYTIC_FRF)
    name, ns = node.get_name(), node.get_namespace()
    endpoints = [
        (topic, "publisher") for topic, _ in node.get_publisher_names_and_types_by_node(name, ns)
    ] + [
        (topic, "subscription")
        for topic, _ in node.get_subscriber_names_and_types_by_node(name, ns)
    ]
    endpoints = [(t, k) for t, k in endpoints if t not in ("/rosout", "/parameter_events")]
    assert len(endpoints) >= 3
    for topic, kind in endpoints:
        for policy in ("reliability", "durability", "history", "depth"):
            assert node.has_parameter(f"qos_overrides.{topic}.{kind}.{policy}"), (topic, policy)
