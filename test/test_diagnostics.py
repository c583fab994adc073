"""Node health on /diagnostics (the project's diagnostic_updater equivalent)."""

from __future__ import annotations

import signal
import time
from pathlib import Path

from conftest import start_polywear, wait_for_text


def test_running_node_reports_ok_on_diagnostics(ros_env: dict[str, str], tmp_path: Path) -> None:
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    from polywear_ros.nodes.base import STATUS_QOS

    log = tmp_path / "record.log"
    recorder = start_polywear(
        ["run", "bag_record", "--ros-args", "-p", f"output:={tmp_path / 'bag'}"], ros_env, log
    )
    received: list[DiagnosticStatus] = []
    rclpy.init()
    node = rclpy.create_node("diagnostics_listener")
    try:
        node.create_subscription(
            DiagnosticArray, "/diagnostics", lambda m: received.extend(m.status), STATUS_QOS
        )
        wait_for_text(log, "recording", timeout=60)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not any(
            s.name == "/bag_record: node" for s in received
        ):
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        node.destroy_node()
        rclpy.shutdown()
        recorder.send_signal(signal.SIGINT)
        recorder.wait(timeout=30)
    statuses = [s for s in received if s.name == "/bag_record: node"]
    assert statuses, [s.name for s in received]
    assert statuses[-1].level == DiagnosticStatus.OK
    assert statuses[-1].hardware_id == "vehicle"  # the default vehicle_id


def test_wheel_status_values_of_the_monitor() -> None:
    """The key values of a wheel's "<node>: wheel <id>" status, from its alert.

    The node publishes them as they are (nodes/monitor.py); an alert without the rotation (an
    external OOR, an older log line) says "none"; a STALE alert keeps the last data's values.
    """
    from polywear_ros.programs.monitoring.alerts import Alert, AlertStateMachine
    from polywear_ros.programs.monitoring.limits import LimitCheck
    from polywear_ros.programs.monitoring.summary import wheel_status_values

    m = AlertStateMachine("2L", stale_timeout_s=5.0)
    check = LimitCheck(2, "run-out", 2e-4, 2.5e-4, 1.25, 0.8)
    alert = m.update(
        check,
        10.0,
        runout_m=2.5e-4,
        dominant_order=19,
        distance_to_limit_m=0.0,
        speed_min_mps=19.42,
        speed_max_mps=19.47,
        effective_radius_m=0.6075354,
        effective_radius_std_m=3.8e-5,
        rotation_source="encoder",
        distance_source="sleeper passing",
    )
    values = wheel_status_values(alert)
    assert values == {
        "runout_m": "0.00025",
        "dominant_order": "19",
        "distance_to_limit_m": "0",
        "effective_radius_m": "0.607535",
        "effective_radius_std_m": "3.8e-05",
        "rotation_source": "encoder",
        "distance_source": "sleeper passing",
        "speed_min_mps": "19.42",
        "speed_max_mps": "19.47",
    }
    stale = m.check_stale(20.0)
    assert stale is not None
    assert wheel_status_values(stale) == values
    assert Alert.from_json(alert.to_json()) == alert  # persisted and restored with them
    bare = wheel_status_values(Alert("3L", 0, "external", 1.0))
    assert bare["rotation_source"] == bare["distance_source"] == "none"
    assert bare["effective_radius_m"] == "nan"
