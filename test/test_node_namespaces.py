"""Two vehicles' suites on one graph (issue 14 item 6, docs/decisions.md D32).

Two monitors, started as ``-r __ns:=/train1 -r __node:=monitor_front`` and ``-r
__ns:=/train2 -r __node:=monitor_rear`` with their own ``vehicle_id``, are fed by two
namespaced publishers: train1 with the synthetic polygons (0.25 mm on 2L/2R,
test/monitor_synth.py) at the 0.2 mm depot limit, train2 with the same record at a 1 mm
limit. Each suite's alerts stay on its own topic with its own levels, nothing appears on the
un-namespaced topic, and the /diagnostics statuses are named ``<fully qualified node name>:
<task>`` with hardware_id ``<vehicle>/<wheel>``.
"""

from __future__ import annotations

from typing import Any

import monitor_synth as ms
from ros_graph import Graph, axlebox_blocks

OK, ERROR = 0, 2
ANALYTIC_FRF = {"frf_kind": "analytic_sdof", "frf_f0_hz": ms.F0_HZ, "frf_zeta": ms.ZETA}


def test_two_namespaced_suites_stay_apart(ros_env: dict[str, str]) -> None:
    from diagnostic_msgs.msg import DiagnosticArray
    from polywear_msgs.msg import AxleBoxAcceleration, ReprofilingAlert

    from polywear_ros.nodes.base import ALERT_QOS, SAMPLE_QOS, STATUS_QOS
    from polywear_ros.nodes.monitor import MonitorNode

    graph = Graph()
    try:
        for ns, name, vehicle, limit in (
            ("/train1", "monitor_front", "train1", 0.2e-3),
            ("/train2", "monitor_rear", "train2", 1.0e-3),
        ):
            graph.add(
                MonitorNode,
                "-r",
                f"__ns:={ns}",
                "-r",
                f"__node:={name}",
                vehicle_id=vehicle,
                depot_runout_limit_m=limit,
                **ANALYTIC_FRF,
            )
        tap = graph.tap
        alerts: dict[str, dict[str, Any]] = {"/train1": {}, "/train2": {}, "": {}}
        for ns, got in alerts.items():
            tap.create_subscription(
                ReprofilingAlert,
                f"{ns}/polywear/alerts",
                lambda m, got=got: got.__setitem__(m.wheel_id, m),
                ALERT_QOS,
            )
        statuses: dict[str, Any] = {}
        tap.create_subscription(
            DiagnosticArray,
            "/diagnostics",
            lambda m: statuses.update({s.name: s for s in m.status}),
            STATUS_QOS,
        )
        publishers = {
            ns: tap.create_publisher(
                AxleBoxAcceleration, f"{ns}/polywear/axlebox/measured", SAMPLE_QOS
            )
            for ns in ("/train1", "/train2")
        }
        graph.spin_until(
            lambda: all(p.get_subscription_count() == 1 for p in publishers.values()),
            what="both monitors subscribed",
        )
        blocks = axlebox_blocks(
            ms.acceleration(5.0),
            rate_hz=ms.RATE_HZ,
            block_s=ms.BLOCK_S,
            start_s=1000.0,
            speed_mps=ms.SPEED_MPS,
            channels=ms.CHANNELS,
        )
        for msg in blocks:
            for publisher in publishers.values():
                publisher.publish(msg)
            graph.spin_for(0.002)
        graph.spin_until(
            lambda: all(set(alerts[ns]) == set(ms.WHEELS) for ns in ("/train1", "/train2")),
            timeout=60,
            what="every wheel of both vehicles",
        )
        graph.spin_for(0.3)
        assert alerts[""] == {}  # nothing on the un-namespaced /polywear/alerts
        train1 = {w: int(a.level) for w, a in alerts["/train1"].items()}
        train2 = {w: int(a.level) for w, a in alerts["/train2"].items()}
        assert train1 == {w: ERROR if w in ms.POLYGON_WHEELS else OK for w in ms.WHEELS}
        assert train2 == dict.fromkeys(ms.WHEELS, OK)
        front = statuses["/train1/monitor_front: wheel 2L"]
        rear = statuses["/train2/monitor_rear: wheel 2L"]
        assert (front.level[0], front.hardware_id) == (ERROR, "train1/2L")
        assert (rear.level[0], rear.hardware_id) == (OK, "train2/2L")
        assert statuses["/train1/monitor_front: node"].hardware_id == "train1"
        assert statuses["/train2/monitor_rear: channel axle2_left_z"].hardware_id == (
            "train2/axle2_left_z"
        )
        prefixes = {name.split(": ")[0] for name in statuses}
        assert prefixes == {"/train1/monitor_front", "/train2/monitor_rear"}
    finally:
        graph.close()
