"""Parameters that tell the truth (issue 14 item 5, docs/decisions.md D31).

Everything goes through the parameter services, as ``ros2 param set`` / ``ros2 param
describe`` do (rcl_interfaces SetParameters and DescribeParameters), on an in-process graph:

- an out-of-range value (``window_revolutions -5``) and a value the schema refuses are rejected
  with a reason, and the node keeps its value;
- a read-only parameter is refused;
- a live change is applied: the same synthetic polygon (0.25 mm on 2L/2R, test/monitor_synth.py)
  is ERROR at the 0.2 mm depot limit and OK once the limit is set to 1 mm; a shorter window
  gives an estimate after fewer revolutions;
- the descriptors show the schema's ranges and which parameters are read-only.
"""

from __future__ import annotations

import math
from typing import Any

import monitor_synth as ms
import pytest
from ros_graph import Graph, axlebox_blocks

from polywear_ros.io.schemas import MONITOR

OK, ERROR = 0, 2
ANALYTIC_FRF = {"frf_kind": "analytic_sdof", "frf_f0_hz": ms.F0_HZ, "frf_zeta": ms.ZETA}
SPECS = {spec.name: spec for spec in MONITOR}


class Monitor:
    """A monitor with parameter-service clients, an alert tap and a measured-block publisher."""

    def __init__(self, graph: Graph) -> None:
        from polywear_msgs.msg import AxleBoxAcceleration, ReprofilingAlert
        from rcl_interfaces.srv import DescribeParameters, SetParameters

        from polywear_ros.nodes.base import ALERT_QOS, SAMPLE_QOS
        from polywear_ros.nodes.monitor import MonitorNode

        self.graph = graph
        self.node = graph.add(MonitorNode, **ANALYTIC_FRF)
        tap = graph.tap
        self.set_client = tap.create_client(SetParameters, "/monitor/set_parameters")
        self.describe_client = tap.create_client(DescribeParameters, "/monitor/describe_parameters")
        self.alerts: list[Any] = []
        tap.create_subscription(ReprofilingAlert, "/polywear/alerts", self.alerts.append, ALERT_QOS)
        self.measured = tap.create_publisher(
            AxleBoxAcceleration, "/polywear/axlebox/measured", SAMPLE_QOS
        )
        graph.spin_until(
            lambda: (
                self.set_client.service_is_ready()
                and self.describe_client.service_is_ready()
                and self.measured.get_subscription_count() == 1
            ),
            what="the services and the match",
        )

    def call(self, client: Any, request: Any) -> Any:
        future = client.call_async(request)
        self.graph.spin_until(future.done, what="the service response")
        return future.result()

    def set(self, name: str, value: Any) -> Any:
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter

        request = SetParameters.Request()
        request.parameters = [Parameter(name, value=value).to_parameter_msg()]
        (result,) = self.call(self.set_client, request).results
        return result

    def describe(self, *names: str) -> list[Any]:
        from rcl_interfaces.srv import DescribeParameters

        return list(
            self.call(
                self.describe_client, DescribeParameters.Request(names=list(names))
            ).descriptors
        )

    def stream(self, duration_s: float, start_s: float, seed: int = 0) -> None:
        """Publish ``duration_s`` of the synthetic record, stamps from ``start_s``."""
        blocks = axlebox_blocks(
            ms.acceleration(duration_s, seed),
            rate_hz=ms.RATE_HZ,
            block_s=ms.BLOCK_S,
            start_s=start_s,
            speed_mps=ms.SPEED_MPS,
            channels=ms.CHANNELS,
        )
        for msg in blocks:
            self.measured.publish(msg)
            self.graph.spin_for(0.002)

    def alerts_after(self, start_s: float) -> dict[str, int]:
        """The last level of every wheel among the alerts stamped at or after ``start_s``."""
        out = {}
        for a in self.alerts:
            if a.header.stamp.sec + 1e-9 * a.header.stamp.nanosec >= start_s:
                out[a.wheel_id] = int(a.level)
        return out


@pytest.fixture
def monitor(ros_env: dict[str, str]) -> Any:
    graph = Graph()
    yield Monitor(graph)
    graph.close()


def test_out_of_range_and_refused_values_are_rejected_with_a_reason(monitor: Monitor) -> None:
    result = monitor.set("window_revolutions", -5)
    assert not result.successful
    assert "window_revolutions" in result.reason
    assert "-5" in result.reason
    assert monitor.node.params["window_revolutions"] == SPECS["window_revolutions"].default
    # a value no ROS range can express: the schema's choices, checked by the on-set callback
    result = monitor.set("limits_interpolation", "cubic")
    assert not result.successful
    assert "limits_interpolation" in result.reason
    assert "'linear'" in result.reason
    # a live parameter whose new value cannot be applied: nothing changes
    result = monitor.set("limits_file", "/nothing/here.csv")
    assert not result.successful
    assert "/nothing/here.csv" in result.reason
    assert monitor.node.params["limits_file"] == ""


def test_read_only_parameter_is_refused(monitor: Monitor) -> None:
    before = monitor.node.params["max_order"]
    result = monitor.set("max_order", before + 1)
    assert not result.successful
    assert "read-only" in result.reason
    assert monitor.node.params["max_order"] == before
    assert monitor.node.get_parameter("max_order").value == before


def test_descriptors_show_the_schema_ranges_and_read_only(monitor: Monitor) -> None:
    window, limit, channel_map = monitor.describe(
        "window_revolutions", "depot_runout_limit_m", "channel_map"
    )
    spec = SPECS["window_revolutions"]
    assert [(r.from_value, r.to_value, r.step) for r in window.integer_range] == [
        (spec.minimum, spec.maximum, 1)
    ]
    spec = SPECS["depot_runout_limit_m"]
    assert [(r.from_value, r.to_value) for r in limit.floating_point_range] == [
        (spec.minimum, spec.maximum)
    ]
    assert (window.read_only, limit.read_only, channel_map.read_only) == (False, False, True)
    assert "can be set while the node runs" in limit.additional_constraints


def test_live_limit_change_is_applied(monitor: Monitor) -> None:
    monitor.stream(5.0, 1000.0)
    monitor.graph.spin_until(
        lambda: set(monitor.alerts_after(1000.0)) == set(ms.WHEELS), timeout=60, what="alerts"
    )
    levels = monitor.alerts_after(1000.0)
    assert (levels["2L"], levels["2R"]) == (ERROR, ERROR)
    result = monitor.set("depot_runout_limit_m", 1.0e-3)
    assert result.successful, result.reason
    # the same polygons, now a quarter of the limit (under the 0.8 WARN fraction): OK
    monitor.stream(5.0, 1005.0, seed=1)
    monitor.graph.spin_until(
        lambda: {"2L", "2R"} <= set(monitor.alerts_after(1005.0)), timeout=60, what="new alerts"
    )
    levels = monitor.alerts_after(1005.0)
    assert (levels["2L"], levels["2R"]) == (OK, OK)


def test_live_window_length_change_is_applied(monitor: Monitor) -> None:
    # 16 revolutions (the default) need 3.2 s at 70 km/h on 0.625 m wheels; 2.4 s give none
    revolution_s = 2 * math.pi * ms.RADIUS_M / ms.SPEED_MPS
    assert 16 * revolution_s > 2.4
    monitor.stream(2.4, 2000.0)
    monitor.graph.spin_for(0.5)
    assert monitor.alerts_after(2000.0) == {}
    result = monitor.set("window_revolutions", 8)
    assert result.successful, result.reason
    # after a gap (the windows restart) 2.4 s give every wheel an estimate only with 8
    # revolutions (1.6 s); with 16 they would not
    assert 8 * revolution_s < 2.4
    monitor.stream(2.4, 2010.0, seed=2)
    monitor.graph.spin_until(
        lambda: set(monitor.alerts_after(2010.0)) == set(ms.WHEELS), timeout=60, what="alerts"
    )
