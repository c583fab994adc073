"""A checker of ROS 2 launch files in the YAML frontend, written from the frontend's sources.

Independent of :mod:`polywear_ros.cli.launch_file` (which runs a subset): this module knows the
tags and attributes the Jazzy-era parsers read, with their types, so that a file it accepts is
one ``ros2 launch`` parses. Sources (ros2/launch and ros2/launch_ros on GitHub, read with the
project's search tool, 2026-12-18; docs/decisions.md D28):

- launch_yaml/launch_yaml/parser.py (``Parser.load``: one root key) and
  launch/launch/frontend/parser.py (the root tag must be ``launch``);
- launch_yaml/launch_yaml/entity.py (a sub-entity is a mapping with one key, its tag; a list of
  entities is a list of mappings; ``get_attr`` does no type coercion, only a type check; an
  entity with children takes them as a list or as a ``children`` key; unread keys fail
  ``assert_entity_completely_parsed``);
- launch/launch/action.py (``if``, ``unless`` on every action);
- launch/launch/actions/declare_launch_argument.py (``arg``: name, default, description,
  choice list of ``value``);
- launch/launch/actions/execute_process.py (``executable``: cmd, cwd, name, on_exit (only
  ``shutdown``), launch-prefix, output, respawn, respawn_max_retries, respawn_delay,
  sigkill_timeout, sigterm_timeout, shell, emulate_tty, env list of name/value);
- launch/launch/actions/timer_action.py (``timer``: period (float or substitution),
  children, cancel_on_shutdown); launch_yaml/test/launch_yaml/test_timer.py shows the
  ``children`` form and that an integer period is accepted only from 2026 on (so: a float);
- launch_ros/launch_ros/actions/node.py (``node``: the ``executable`` attributes but ``cmd``,
  plus pkg, exec (required), name, namespace, exec_name, args, ros_args, remap list of
  from/to, param list of ``from`` or ``name`` with ``value`` or nested ``param``);
- the substitution names exposed by launch (var, env, optenv, find-exec, dirname, filename,
  anon, command, eval) and launch_ros (find-pkg-share, find-pkg-prefix, exec-in-pkg).
"""

from __future__ import annotations

from typing import Any

__all__ = ["GRAMMAR", "SUBSTITUTIONS", "check_launch_document"]

STR, BOOL, FLOAT, INT, ANY, ENTITIES = "str", "bool", "float", "int", "any", "entities"

_CONDITIONS = {"if": STR, "unless": STR}
_EXECUTE = {
    "cwd": STR,
    "name": STR,
    "on_exit": STR,
    "launch-prefix": STR,
    "output": STR,
    "respawn": BOOL,
    "respawn_max_retries": INT,
    "respawn_delay": FLOAT,
    "sigkill_timeout": FLOAT,
    "sigterm_timeout": FLOAT,
    "shell": BOOL,
    "emulate_tty": BOOL,
    "env": ENTITIES,
}
#: Tag -> attribute -> type (launch_yaml checks the YAML type, with strings allowed for
#: substitutions where the parser says ``can_be_str``).
GRAMMAR: dict[str, dict[str, str]] = {
    "arg": {**_CONDITIONS, "name": STR, "default": STR, "description": STR, "choice": ENTITIES},
    "executable": {**_CONDITIONS, **_EXECUTE, "cmd": STR},
    "node": {
        **_CONDITIONS,
        **_EXECUTE,
        "pkg": STR,
        "exec": STR,
        "exec_name": STR,
        "namespace": STR,
        "args": STR,
        "ros_args": STR,
        "remap": ENTITIES,
        "param": ENTITIES,
    },
    "timer": {**_CONDITIONS, "period": FLOAT, "children": ENTITIES, "cancel_on_shutdown": BOOL},
}
_REQUIRED = {"arg": {"name"}, "executable": {"cmd"}, "node": {"exec"}, "timer": {"period"}}
SUBSTITUTIONS = frozenset(
    {
        "var",
        "env",
        "optenv",
        "find-exec",
        "dirname",
        "filename",
        "anon",
        "command",
        "eval",
        "find-pkg-share",
        "find-pkg-prefix",
        "exec-in-pkg",
    }
)


def check_launch_document(document: Any) -> list[str]:
    """Everything in a parsed YAML launch file that the frontend would reject (empty: none)."""
    if not isinstance(document, dict) or len(document) != 1:
        return ["Expected only one root"]
    ((root, children),) = document.items()
    if root != "launch":
        return [f"Expected 'launch' as root tag, got {root!r}"]
    return _children(children, "launch")


def _children(children: Any, where: str) -> list[str]:
    if not isinstance(children, list):
        return [f"{where}: the children must be a list"]
    problems = []
    for index, child in enumerate(children):
        here = f"{where}[{index}]"
        if not isinstance(child, dict) or len(child) != 1:
            problems.append(f"{here}: a sub-entity must be a mapping with one key, its tag")
            continue
        ((tag, body),) = child.items()
        problems += _entity(tag, body, f"{here}.{tag}")
    return problems


def _entity(tag: str, body: Any, where: str) -> list[str]:
    if tag not in GRAMMAR:
        return [f"{where}: {tag!r} is not a tag this checker knows"]
    if not isinstance(body, dict):
        return [f"{where}: attributes must be a mapping"]
    attributes = GRAMMAR[tag]
    problems = [f"{where}: Unexpected key {key!r}" for key in body if key not in attributes]
    problems += [
        f"{where}: Can not find attribute {key!r}" for key in sorted(_REQUIRED[tag] - set(body))
    ]
    for key, value in body.items():
        kind = attributes.get(key)
        here = f"{where}.{key}"
        if kind is None:
            continue
        problems += _typed(kind, value, here)
        if isinstance(value, str):
            problems += _substitutions(value, here)
    if tag in ("node", "executable") and body.get("on_exit", "shutdown") != "shutdown":
        problems.append(f"{where}.on_exit: expected to be shutdown, got {body['on_exit']!r}")
    if tag == "timer":
        problems += _children(body.get("children"), f"{where}.children")
    if tag == "node":
        problems += _node_lists(body, where)
    if tag == "arg" and "choice" in body:
        problems += _entity_list(body["choice"], f"{where}.choice", [{"value"}])
    if "env" in body:
        problems += _entity_list(body["env"], f"{where}.env", [{"name", "value"}])
    return problems


def _typed(kind: str, value: Any, where: str) -> list[str]:
    if kind in (ANY, ENTITIES):
        return []
    ok = {
        STR: isinstance(value, str),
        BOOL: isinstance(value, bool | str),
        FLOAT: isinstance(value, float | str) and not isinstance(value, bool),
        INT: isinstance(value, int | str) and not isinstance(value, bool),
    }[kind]
    return [] if ok else [f"{where}: expected to be of type {kind}, got {type(value).__name__}"]


def _entity_list(value: Any, where: str, key_sets: list[set[str]]) -> list[str]:
    if not (isinstance(value, list) and value and isinstance(value[0], dict)):
        return [f"{where}: expected to be a list of dictionaries"]
    problems = []
    for index, entry in enumerate(value):
        here = f"{where}[{index}]"
        if not isinstance(entry, dict) or set(entry) not in key_sets:
            problems.append(f"{here}: expected one of the key sets {key_sets}, got {entry!r}")
            continue
        for key, item in entry.items():
            if key != "value" and not isinstance(item, str):
                problems.append(f"{here}.{key}: expected to be of type str")
            if isinstance(item, str):
                problems += _substitutions(item, f"{here}.{key}")
    return problems


def _node_lists(body: dict[str, Any], where: str) -> list[str]:
    problems = []
    if "remap" in body:
        problems += _entity_list(body["remap"], f"{where}.remap", [{"from", "to"}])
    if "param" in body:
        # launch_ros Node.parse_nested_parameters: 'from' (a file) or 'name' with 'value' or
        # nested 'param' entries, never both.
        problems += _entity_list(
            body["param"], f"{where}.param", [{"from"}, {"name", "value"}, {"name", "param"}]
        )
    return problems


def _substitutions(text: str, where: str) -> list[str]:
    problems = []
    depth = 0
    index = 0
    while index < len(text):
        if text.startswith("$(", index):
            depth += 1
            index += 2
            name = ""
            while index < len(text) and not text[index].isspace() and text[index] not in "()":
                name += text[index]
                index += 1
            if name not in SUBSTITUTIONS:
                problems.append(f"{where}: unknown substitution $({name} ...)")
            continue
        if text[index] == ")" and depth:
            depth -= 1
        index += 1
    if depth:
        problems.append(f"{where}: an unclosed $(...) substitution")
    return problems
