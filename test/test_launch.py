"""``polywear launch`` runs launch files: processes stopped together, exit codes, signals."""

from __future__ import annotations

import signal
import time
from pathlib import Path

from conftest import polywear, start_polywear, wait_for_text


def _suite(tmp: Path, replay_bag: str) -> Path:
    params = tmp / "record.yaml"
    params.write_text(
        f"bag_record:\n  ros__parameters:\n    output: {tmp / 'rec'}\n"
        "    topics: [/polywear/axlebox/measured]\n"
    )
    suite = tmp / "suite.launch.yaml"
    suite.write_text(
        "launch:\n"
        "  - node:\n      pkg: polywear_ros\n      exec: bag_record\n"
        "      param: [{from: $(dirname)/record.yaml}]\n"
        "  - timer:\n      period: 0.5\n      children:\n"
        "        - node:\n            pkg: polywear_ros\n            exec: bag_replay\n"
        f"            param: [{{name: bag_path, value: {replay_bag}}}]\n"
        "            on_exit: shutdown\n"
    )
    return suite


def test_a_failing_node_stops_the_suite_with_its_exit_code(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    suite = _suite(tmp_path, str(tmp_path / "missing_bag"))
    started = time.monotonic()
    result = polywear(["launch", str(suite)], env=ros_env, timeout=120)
    assert result.returncode == 2, result.stderr
    assert "bag_replay exited with code 2" in result.stderr
    assert "missing_bag" in result.stderr
    # The recorder was stopped (SIGINT) and closed its bag properly.
    assert (tmp_path / "rec" / "metadata.yaml").is_file()
    assert time.monotonic() - started < 60


def test_sigint_is_forwarded_and_every_node_stops_cleanly(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    params = tmp_path / "record.yaml"
    params.write_text(f"bag_record:\n  ros__parameters:\n    output: {tmp_path / 'rec'}\n")
    suite = tmp_path / "suite.launch.yaml"
    suite.write_text(
        "launch:\n  - node:\n      pkg: polywear_ros\n      exec: bag_record\n"
        "      param: [{from: $(dirname)/record.yaml}]\n      on_exit: shutdown\n"
    )
    log = tmp_path / "launch.log"
    launcher = start_polywear(["launch", str(suite)], ros_env, log)
    wait_for_text(log, "recording all topics", timeout=60)
    launcher.send_signal(signal.SIGINT)
    assert launcher.wait(timeout=60) == 0, log.read_text()
    assert "bag_record exited with code 0" in log.read_text()
    assert (tmp_path / "rec" / "metadata.yaml").is_file()


def test_bad_launch_file_is_one_line_error(tmp_path: Path) -> None:
    suite = tmp_path / "suite.launch.yaml"
    suite.write_text("launch:\n  - node: {pkg: polywear_ros, exec: bag_record, colour: red}\n")
    result = polywear(["launch", str(suite)])
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0
    assert "colour" in result.stderr
    assert str(suite) in result.stderr


def test_node_parameter_out_of_range_on_command_line(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    result = polywear(
        [
            "run",
            "bag_record",
            "--ros-args",
            "-p",
            f"output:={tmp_path / 'x'}",
            "-p",
            "discovery_period_s:=100.0",
        ],
        env=ros_env,
    )
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert "discovery_period_s" in result.stderr
    assert "100.0" in result.stderr
    assert "[0.01, 60]" in result.stderr
