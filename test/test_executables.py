"""The ros2 run contract: every node executable sits under <prefix>/lib/polywear_ros."""

from __future__ import annotations

import ast
import os
from pathlib import Path

from conftest import ROOT, polywear

# Executables of docs/architecture.md section 5.1; only those that exist are listed in setup.py.
DESIGN_EXECUTABLES = (
    "track_excitation",
    "vehicle_dynamics",
    "contact_wear",
    "oor_estimator",
    "monitor",
    "bag_replay",
    "bag_record",
)


def _setup_nodes() -> set[str]:
    tree = ast.parse((ROOT / "setup.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and getattr(node.targets[0], "id", "") == "NODES":
            return set(ast.literal_eval(node.value))
    raise AssertionError("setup.py has no NODES mapping")


def test_every_existing_executable_is_installed(ros_env: dict[str, str]) -> None:
    from ament_index_python.packages import get_package_prefix

    nodes = _setup_nodes()
    assert {"bag_replay", "bag_record"} <= nodes
    assert nodes <= set(DESIGN_EXECUTABLES)
    prefix = Path(get_package_prefix("polywear_ros"))
    for name in sorted(nodes):
        path = prefix / "lib" / "polywear_ros" / name
        assert path.is_file(), path
        assert os.access(path, os.X_OK), path


def test_run_unknown_executable_is_one_line_error(ros_env: dict[str, str]) -> None:
    result = polywear(["run", "no_such_node"], env=ros_env)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1, result.stderr
    assert "no_such_node" in result.stderr
    assert "bag_replay" in result.stderr
