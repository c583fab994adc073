"""ROS 2 launch files in the YAML frontend format: the subset ``polywear launch`` runs.

The suites of ``launch/*.launch.yaml`` are ordinary ROS 2 Jazzy launch files: ``ros2 launch
polywear_ros demo.launch.yaml`` runs them on a full install. Here, where the ``launch`` and
``launch_ros`` packages are not installable, :func:`load_launch_file` reads the same files and
turns them into :class:`~polywear_ros.cli.launcher.NodeSpec` processes with the command lines
``launch_ros`` would give them (docs/decisions.md D28). Supported (everything else is a one-line
error naming the tag or attribute)::

    launch:                                   # the root: a list of actions
      - arg: {name: bag, default: "...", description: "..."}
      - node:
          pkg: polywear_ros                   # required
          exec: monitor                       # required
          name: monitor                       # -r __node:=monitor
          namespace: train1                   # -r __ns:=/train1
          param:                              # in order, later entries win
            - from: $(find-pkg-share polywear_ros)/config/monitor.yaml   # --params-file
            - {name: alert_log, value: $(var alert_log)}                   # -p alert_log:=...
          remap: [{from: /polywear/alerts, to: alerts}]                   # -r from:=to
          args: "--extra arguments"           # before --ros-args
          output: screen                      # accepted; the output always goes through
          on_exit: shutdown                   # the node's exit stops the whole launch
      - timer:                                # start the children after period s
          period: 1.0
          children: [{node: {...}}]

Substitutions: ``$(var NAME)`` (a declared ``arg``), ``$(find-pkg-share PKG)`` (the package's
share folder on the ament index), ``$(dirname)`` (the launch file's folder); nested ones work.
A ``param`` value that holds a substitution is read as YAML after substitution (``"4.0"``
becomes a float), a literal string stays a string, as in ``launch_ros``.
"""

from __future__ import annotations

import re
import shlex
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from polywear_ros.cli.launcher import NodeSpec, ros_value
from polywear_ros.core.errors import InputError
from polywear_ros.core.paths import share_dir

__all__ = [
    "SUPPORTED_SUBSTITUTIONS",
    "SUPPORTED_TAGS",
    "LaunchArgument",
    "LaunchPlan",
    "declared_arguments",
    "find_launch_file",
    "load_launch_file",
    "parse_launch_arguments",
]

#: Tag -> the attributes ``polywear launch`` understands (a subset of the launch frontend's).
SUPPORTED_TAGS: dict[str, frozenset[str]] = {
    "arg": frozenset({"name", "default", "description"}),
    "node": frozenset(
        {"pkg", "exec", "name", "namespace", "param", "remap", "args", "output", "on_exit"}
    ),
    "timer": frozenset({"period", "children"}),
}
#: Attributes of the entries of a node's ``param`` and ``remap`` lists.
SUPPORTED_PARAM_KEYS = (frozenset({"from"}), frozenset({"name", "value"}))
SUPPORTED_REMAP_KEYS = frozenset({"from", "to"})
#: The substitutions ``polywear launch`` evaluates.
SUPPORTED_SUBSTITUTIONS = ("var", "find-pkg-share", "dirname")
_OUTPUTS = ("screen", "log", "both")
# rcl's node name rule (rcl/validate_node_name.h): letters, digits and underscores, no digit
# first.
_NODE_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_NAMESPACE = re.compile(r"(/[A-Za-z_][A-Za-z0-9_]*)+")
_SUBSTITUTION_START = "$("


@dataclass(frozen=True)
class LaunchArgument:
    """A declared launch argument (``arg``): its name, default (None: required), description."""

    name: str
    default: str | None
    description: str


@dataclass(frozen=True)
class LaunchPlan:
    """What a launch file starts.

    Attributes:
        path: The launch file.
        arguments: The value of every declared argument.
        nodes: The processes in file order; ``name`` is ``[namespace/]name`` (unique),
            ``ros_args`` what ``launch_ros`` puts after ``--ros-args``, ``delay_s`` the
            enclosing timers' periods added up, ``on_exit`` ``shutdown`` or ``ignore`` (the
            frontend's default: nothing happens).
    """

    path: Path
    arguments: dict[str, str]
    nodes: tuple[NodeSpec, ...]


@dataclass
class _Context:
    path: Path
    given: dict[str, str]
    values: dict[str, str] = field(default_factory=dict)
    declared: list[LaunchArgument] = field(default_factory=list)
    nodes: list[NodeSpec] = field(default_factory=list)


def parse_launch_arguments(items: Sequence[str]) -> dict[str, str]:
    """Read ``name:=value`` items of a command line (as ``ros2 launch`` takes them).

    Args:
        items: The items, e.g. ``["bag:=data/demo_bag", "rate:=5.0"]``.

    Returns:
        Name -> value (strings, substituted and typed later where used).

    Raises:
        InputError: An item without ``:=`` or with an empty name.
    """
    values: dict[str, str] = {}
    for item in items:
        name, sep, value = item.partition(":=")
        if not sep or not name:
            raise InputError("launch argument", item, "name:=value")
        values[name] = value
    return values


def find_launch_file(package: str, file_name: str) -> Path:
    """The launch file of a package, as ``ros2 launch <package> <file>`` finds it.

    Args:
        package: The package (on the ament index).
        file_name: The file's name, searched for anywhere under the package's share folder.

    Returns:
        The file.

    Raises:
        InputError: The package is unknown or has no such file.
    """
    from ament_index_python.packages import (
        PackageNotFoundError,
        get_package_share_directory,
    )

    try:
        share = Path(get_package_share_directory(package))
    except PackageNotFoundError as exc:
        raise InputError("package", package, "a package on AMENT_PREFIX_PATH") from exc
    found = sorted(p for p in share.rglob(file_name) if p.is_file())
    if not found:
        available = sorted(p.name for p in share.rglob("*.launch.yaml"))
        raise InputError(
            f"launch file of {package}", file_name, "one of " + (", ".join(available) or "none")
        )
    return found[0]


def _read(path: Path) -> list[Any]:
    source = str(path)
    try:
        document = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError("launch file", source, f"a readable file ({exc.strerror})") from exc
    except yaml.YAMLError as exc:
        raise InputError(source, "unparsable YAML", f"valid YAML ({exc})") from exc
    # launch_yaml.Parser.load: one root key; launch.frontend.Parser: the root tag is 'launch'.
    if not isinstance(document, dict) or len(document) != 1:
        got = sorted(document) if isinstance(document, dict) else type(document).__name__
        raise InputError(f"{source}: root", got, "one root tag 'launch' (the ROS 2 YAML frontend)")
    ((root, actions),) = document.items()
    if root != "launch":
        raise InputError(f"{source}: root", root, "'launch' as root tag")
    if not isinstance(actions, list):
        raise InputError(f"{source}: launch", actions, "a list of actions")
    return actions


def declared_arguments(path: str | Path) -> list[LaunchArgument]:
    """The arguments a launch file declares (``ros2 launch --show-args``), in file order.

    Args:
        path: The launch file.

    Returns:
        Every ``arg`` of the file, including those inside timers.

    Raises:
        InputError: The file is not a launch file of the supported form.
    """
    path = Path(path)
    found: list[LaunchArgument] = []

    def walk(actions: list[Any], where: str) -> None:
        for index, (tag, body) in enumerate(_entities(actions, where, path)):
            here = f"{where}[{index}].{tag}"
            if tag == "arg":
                found.append(_argument(body, here, path))
            elif tag == "timer" and isinstance(body, dict):
                walk(body.get("children") or [], f"{here}.children")

    walk(_read(path), "launch")
    return found


def load_launch_file(path: str | Path, arguments: Mapping[str, str] | None = None) -> LaunchPlan:
    """Read a launch file and work out the processes it starts.

    Args:
        path: The ``*.launch.yaml`` file.
        arguments: Values of its declared arguments (``name:=value`` of the command line).

    Returns:
        The plan: every node with its command-line ROS arguments and start delay.

    Raises:
        InputError: A tag, attribute or substitution outside the supported subset (named in the
            message), a missing required argument, an undeclared argument, a parameter file
            that does not exist, or a bad node name or namespace.
    """
    path = Path(path).resolve()
    context = _Context(path=path, given=dict(arguments or {}))
    _actions(_read(path), "launch", 0.0, context)
    unknown = sorted(set(context.given) - {a.name for a in context.declared})
    if unknown:
        declared = ", ".join(a.name for a in context.declared) or "none"
        raise InputError(
            f"{path}: launch argument", unknown[0], f"a declared argument ({declared})"
        )
    labels = [n.name for n in context.nodes]
    for label in labels:
        if labels.count(label) > 1:
            raise InputError(f"{path}: node", label, "a unique namespace/name per node")
    return LaunchPlan(path=path, arguments=dict(context.values), nodes=tuple(context.nodes))


def _entities(actions: list[Any], where: str, path: Path) -> list[tuple[str, Any]]:
    entities = []
    for index, entry in enumerate(actions):
        # launch_yaml.Entity.children: every sub-entity is a one-key mapping, the key its tag.
        if not isinstance(entry, dict) or len(entry) != 1:
            raise InputError(f"{path}: {where}[{index}]", entry, "a mapping with one tag")
        ((tag, body),) = entry.items()
        if tag not in SUPPORTED_TAGS:
            raise InputError(
                f"{path}: {where}[{index}]",
                tag,
                "one of the tags polywear launch runs: " + ", ".join(SUPPORTED_TAGS),
            )
        entities.append((str(tag), body))
    return entities


def _actions(actions: list[Any], where: str, delay_s: float, context: _Context) -> None:
    for index, (tag, body) in enumerate(_entities(actions, where, context.path)):
        here = f"{where}[{index}].{tag}"
        _check_attributes(body, tag, here, context.path)
        if tag == "arg":
            argument = _argument(body, here, context.path)
            context.declared.append(argument)
            if argument.name in context.given:
                value = context.given[argument.name]
            elif argument.default is not None:
                value = _substitute(argument.default, f"{here}.default", context)
            else:
                raise InputError(
                    f"{context.path}: launch argument",
                    argument.name,
                    f"a value on the command line ({argument.name}:=...): it has no default",
                )
            context.values[argument.name] = value
        elif tag == "timer":
            period = _period(body.get("period"), f"{here}.period", context)
            children = body.get("children")
            if not isinstance(children, list):
                raise InputError(f"{context.path}: {here}.children", children, "a list of actions")
            _actions(children, f"{here}.children", delay_s + period, context)
        else:
            context.nodes.append(_node(body, here, delay_s, context))


def _check_attributes(body: Any, tag: str, where: str, path: Path) -> None:
    if not isinstance(body, dict):
        raise InputError(f"{path}: {where}", body, "a mapping of attributes")
    for key in body:
        if key not in SUPPORTED_TAGS[tag]:
            raise InputError(
                f"{path}: {where}",
                key,
                f"an attribute of {tag} that polywear launch runs: "
                + ", ".join(sorted(SUPPORTED_TAGS[tag])),
            )


def _text(body: Mapping[str, Any], key: str, where: str, path: Path, *, required: bool) -> Any:
    value = body.get(key)
    if value is None:
        if required:
            raise InputError(f"{path}: {where}.{key}", None, "a string (required)")
        return None
    # launch_yaml does no type coercion: string attributes must be YAML strings.
    if not isinstance(value, str):
        raise InputError(f"{path}: {where}.{key}", value, "a string (quote numbers)")
    return value


def _argument(body: Any, where: str, path: Path) -> LaunchArgument:
    _check_attributes(body, "arg", where, path)
    name = _text(body, "name", where, path, required=True)
    return LaunchArgument(
        name=name,
        default=_text(body, "default", where, path, required=False),
        description=_text(body, "description", where, path, required=False) or "",
    )


def _period(value: Any, where: str, context: _Context) -> float:
    if isinstance(value, str):
        text = _substitute(value, where, context)
        try:
            value = float(text)
        except ValueError:
            raise InputError(f"{context.path}: {where}", text, "a number of seconds") from None
    if isinstance(value, bool) or not isinstance(value, int | float) or not value >= 0:
        raise InputError(f"{context.path}: {where}", value, "a number of seconds >= 0")
    return float(value)


def _node(body: dict[str, Any], where: str, delay_s: float, context: _Context) -> NodeSpec:
    path = context.path

    def text(key: str, *, required: bool = False) -> str | None:
        value = _text(body, key, where, path, required=required)
        return None if value is None else _substitute(value, f"{where}.{key}", context)

    package = text("pkg", required=True)
    executable = text("exec", required=True)
    assert package is not None  # required above
    assert executable is not None
    ros_args: list[str] = []
    name = text("name")
    if name is not None:
        if not _NODE_NAME.fullmatch(name):
            raise InputError(
                f"{path}: {where}.name", name, "a ROS node name ([A-Za-z_][A-Za-z0-9_]*)"
            )
        ros_args += ["-r", f"__node:={name}"]
    namespace = text("namespace") or ""
    if namespace:
        # launch_ros: a relative namespace is put under the launch's ros_namespace (none here).
        namespace = "/" + namespace.strip("/")
        if not _NAMESPACE.fullmatch(namespace):
            raise InputError(f"{path}: {where}.namespace", namespace, "a ROS namespace")
        ros_args += ["-r", f"__ns:={namespace}"]
    ros_args += _parameters(body.get("param"), f"{where}.param", context)
    ros_args += _remaps(body.get("remap"), f"{where}.remap", context)
    output = text("output")
    if output is not None and output not in _OUTPUTS:
        raise InputError(f"{path}: {where}.output", output, "one of " + ", ".join(_OUTPUTS))
    on_exit = text("on_exit")
    if on_exit is not None and on_exit != "shutdown":
        # launch.actions.ExecuteProcess.parse accepts only 'shutdown' in the frontend.
        raise InputError(
            f"{path}: {where}.on_exit", on_exit, "'shutdown' (the only frontend value)"
        )
    args = text("args")
    base = name or executable
    label = f"{namespace.strip('/')}/{base}" if namespace else base
    return NodeSpec(
        executable=executable,
        name=label,
        args=tuple(shlex.split(args)) if args else (),
        delay_s=delay_s,
        on_exit="shutdown" if on_exit else "ignore",
        package=package,
        ros_args=tuple(ros_args),
    )


def _parameters(entries: Any, where: str, context: _Context) -> list[str]:
    if entries is None:
        return []
    if not isinstance(entries, list) or not entries:
        raise InputError(
            f"{context.path}: {where}", entries, "a list of {from: file} or {name, value}"
        )
    ros_args: list[str] = []
    for index, entry in enumerate(entries):
        here = f"{where}[{index}]"
        keys = frozenset(entry) if isinstance(entry, dict) else None
        if keys not in SUPPORTED_PARAM_KEYS:
            raise InputError(
                f"{context.path}: {here}",
                entry,
                "{from: <parameter file>} or {name: <parameter>, value: <value>}",
            )
        if keys == {"from"}:
            file = Path(_substitute(_string(entry["from"], f"{here}.from", context), here, context))
            if not file.is_file():
                raise InputError(
                    f"{context.path}: {here}.from", str(file), "an existing parameter file"
                )
            ros_args += ["--params-file", str(file)]
            continue
        name = _substitute(_string(entry["name"], f"{here}.name", context), here, context)
        value = _parameter_value(entry["value"], f"{here}.value", context)
        ros_args += ["-p", f"{name}:={ros_value(value)}"]
    return ros_args


def _remaps(entries: Any, where: str, context: _Context) -> list[str]:
    if entries is None:
        return []
    if not isinstance(entries, list) or not entries:
        raise InputError(f"{context.path}: {where}", entries, "a list of {from: name, to: name}")
    ros_args: list[str] = []
    for index, entry in enumerate(entries):
        here = f"{where}[{index}]"
        if not isinstance(entry, dict) or frozenset(entry) != SUPPORTED_REMAP_KEYS:
            raise InputError(f"{context.path}: {here}", entry, "{from: <name>, to: <name>}")
        old = _substitute(_string(entry["from"], f"{here}.from", context), here, context)
        new = _substitute(_string(entry["to"], f"{here}.to", context), here, context)
        ros_args += ["-r", f"{old}:={new}"]
    return ros_args


def _string(value: Any, where: str, context: _Context) -> str:
    if not isinstance(value, str):
        raise InputError(f"{context.path}: {where}", value, "a string")
    return value


def _parameter_value(value: Any, where: str, context: _Context) -> Any:
    # launch_ros (Node.parse_nested_parameters, evaluate_parameters): a value with substitutions
    # is read as YAML once substituted; a plain string stays a string; other YAML values as is.
    if isinstance(value, list):
        return [_parameter_value(item, f"{where}[{i}]", context) for i, item in enumerate(value)]
    if isinstance(value, dict):
        raise InputError(
            f"{context.path}: {where}", value, "a scalar or a list (nested param: unsupported)"
        )
    if isinstance(value, str) and _SUBSTITUTION_START in value:
        text = _substitute(value, where, context)
        typed = yaml.safe_load(text) if text.strip() else text
        return text if typed is None or isinstance(typed, dict) else typed
    return value


def _substitute(text: str, where: str, context: _Context) -> str:
    """Evaluate every ``$(...)`` of a string (nested ones first)."""
    out: list[str] = []
    index = 0
    while True:
        start = text.find(_SUBSTITUTION_START, index)
        if start < 0:
            out.append(text[index:])
            return "".join(out)
        out.append(text[index:start])
        value, index = _one_substitution(text, start + 2, where, context)
        out.append(value)


def _one_substitution(text: str, index: int, where: str, context: _Context) -> tuple[str, int]:
    words: list[str] = []
    current: list[str] = []
    while index < len(text):
        if text.startswith(_SUBSTITUTION_START, index):
            value, index = _one_substitution(text, index + 2, where, context)
            current.append(value)
            continue
        char = text[index]
        index += 1
        if char == ")":
            if current:
                words.append("".join(current))
            return _evaluate(words, where, context), index
        if char.isspace():
            if current:
                words.append("".join(current))
                current = []
        else:
            current.append(char)
    raise InputError(f"{context.path}: {where}", text, "a closed $(...) substitution")


def _evaluate(words: list[str], where: str, context: _Context) -> str:
    name, args = (words[0], words[1:]) if words else ("", [])
    if name == "var" and len(args) == 1:
        if args[0] not in context.values:
            raise InputError(
                f"{context.path}: {where}", f"$(var {args[0]})", "a launch argument declared before"
            )
        return context.values[args[0]]
    if name == "find-pkg-share" and len(args) == 1:
        if args[0] == "polywear_ros":
            return str(share_dir())
        from ament_index_python.packages import (
            PackageNotFoundError,
            get_package_share_directory,
        )

        try:
            return str(get_package_share_directory(args[0]))
        except PackageNotFoundError as exc:
            raise InputError(
                f"{context.path}: {where}",
                f"$(find-pkg-share {args[0]})",
                "a package on the ament index",
            ) from exc
    if name == "dirname" and not args:
        return str(context.path.parent)
    raise InputError(
        f"{context.path}: {where}",
        "$(" + " ".join(words) + ")",
        "one of the substitutions polywear launch evaluates: $(var NAME), "
        "$(find-pkg-share PKG), $(dirname)",
    )
