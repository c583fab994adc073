"""``polywear run`` and suite files run only the package's executables; localhost discovery.

Issue 15 item 6 (D50, D51): ``polywear run ../../../../usr/bin/id`` ran /usr/bin/id, and so did a
suite file naming it. Each is refused with one line on stderr and exit 2, and nothing starts
(the id program's ``uid=`` output never appears; a suite's valid nodes before the bad one are not
started either).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import polywear

from polywear_ros.cli.launcher import DEFAULT_DISCOVERY_RANGE, node_environment


def _refused(result: object, text: str) -> None:
    assert result.returncode == 2, (result.stdout, result.stderr)  # type: ignore[attr-defined]
    assert result.stderr.count("\n") == 1, result.stderr  # type: ignore[attr-defined]
    assert text in result.stderr  # type: ignore[attr-defined]
    assert "uid=" not in result.stdout + result.stderr  # type: ignore[attr-defined]
    assert "[launch] starting" not in result.stderr  # type: ignore[attr-defined]


@pytest.mark.parametrize(
    "name", ["../../../../usr/bin/id", "/usr/bin/id", "id", "..", "monitor/../../../../bin/sh"]
)
def test_run_refuses_anything_but_a_package_executable(ros_env: dict[str, str], name: str) -> None:
    assert Path("/usr/bin/id").is_file()  # the program the refusal keeps from running
    _refused(polywear(["run", name], env=ros_env), "executable of polywear_ros")


@pytest.mark.parametrize(
    ("pkg", "exe", "text"),
    [
        ("polywear_ros", "/usr/bin/id", "executable of polywear_ros"),
        ("polywear_ros", "../../../../usr/bin/id", "executable of polywear_ros"),
        ("polywear_msgs", "id", "package"),
    ],
)
def test_suite_file_naming_another_program_starts_nothing(
    ros_env: dict[str, str], tmp_path: Path, pkg: str, exe: str, text: str
) -> None:
    suite = tmp_path / "evil.launch.yaml"
    suite.write_text(
        "launch:\n"
        "  - node: {pkg: polywear_ros, exec: bag_record, name: first}\n"
        f"  - node: {{pkg: {pkg}, exec: '{exe}', name: second}}\n",
        encoding="utf-8",
    )
    _refused(polywear(["launch", str(suite)], env=ros_env, timeout=60), text)


def test_nodes_default_to_localhost_discovery() -> None:
    assert node_environment({})["ROS_AUTOMATIC_DISCOVERY_RANGE"] == DEFAULT_DISCOVERY_RANGE
    assert node_environment({"ROS_AUTOMATIC_DISCOVERY_RANGE": ""})[
        "ROS_AUTOMATIC_DISCOVERY_RANGE"
    ] == ("LOCALHOST")
    # a user's setting is kept (the way to open the suite to the network)
    env = node_environment({"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET", "X": "1"})
    assert env == {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET", "X": "1"}
