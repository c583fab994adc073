"""Alarms that cannot be masked from outside, on a ROS graph (issue 15 item 6, D50).

An in-process monitor (no own estimate: the demo's setting, the OorProfiles decide) with a
publisher node named ``oor_estimator`` (on the default ``trusted_oor_publishers``) and a rogue
node. The issue's case: 2L at ERROR, the rogue publishes run-out 0 for 2L. The alert must stay
ERROR, the rogue be named in a WARN on ``/monitor: publishers`` and ``/monitor: oor trust``; a
rogue ERROR for 1L raises it (a false alarm is safe); once the rogue has left, the trusted
publisher lowers 2L. And a late subscriber to /polywear/alerts gets every wheel's latest alert
after a burst of 150 alerts of one wheel (TRANSIENT_LOCAL depth 100: without the per-wheel
latching it got only that wheel).
"""

from __future__ import annotations

from typing import Any

import monitor_synth as ms
import pytest
from ros_graph import Graph

ANALYTIC_FRF = {"frf_kind": "analytic_sdof", "frf_f0_hz": ms.F0_HZ, "frf_zeta": ms.ZETA}
OK, WARN, ERROR = 0, 1, 2


@pytest.fixture
def graph(ros_env: dict[str, str]) -> Any:
    g = Graph()
    yield g
    g.close()


class _Taps:
    """Alerts and /diagnostics statuses as they arrive, and profile publishers by node name."""

    def __init__(self, graph: Graph) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from polywear_msgs.msg import ReprofilingAlert

        from polywear_ros.nodes.base import ALERT_QOS, STATUS_QOS

        self.graph = graph
        self.alerts: list[Any] = []
        self.statuses: list[Any] = []
        graph.tap.create_subscription(
            ReprofilingAlert, "/polywear/alerts", self.alerts.append, ALERT_QOS
        )
        graph.tap.create_subscription(
            DiagnosticArray, "/diagnostics", lambda m: self.statuses.extend(m.status), STATUS_QOS
        )
        self.extra_nodes: list[Any] = []

    def publisher_node(self, name: str) -> tuple[Any, Any]:
        import rclpy
        from polywear_msgs.msg import OorProfile

        from polywear_ros.nodes.base import OOR_QOS

        node = rclpy.create_node(name, context=self.graph.context)
        self.graph.executor.add_node(node)
        self.extra_nodes.append(node)
        return node, node.create_publisher(OorProfile, "/polywear/oor/estimated", OOR_QOS)

    def drop(self, node: Any) -> None:
        self.graph.executor.remove_node(node)
        self.extra_nodes.remove(node)
        node.destroy_node()

    def close(self) -> None:
        for node in list(self.extra_nodes):
            self.drop(node)

    def last(self, wheel: str) -> Any:
        return next((a for a in reversed(self.alerts) if a.wheel_id == wheel), None)

    def status(self, name: str, level: int) -> list[str]:
        return [s.message for s in self.statuses if s.name == name and s.level[0] == level]


def _profile(wheel: str, runout_m: float) -> Any:
    from polywear_msgs.msg import OorProfile

    msg = OorProfile()
    msg.wheel_id = wheel
    msg.runout_m = runout_m
    msg.order_level_db = [0.0] * 40
    msg.dominant_order = 19
    msg.distance_m = 0.0
    msg.source = "estimated"
    return msg


def _monitor(graph: Graph, **overrides: Any) -> Any:
    from polywear_ros.nodes.monitor import MonitorNode

    return graph.add(
        MonitorNode,
        estimate_in_monitor=False,
        depot_runout_limit_m=2.0e-4,
        warn_fraction=0.8,
        stale_timeout_s=600.0,
        alert_period_s=3600.0,  # no periodic republication during the test
        graph_check_period_s=0.2,
        **ANALYTIC_FRF,
        **overrides,
    )


def test_rogue_profile_cannot_lower_error_and_is_reported(graph: Graph) -> None:
    monitor = _monitor(graph)
    taps = _Taps(graph)
    try:
        _, trusted = taps.publisher_node("oor_estimator")
        graph.spin_until(lambda: trusted.get_subscription_count() >= 1, what="the monitor")
        graph.spin_until(lambda: monitor._oor_untrusted() == [], what="oor_estimator in the graph")
        trusted.publish(_profile("2L", 3.0e-4))
        graph.spin_until(lambda: getattr(taps.last("2L"), "level", None) == ERROR, what="ERROR")
        graph.spin_until(lambda: taps.status("/monitor: publishers", OK), what="publishers OK")

        rogue_node, rogue = taps.publisher_node("rogue")
        graph.spin_until(lambda: monitor._oor_untrusted() == ["/rogue"], what="the rogue seen")
        graph.spin_until(
            lambda: any(
                "/rogue on /polywear/oor/estimated" in m
                for m in taps.status("/monitor: publishers", WARN)
            ),
            what="the unexpected-publisher WARN",
        )
        mark = len(taps.alerts)
        for _ in range(5):
            rogue.publish(_profile("2L", 0.0))
        graph.spin_until(lambda: monitor.untrusted_ignored == 5, what="5 rogue profiles ignored")
        graph.spin_for(0.3)
        assert [a.level for a in taps.alerts[mark:] if a.wheel_id == "2L"] == []
        assert taps.last("2L").level == ERROR
        assert any("may not lower" in m for m in taps.status("/monitor: oor trust", WARN))
        # raising is let through (untrusted, but a false alarm is the safe side)
        rogue.publish(_profile("1L", 3.0e-4))
        graph.spin_until(lambda: getattr(taps.last("1L"), "level", None) == ERROR, what="raise")
        # while the rogue is on the topic, nothing there can lower a level (no per-message
        # publisher identity in rclpy): the trusted OK is held back too
        trusted.publish(_profile("2L", 0.0))
        graph.spin_until(lambda: monitor.untrusted_ignored == 6, what="held back")
        assert taps.last("2L").level == ERROR

        taps.drop(rogue_node)
        graph.spin_until(lambda: monitor._oor_untrusted() == [], what="the rogue gone")
        trusted.publish(_profile("2L", 0.0))
        graph.spin_until(lambda: getattr(taps.last("2L"), "level", None) == OK, what="lowered")
        graph.spin_until(
            lambda: (
                taps.statuses
                and [s for s in taps.statuses if s.name == "/monitor: publishers"][-1].level[0]
                == OK
            ),
            what="publishers OK again",
        )
    finally:
        taps.close()


def test_allow_listed_publisher_lowers_the_level(graph: Graph) -> None:
    monitor = _monitor(graph, trusted_oor_publishers=["depot_estimator"])
    taps = _Taps(graph)
    try:
        _, depot = taps.publisher_node("depot_estimator")
        graph.spin_until(lambda: monitor._oor_untrusted() == [], what="depot_estimator seen")
        depot.publish(_profile("3R", 3.0e-4))
        graph.spin_until(lambda: getattr(taps.last("3R"), "level", None) == ERROR, what="ERROR")
        depot.publish(_profile("3R", 0.0))
        graph.spin_until(lambda: getattr(taps.last("3R"), "level", None) == OK, what="OK")
        assert monitor.untrusted_ignored == 0
    finally:
        taps.close()


def test_late_subscriber_gets_every_wheels_latest_alert(graph: Graph) -> None:
    from polywear_msgs.msg import ReprofilingAlert

    from polywear_ros.nodes.base import ALERT_QOS

    monitor = _monitor(graph)
    taps = _Taps(graph)
    try:
        _, trusted = taps.publisher_node("oor_estimator")
        graph.spin_until(lambda: monitor._oor_untrusted() == [], what="oor_estimator seen")
        sent = [("1L", 1.0e-5), ("2L", 3.0e-4)] + [("3L", 1.0e-6 * (i + 1)) for i in range(150)]
        for wheel, runout in sent:
            trusted.publish(_profile(wheel, runout))
            graph.spin_for(0.002)
        graph.spin_until(
            lambda: getattr(taps.last("3L"), "runout_m", None) == pytest.approx(1.5e-4),
            what="the last 3L alert",
        )
        late: list[Any] = []
        graph.tap.create_subscription(ReprofilingAlert, "/polywear/alerts", late.append, ALERT_QOS)
        graph.spin_until(lambda: {a.wheel_id for a in late} >= {"1L", "2L", "3L"}, what="latest")

        def last_3l() -> Any:
            return next((a.runout_m for a in reversed(late) if a.wheel_id == "3L"), None)

        # the history arrives in order; under load its tail can take longer than a fixed wait
        graph.spin_until(lambda: last_3l() == pytest.approx(1.5e-4), what="the latched tail")
        graph.spin_for(0.3)
        latest = {a.wheel_id: a for a in late}
        assert latest["1L"].runout_m == pytest.approx(1.0e-5)
        assert latest["2L"].level == ERROR
        assert latest["3L"].runout_m == pytest.approx(1.5e-4)
        assert len(late) <= 100  # what the writer's history holds
        assert monitor.alert_pub.republished >= 2
    finally:
        taps.close()
