"""Configuration: parameter schemas, ROS 2 parameter files and the one validation path.

Every node declares its parameters from a schema (a tuple of :class:`ParamSpec`); the same schema
validates a ROS 2 parameter file (``node_name: ros__parameters: {...}``) read by the CLI and the
values a running node received. All errors are :class:`~polywear_ros.core.errors.ConfigError` naming
the file, the parameter, the value and the allowed range, so a user sees one line, not a
traceback.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from polywear_ros.core.errors import ConfigError

__all__ = [
    "ParamSpec",
    "load_parameter_file",
    "params_files_from_argv",
    "validate_parameters",
]

_TYPES = ("bool", "int", "float", "str", "str_list", "float_list")


@dataclass(frozen=True)
class ParamSpec:
    """One parameter of a node.

    Attributes:
        name: Parameter name as declared in ROS (``rate``, ``bag_path``).
        kind: One of ``bool``, ``int``, ``float``, ``str``, ``str_list``, ``float_list``.
        default: Default value (of the kind's Python type).
        description: What the parameter is, with its unit.
        minimum: Smallest allowed value for numbers (inclusive), or None.
        maximum: Largest allowed value for numbers (inclusive), or None.
        choices: Allowed values for strings, or None for any string.
    """

    name: str
    kind: str
    default: Any
    description: str
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if self.kind not in _TYPES:
            raise ValueError(f"ParamSpec {self.name}: kind {self.kind!r} not in {_TYPES}")

    def allowed(self) -> str:
        """Describe the allowed values in words (used in error messages and descriptions)."""
        if self.choices is not None:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.kind in ("int", "float", "float_list"):
            lo = "-inf" if self.minimum is None else f"{self.minimum:g}"
            hi = "inf" if self.maximum is None else f"{self.maximum:g}"
            what = (
                "a number"
                if self.kind == "float"
                else ("an integer" if self.kind == "int" else "a list of numbers")
            )
            return f"{what} in [{lo}, {hi}]"
        return {"bool": "true or false", "str": "a string", "str_list": "a list of strings"}[
            self.kind
        ]


def _check_number(spec: ParamSpec, value: Any, source: str) -> float | int:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(source, spec.name, value, spec.allowed())
    if spec.kind == "int" and not isinstance(value, int):
        if float(value).is_integer():
            value = int(value)
        else:
            raise ConfigError(source, spec.name, value, spec.allowed())
    if not math.isfinite(float(value)):
        raise ConfigError(source, spec.name, value, spec.allowed())
    if spec.minimum is not None and value < spec.minimum:
        raise ConfigError(source, spec.name, value, spec.allowed())
    if spec.maximum is not None and value > spec.maximum:
        raise ConfigError(source, spec.name, value, spec.allowed())
    return float(value) if spec.kind in ("float", "float_list") else int(value)


def _check_value(spec: ParamSpec, value: Any, source: str) -> Any:
    if spec.kind == "bool":
        if not isinstance(value, bool):
            raise ConfigError(source, spec.name, value, spec.allowed())
        return value
    if spec.kind in ("int", "float"):
        return _check_number(spec, value, source)
    if spec.kind == "str":
        if not isinstance(value, str):
            raise ConfigError(source, spec.name, value, spec.allowed())
        if spec.choices is not None and value not in spec.choices:
            raise ConfigError(source, spec.name, value, spec.allowed())
        return value
    if not isinstance(value, Sequence) or isinstance(value, str):
        raise ConfigError(source, spec.name, value, spec.allowed())
    if spec.kind == "str_list":
        if not all(isinstance(v, str) for v in value):
            raise ConfigError(source, spec.name, value, spec.allowed())
        if spec.choices is not None:
            for item in value:
                if item not in spec.choices:
                    raise ConfigError(source, spec.name, item, spec.allowed())
        return [str(v) for v in value]
    return [_check_number(spec, v, source) for v in value]


def validate_parameters(
    schema: Sequence[ParamSpec],
    values: Mapping[str, Any],
    source: str = "<ros parameters>",
    *,
    allow_unknown: bool = False,
) -> dict[str, Any]:
    """Validate parameter values against a schema and fill in the defaults.

    Args:
        schema: The node's parameter specifications.
        values: Given values by name (missing ones take the default).
        source: Where the values came from (a file path), named in errors.
        allow_unknown: Accept names that are not in the schema (ROS' own ``use_sim_time``
            and ``qos_overrides`` are always accepted: rclpy checks them).

    Returns:
        A dict from every parameter name of the schema to its checked value.

    Raises:
        ConfigError: A value of the wrong type, outside its range or not among its choices,
            or an unknown parameter name.
    """
    by_name = {spec.name: spec for spec in schema}
    for name in values:
        if name not in by_name and not _is_ros_parameter(name) and not allow_unknown:
            raise ConfigError(
                source, name, values[name], "a known parameter: " + ", ".join(sorted(by_name))
            )
    checked: dict[str, Any] = {}
    for spec in schema:
        checked[spec.name] = _check_value(spec, values.get(spec.name, spec.default), source)
    return checked


def _is_ros_parameter(name: str) -> bool:
    """ROS' own parameters of every node: ``use_sim_time`` and the QoS overrides (D30)."""
    return name in ("use_sim_time", "qos_overrides") or name.startswith("qos_overrides.")


def load_parameter_file(path: str | Path, node_name: str) -> dict[str, Any]:
    """Read the parameters of one node from a ROS 2 parameter file.

    The file has the ROS 2 form ``<node_name>: {ros__parameters: {...}}``; a ``/**`` section
    (wildcard) applies to every node and is overridden by the node's own section, as in ROS 2.

    Args:
        path: The YAML file.
        node_name: The node whose section is read (without namespace).

    Returns:
        The parameter values found (possibly empty), not yet validated.

    Raises:
        ConfigError: The file is missing, is not YAML, or does not have the ROS 2 form.
    """
    path = Path(path)
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(source, "<file>", str(path), f"a readable file ({exc.strerror})") from exc
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(source, "<file>", "unparsable YAML", f"valid YAML ({exc})") from exc
    if document is None:
        return {}
    if not isinstance(document, dict):
        raise ConfigError(
            source,
            "<top level>",
            type(document).__name__,
            "a mapping of node names to {ros__parameters: ...}",
        )
    values: dict[str, Any] = {}
    for key in ("/**", node_name, f"/{node_name}"):
        section = document.get(key)
        if section is None:
            continue
        if not isinstance(section, dict) or not isinstance(
            section.get("ros__parameters", {}), dict
        ):
            raise ConfigError(source, key, section, "a mapping with a ros__parameters mapping")
        values.update(section.get("ros__parameters") or {})
    return values


def params_files_from_argv(argv: Sequence[str]) -> list[str]:
    """Return the ``--params-file`` paths given after ``--ros-args`` (in order).

    Args:
        argv: The command line (as in ``sys.argv``).

    Returns:
        The parameter file paths, possibly none.
    """
    files = []
    in_ros_args = False
    for index, arg in enumerate(argv):
        if arg == "--ros-args":
            in_ros_args = True
        elif arg == "--":
            in_ros_args = False
        elif in_ros_args and arg == "--params-file" and index + 1 < len(argv):
            files.append(argv[index + 1])
    return files
