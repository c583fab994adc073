"""Configuration: parameter schemas, ROS 2 parameter files and the one validation path.

Every node declares its parameters from a schema (a tuple of :class:`ParamSpec`); the same schema
validates a ROS 2 parameter file (``node_name: ros__parameters: {...}``) read by the CLI and the
values a running node received. All errors are :class:`~polywear_ros.core.errors.ConfigError` naming
the file, the parameter, the value and the allowed range, so a user sees one line, not a
traceback.

Parameter files are read the way rcl reads them (:func:`read_ros_parameter_file`,
docs/decisions.md D49), so that a file this module accepts is one rcl accepts too, with the
same values: the ``<node or /namespace/node>: ros__parameters:`` structure, nested keys as
dotted names, rcl's scalar types (``y`` is a boolean, ``1e3`` a double, ``'5'`` a string),
homogeneous arrays, no aliases. Other YAML inputs (:func:`load_yaml`) may use aliases, up to an
expansion bound.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NoReturn

import yaml

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.core.textfiles import read_text_file

__all__ = [
    "MAX_YAML_NODES",
    "CrossCheck",
    "ParamSpec",
    "check_cross_parameters",
    "load_parameter_file",
    "load_yaml",
    "node_identity_from_argv",
    "params_files_from_argv",
    "rcl_scalar",
    "read_ros_parameter_file",
    "section_matches",
    "validate_parameters",
]

MAX_YAML_NODES = 100_000
"""Most YAML nodes a document may expand to, aliases counted at every use (a configuration has
hundreds; the "billion laughs" document of issue 15 expands to 9**8 = 4.3e7 from 1 kB)."""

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


@dataclass(frozen=True)
class CrossCheck:
    """A constraint between parameters, checked at start with the parameters themselves.

    Attributes:
        names: The parameters it relates; it applies to a schema that has all of them.
        holds: True when the (checked) values satisfy it.
        expected: The constraint in words (the error message).
        applies: When given, the constraint is checked only when this is true (e.g. a mode).
    """

    names: tuple[str, ...]
    holds: Callable[[Mapping[str, Any]], bool]
    expected: str
    applies: Callable[[Mapping[str, Any]], bool] | None = None


def _check_number(spec: ParamSpec, value: Any, source: str, rcl_types: bool = False) -> float | int:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(source, spec.name, value, spec.allowed())
    if spec.kind == "int" and not isinstance(value, int):
        if rcl_types:  # rcl reads 5.0 as a double, which an integer parameter refuses
            raise ConfigError(
                source,
                spec.name,
                value,
                spec.allowed() + " written without a decimal point (rcl reads 5.0 as a double)",
            )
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


def _check_value(spec: ParamSpec, value: Any, source: str, rcl_types: bool = False) -> Any:
    if spec.kind == "bool":
        if not isinstance(value, bool):
            raise ConfigError(source, spec.name, value, spec.allowed())
        return value
    if spec.kind in ("int", "float"):
        return _check_number(spec, value, source, rcl_types)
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
    return [_check_number(spec, v, source, rcl_types) for v in value]


def validate_parameters(
    schema: Sequence[ParamSpec],
    values: Mapping[str, Any],
    source: str = "<ros parameters>",
    *,
    allow_unknown: bool = False,
    rcl_types: bool = False,
) -> dict[str, Any]:
    """Validate parameter values against a schema and fill in the defaults.

    Every value is checked on its own (type, range, choices), then every cross-parameter
    constraint of :data:`polywear_ros.io.schemas.CROSS_CHECKS` whose parameters are all in
    the schema (e.g. ``max_order <= samples_per_revolution / 4``), so that a combination the
    node would fail on at its first message is refused at start.

    Args:
        schema: The node's parameter specifications.
        values: Given values by name (missing ones take the default).
        source: Where the values came from (a file path), named in errors.
        allow_unknown: Accept names that are not in the schema (ROS' own ``use_sim_time``
            and ``qos_overrides`` are always accepted: rclpy checks them).
        rcl_types: The values are typed as rcl reads them (a parameter file,
            :func:`read_ros_parameter_file`): an integer parameter then refuses a double
            (``5.0``), as rclpy does; an integer for a float parameter stays accepted (the
            node converts it, :class:`polywear_ros.nodes.base.PolywearNode`).

    Returns:
        A dict from every parameter name of the schema to its checked value.

    Raises:
        ConfigError: A value of the wrong type, outside its range or not among its choices,
            an unknown parameter name, or a violated cross-parameter constraint (naming the
            parameters and their values).
    """
    by_name = {spec.name: spec for spec in schema}
    for name in values:
        if name in by_name:
            continue
        if _is_ros_parameter(name):
            _check_ros_parameter(name, values[name], source)
        elif not allow_unknown:
            raise ConfigError(
                source, name, values[name], "a known parameter: " + ", ".join(sorted(by_name))
            )
    checked: dict[str, Any] = {}
    for spec in schema:
        value = values.get(spec.name, spec.default)
        checked[spec.name] = _check_value(spec, value, source, rcl_types)
    check_cross_parameters(checked, source)
    return checked


def check_cross_parameters(params: Mapping[str, Any], source: str = "<ros parameters>") -> None:
    """Check the constraints between parameters (:data:`polywear_ros.io.schemas.CROSS_CHECKS`).

    A constraint applies when all its parameters are in ``params`` (and its ``applies``
    condition holds).

    Args:
        params: Checked parameter values by name.
        source: Where the values came from, named in errors.

    Raises:
        ConfigError: The first violated constraint: its first parameter, the values of all of
            its parameters, and the constraint in words.
    """
    from polywear_ros.io.schemas import CROSS_CHECKS  # noqa: PLC0415 - schemas imports us

    for check in CROSS_CHECKS:
        if not all(name in params for name in check.names):
            continue
        if check.applies is not None and not check.applies(params):
            continue
        if not check.holds(params):
            values = ", ".join(f"{name} = {params[name]!r}" for name in check.names)
            raise ConfigError(source, check.names[0], values, check.expected)


#: QoS policy of a ``qos_overrides.<topic>.<publisher|subscription>.<policy>`` parameter ->
#: the values rclpy takes (rclpy.qos_overriding_options: an enum name in any case, a count, or
#: a duration in ns).
_QOS_POLICIES: dict[str, tuple[str, ...] | str] = {
    "history": ("system_default", "keep_last", "keep_all"),
    "reliability": ("system_default", "reliable", "best_effort", "best_available"),
    "durability": ("system_default", "transient_local", "volatile", "best_available"),
    "liveliness": ("system_default", "automatic", "manual_by_topic", "best_available"),
    "depth": "count",
    "deadline": "ns",
    "lifespan": "ns",
    "liveliness_lease_duration": "ns",
    "avoid_ros_namespace_conventions": "bool",
}


def _check_ros_parameter(name: str, value: Any, source: str) -> None:
    """ROS' own parameters have the types rclpy declares them with (else rclpy raises at start).

    ``use_sim_time`` is a boolean; a QoS override names a known policy and has its type.
    """
    if name == "use_sim_time":
        if not isinstance(value, bool):
            raise ConfigError(source, name, value, "true or false")
        return
    if name == "qos_overrides":  # a nested mapping given in code (a file's is flattened)
        return
    policy = name.rsplit(".", 1)[-1]
    kind = _QOS_POLICIES.get(policy)
    if kind is None or name.count(".") < 3:
        raise ConfigError(
            source,
            name,
            value,
            "qos_overrides.<topic>.<publisher|subscription>.<policy> with a policy among "
            + ", ".join(_QOS_POLICIES),
        )
    if isinstance(kind, tuple):
        if not isinstance(value, str) or value.lower() not in kind:
            raise ConfigError(source, name, value, "one of " + ", ".join(kind))
    elif kind == "bool":
        if not isinstance(value, bool):
            raise ConfigError(source, name, value, "true or false")
    elif isinstance(value, bool) or not isinstance(value, int) or value < 0:
        unit = " ns" if kind == "ns" else ""
        raise ConfigError(source, name, value, f"an integer >= 0{unit}")


def _is_ros_parameter(name: str) -> bool:
    """ROS' own parameters of every node: ``use_sim_time`` and the QoS overrides (D30)."""
    return name in ("use_sim_time", "qos_overrides") or name.startswith("qos_overrides.")


def load_parameter_file(path: str | Path, node_name: str, namespace: str = "/") -> dict[str, Any]:
    """Read the parameters of one node from a ROS 2 parameter file, as rcl reads it.

    The whole file is read by :func:`read_ros_parameter_file` (every section must have the
    form rcl accepts, not only this node's). The sections that apply are those whose key
    matches the node's full name as rcl matches it (:func:`section_matches`: ``/**``,
    ``/**/monitor``, ``monitor``, ``/ns/*`` ...); the wildcard sections first, then the node's
    own (so these override, as in ROS 2), each group in file order.

    Args:
        path: The YAML file.
        node_name: The node's name (without namespace).
        namespace: The node's namespace (``/``: none).

    Returns:
        The parameter values found (possibly empty; nested keys as dotted names), typed as rcl
        types them, not yet validated.

    Raises:
        ConfigError: The file is missing, is not UTF-8 YAML, or is one rcl would refuse.
    """
    fqn = f"{namespace.rstrip('/')}/{node_name}"
    sections = read_ros_parameter_file(path)
    matching = [key for key in sections if section_matches(key, fqn)]
    values: dict[str, Any] = {}
    for key in sorted(matching, key=lambda k: "*" not in k):  # stable: file order kept
        values.update(sections[key])
    return values


def section_matches(key: str, fqn: str) -> bool:
    """Whether a parameter-file section applies to a node, as rcl matches node names.

    ``/**`` applies to every node; otherwise the key (made absolute) is compared token by token
    with the node's full name, ``*`` matching one token and ``**`` any number (also none).

    Args:
        key: The section's key (``/**``, ``monitor``, ``/ns/monitor``, ``/**/monitor``).
        fqn: The node's full name (``/monitor``, ``/ns/monitor``).

    Returns:
        True when the section's parameters apply to the node.
    """
    if key == "/**":
        return True
    pattern = ""
    for token in key.strip("/").split("/"):
        if token == "**":
            pattern += "(?:/[^/]+)*"
        elif token == "*":
            pattern += "/[^/]+"
        else:
            pattern += "/" + re.escape(token)
    return re.fullmatch(pattern, fqn) is not None


def node_identity_from_argv(argv: Sequence[str], node_name: str) -> tuple[str, str]:
    """The node's name and namespace after the command line's remaps (``-r __node:=``, ``__ns:=``).

    Args:
        argv: The command line (as in ``sys.argv``).
        node_name: The node's default name.

    Returns:
        ``(name, namespace)``; the namespace ``/`` without a remap.
    """
    name, namespace = node_name, "/"
    in_ros_args = False
    for index, arg in enumerate(argv):
        if arg == "--ros-args":
            in_ros_args = True
        elif arg == "--":
            in_ros_args = False
        elif in_ros_args and arg in ("-r", "--remap") and index + 1 < len(argv):
            rule = argv[index + 1].split(":=", 1)
            if len(rule) == 2 and rule[0] in ("__node", "__name"):
                name = rule[1]
            elif len(rule) == 2 and rule[0] == "__ns":
                namespace = "/" + rule[1].strip("/")
    return name, namespace


def load_yaml(
    path: str | Path, *, allow_aliases: bool = True, max_nodes: int = MAX_YAML_NODES
) -> Any:
    """A YAML file read with PyYAML's safe loader, with a bound on alias expansion.

    Args:
        path: The file.
        allow_aliases: Accept aliases (``*name``) at all.
        max_nodes: Most nodes the document may expand to, every use of an alias counted.

    Returns:
        The document (None for an empty file).

    Raises:
        ConfigError: Unreadable or not UTF-8, not valid YAML, more than one document, nested
            deeper than Python's recursion limit, an alias when not allowed, or more than
            ``max_nodes`` nodes.
    """
    source = str(path)
    text = _read_config_text(path)
    loader = _BoundedLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _count_nodes(node, source, max_nodes, allow_aliases=allow_aliases)
        return loader.construct_document(node)
    except yaml.YAMLError as exc:
        raise ConfigError(source, "<file>", "unparsable YAML", _yaml_problem(exc)) from exc
    except RecursionError as exc:
        raise ConfigError(source, "<file>", "nesting too deep", "a YAML configuration") from exc
    finally:
        loader.dispose()


class _BoundedLoader(yaml.SafeLoader):
    """The safe loader (aliases are counted by :func:`_count_nodes` after composing)."""


def _count_nodes(node: yaml.Node, source: str, max_nodes: int, *, allow_aliases: bool) -> None:
    """Walk the composed graph, every alias use counted, up to ``max_nodes`` nodes."""
    seen: set[int] = set()
    stack = [node]
    count = 0
    while stack:
        item = stack.pop()
        count += 1
        if count > max_nodes:
            raise ConfigError(
                source,
                "<file>",
                f"more than {max_nodes} YAML nodes (aliases expanded)",
                "a configuration without an alias bomb",
            )
        if id(item) in seen and not allow_aliases:
            line = item.start_mark.line + 1 if item.start_mark is not None else "?"
            raise ConfigError(
                source, "<file>", f"an alias at line {line}", "a YAML file without aliases"
            )
        seen.add(id(item))
        if isinstance(item, yaml.SequenceNode):
            stack.extend(item.value)
        elif isinstance(item, yaml.MappingNode):
            for key, value in item.value:
                stack.extend((key, value))


def _read_config_text(path: str | Path) -> str:
    try:
        return read_text_file(path, what="YAML file")
    except InputError as exc:
        raise ConfigError(str(path), "<file>", exc.value, exc.expected) from exc


def _yaml_problem(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or type(exc).__name__
    return f"valid YAML ({problem}" + (f" at line {mark.line + 1})" if mark else ")")


# -- parameter files as rcl reads them -----------------------------------------------------------

_RCL_TRUE = frozenset(("Y", "y", "yes", "Yes", "YES", "true", "True", "TRUE", "on", "On", "ON"))
_RCL_FALSE = frozenset(("N", "n", "no", "No", "NO", "false", "False", "FALSE", "off", "Off", "OFF"))
# C strtol(value, &end, 0) consuming the whole text (leading white space, a sign, 0x, octal 0)
_C_INTEGER = re.compile(r"\s*[+-]?(?:0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)")
# C strtod consuming the whole text: decimal, hexadecimal, inf/infinity, nan, nan(chars)
_C_DOUBLE = re.compile(
    r"\s*[+-]?(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
    r"|0[xX](?:[0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)(?:[pP][+-]?[0-9]+)?"
    r"|(?i:inf|infinity|nan(?:\([0-9A-Za-z_]*\))?))"
)
_YAML_SPECIAL = frozenset(
    [".nan", ".NaN", ".NAN"]
    + [f"{sign}{inf}" for sign in ("", "+", "-") for inf in (".inf", ".Inf", ".INF")]
)
_INT64 = (-(2**63), 2**63 - 1)
_SMALLEST_NORMAL = 2.2250738585072014e-308
_STR_TAGS = ("tag:yaml.org,2002:str", "!!str")


def rcl_scalar(text: str, *, quoted: bool = False) -> bool | int | float | str:
    """The value rcl's parameter parser gives a YAML scalar (``rcl_yaml_param_parser``).

    rcl types a scalar by its text, not by YAML's schema: a quoted scalar is a string; an
    unquoted one is a boolean if it is one of ``y Y yes Yes YES true True TRUE on On ON`` (or
    the false words), else an integer if C ``strtol`` (base 0: ``0x1f``, octal ``017``) reads
    all of it within int64, else a double if C ``strtod`` reads all of it without a range
    error (``1e3``, ``5.``, ``.5``, ``inf``, and YAML's ``.nan``/``.inf``), else a string
    (``1_000``, ``~``, ``1e999``).

    Args:
        text: The scalar's text.
        quoted: Whether it was single- or double-quoted.

    Returns:
        The Python value (bool, int, float or str).
    """
    if quoted:
        return text
    if text in _RCL_TRUE:
        return True
    if text in _RCL_FALSE:
        return False
    if _C_INTEGER.fullmatch(text):
        body = text.strip()
        sign = -1 if body.startswith("-") else 1
        digits = body.lstrip("+-")
        if digits[:2] in ("0x", "0X"):
            number = int(digits, 16)
        elif len(digits) > 1 and digits.startswith("0"):
            number = int(digits, 8)
        else:
            number = int(digits)
        number *= sign
        if _INT64[0] <= number <= _INT64[1]:
            return number
    if text in _YAML_SPECIAL:
        special = math.nan if text.lower() == ".nan" else math.inf
        return -special if text.startswith("-") else special
    if _C_DOUBLE.fullmatch(text):
        body = text.strip()
        lowered = body.lower().lstrip("+-")
        if lowered.startswith("0x"):
            value = float.fromhex(body)
        elif lowered.startswith("nan"):
            value = math.nan
        else:
            value = float(body)
        finite_text = not lowered.startswith(("inf", "nan"))
        if finite_text and (math.isinf(value) or (0.0 < abs(value) < _SMALLEST_NORMAL)):
            return text  # strtod's ERANGE (overflow, underflow): rcl keeps the text
        if finite_text and value == 0.0 and re.search(r"[1-9]", body.split("e")[0].split("E")[0]):
            return text  # a non-zero mantissa that underflows to 0
        return value
    return text


def read_ros_parameter_file(path: str | Path) -> dict[str, dict[str, Any]]:
    """Every section of a ROS 2 parameter file, read with rcl's rules (module docstring).

    The structure rcl accepts: a mapping of node names (``/**``, ``monitor``, ``/monitor``) or
    namespaces (``/ns: {monitor: {...}}``) whose innermost mapping has a ``ros__parameters``
    mapping; under it, a value is a scalar (typed by :func:`rcl_scalar`), a sequence of
    scalars of one type (rcl refuses ``[1, 2.5]``: write ``[1.0, 2.5]``), or a mapping, whose
    keys become dotted names (``qos_overrides./topic.publisher.depth``). rcl refuses aliases,
    a key without a value, and a value outside ``ros__parameters``; so does this reader, which
    also refuses what rcl takes silently but never means a parameter: tags other than
    ``!!str``, a sequence of sequences or mappings, a key given twice, more than one document.

    Args:
        path: The YAML file.

    Returns:
        Node path (``/**``, ``monitor``, ``/ns/monitor``) -> parameter name -> value (lists
        for arrays).

    Raises:
        ConfigError: The file is unreadable, not UTF-8, not YAML, or not of that structure
            (naming the file, the key and the line).
    """
    source = str(path)
    text = _read_config_text(path)
    reader = _RclReader(source, yaml.parse(text, Loader=yaml.SafeLoader))
    try:
        return reader.read()
    except yaml.YAMLError as exc:
        raise ConfigError(source, "<file>", "unparsable YAML", _yaml_problem(exc)) from exc
    except RecursionError as exc:
        raise ConfigError(source, "<file>", "nesting too deep", "a parameter file") from exc


class _RclReader:
    """A recursive descent over the YAML events, with the rules of rcl's parser."""

    def __init__(self, source: str, events: Iterator[yaml.Event]) -> None:
        self.source = source
        self.events = events
        self.sections: dict[str, dict[str, Any]] = {}

    def _next(self) -> yaml.Event:
        event = next(self.events)
        if isinstance(event, yaml.AliasEvent):
            line = event.start_mark.line + 1 if event.start_mark is not None else "?"
            self._fail(
                "<file>",
                f"an alias (*{event.anchor}) at line {line}",
                "no YAML aliases (rcl refuses them: 'Will not support aliasing')",
            )
        return event

    def _fail(self, key: str, value: Any, expected: str) -> NoReturn:
        raise ConfigError(self.source, key, value, expected)

    def read(self) -> dict[str, dict[str, Any]]:
        self._next()  # StreamStart
        event = self._next()
        if isinstance(event, yaml.StreamEndEvent):
            return {}
        event = self._next()  # after DocumentStart
        if isinstance(event, yaml.ScalarEvent) and (event.value, event.style, event.tag) == (
            "",
            None,
            None,
        ):
            pass  # an empty document (a tag alone, "!", rcl refuses)
        elif not isinstance(event, yaml.MappingStartEvent):
            self._fail("<top level>", _kind(event), "a mapping of node names to ros__parameters")
        else:
            self._namespace_mapping("")
        self._next()  # DocumentEnd
        if not isinstance(self._next(), yaml.StreamEndEvent):
            self._fail("<file>", "more than one YAML document", "one document")
        return self.sections

    def _key(self, event: yaml.Event, where: str) -> str:
        if not isinstance(event, yaml.ScalarEvent):  # a complex key
            self._fail(where or "<top level>", _kind(event), "keys that are names (scalars)")
        return str(event.value)

    def _namespace_mapping(self, prefix: str) -> None:
        """Node names or namespaces, down to ``ros__parameters``."""
        keys: set[str] = set()
        while not isinstance(event := self._next(), yaml.MappingEndEvent):
            key = self._key(event, prefix)
            if key in keys:
                self._fail(f"{prefix}/{key}".lstrip("/") or key, "a key given twice", "each once")
            keys.add(key)
            value = self._next()
            if key == "ros__parameters":
                if not prefix:
                    self._fail(
                        key,
                        "ros__parameters at the top level",
                        "<node name>: {ros__parameters: {...}}",
                    )
                if not isinstance(value, yaml.MappingStartEvent):
                    self._fail(
                        f"{prefix}: ros__parameters", _kind(value), "a mapping of parameters"
                    )
                section = self.sections.setdefault(prefix, {})
                self._parameters(section, "", prefix)
                continue
            name = key if not prefix else f"{prefix.rstrip('/')}/{key.lstrip('/')}"
            if not isinstance(value, yaml.MappingStartEvent):
                self._fail(
                    name,
                    _kind(value),
                    "a mapping with ros__parameters (rcl: 'Cannot have a value before "
                    "ros__parameters')",
                )
            self._namespace_mapping(name)

    def _parameters(self, section: dict[str, Any], dotted: str, node: str) -> None:
        while not isinstance(event := self._next(), yaml.MappingEndEvent):
            name = dotted + self._key(event, f"{node}: ros__parameters")
            if name in section:
                self._fail(f"{node}: {name}", "a parameter given twice", "each parameter once")
            value = self._next()
            if isinstance(value, yaml.MappingStartEvent):
                self._parameters(section, name + ".", node)
            elif isinstance(value, yaml.SequenceStartEvent):
                section[name] = self._array(name, node)
            else:
                section[name] = self._scalar(value, name, node)

    def _scalar(self, event: yaml.Event, name: str, node: str) -> Any:
        if not isinstance(event, yaml.ScalarEvent):  # pragma: no cover - the parser's grammar
            self._fail(f"{node}: {name}", _kind(event), "a value")
        quoted = event.style in ("'", '"')
        if event.tag is not None and event.tag != "!" and event.tag not in _STR_TAGS:
            self._fail(f"{node}: {name}", f"the tag {event.tag}", "no YAML tag but !!str")
        if event.value == "" and not quoted:
            line = event.start_mark.line + 1 if event.start_mark is not None else "?"
            self._fail(f"{node}: {name}", f"no value (line {line})", "a value (rcl: 'No value')")
        return rcl_scalar(event.value, quoted=quoted or event.tag in _STR_TAGS)

    def _array(self, name: str, node: str) -> list[Any]:
        items: list[Any] = []
        while not isinstance(event := self._next(), yaml.SequenceEndEvent):
            if not isinstance(event, yaml.ScalarEvent):
                self._fail(f"{node}: {name}", _kind(event), "an array of scalars")
            items.append(self._scalar(event, name, node))
        kinds = {_rcl_kind(v) for v in items}
        if len(kinds) > 1:
            self._fail(
                f"{node}: {name}",
                items,
                "an array of one type (rcl: 'Sequence should be of same type'; "
                "write 1.0, not 1, in an array of doubles)",
            )
        return items


def _kind(event: yaml.Event) -> str:
    return {
        yaml.ScalarEvent: "a scalar",
        yaml.SequenceStartEvent: "a sequence",
        yaml.MappingStartEvent: "a mapping",
    }.get(type(event), type(event).__name__)


def _rcl_kind(value: Any) -> str:
    return type(value).__name__  # bool, int, float, str: rcl's four array types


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
