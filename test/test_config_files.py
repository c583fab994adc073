"""Every shipped parameter file and launch file validates against the one schema of its node."""

from __future__ import annotations

import pytest
from conftest import ROOT

from polywear_ros.cli.launch_file import load_launch_file
from polywear_ros.core.errors import ConfigError
from polywear_ros.io.config import load_parameter_file, validate_parameters
from polywear_ros.io.schemas import SCHEMAS

NODE_FILES = sorted(p for p in (ROOT / "config").glob("*.yaml") if p.stem in SCHEMAS)


@pytest.mark.parametrize("path", NODE_FILES, ids=[p.name for p in NODE_FILES])
def test_node_parameter_file_validates(path: object) -> None:
    node = path.stem  # type: ignore[attr-defined]
    values = load_parameter_file(path, node)  # type: ignore[arg-type]
    assert values, f"{path} has no {node}: ros__parameters section"
    validate_parameters(SCHEMAS[node], values, str(path))


def test_every_node_has_a_parameter_file() -> None:
    assert {p.stem for p in NODE_FILES} == set(SCHEMAS)


@pytest.mark.parametrize(
    "path", sorted((ROOT / "launch").glob("*.launch.yaml")), ids=lambda p: p.name
)
def test_launch_files_load(path: object) -> None:
    nodes = load_launch_file(path).nodes  # type: ignore[arg-type]
    assert nodes
    assert all(n.executable in SCHEMAS for n in nodes)


def test_out_of_range_value_names_file_parameter_value_and_range(tmp_path: object) -> None:
    path = tmp_path / "bad.yaml"  # type: ignore[operator]
    path.write_text("bag_replay:\n  ros__parameters:\n    rate: 0.0\n")
    with pytest.raises(ConfigError) as info:
        validate_parameters(
            SCHEMAS["bag_replay"], load_parameter_file(path, "bag_replay"), str(path)
        )
    message = str(info.value)
    for needle in (str(path), "rate", "0.0", "[0.01, 1000]"):
        assert needle in message


def test_unknown_parameter_is_rejected() -> None:
    with pytest.raises(ConfigError, match="a known parameter"):
        validate_parameters(SCHEMAS["bag_record"], {"outptu": "x"}, "f.yaml")
