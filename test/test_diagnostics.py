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
            s.name == "polywear/bag_record/node" for s in received
        ):
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        node.destroy_node()
        rclpy.shutdown()
        recorder.send_signal(signal.SIGINT)
        recorder.wait(timeout=30)
    statuses = [s for s in received if s.name == "polywear/bag_record/node"]
    assert statuses, [s.name for s in received]
    assert statuses[-1].level == DiagnosticStatus.OK
    assert statuses[-1].hardware_id == "bag_record"
