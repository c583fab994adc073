"""The shipped launch files are ROS 2 launch files, and ``polywear launch`` reads them as one.

Every ``launch/*.launch.yaml`` is checked against the YAML frontend's grammar
(test/launch_grammar.py, written from the sources of ros2/launch and ros2/launch_ros, listed
there): what ``ros2 launch`` would reject fails here. The subset ``polywear launch`` runs must
lie inside that grammar, and its command lines are compared with the ones written out by hand
from launch_ros's Node action (``-r __node:=``, ``-r __ns:=``, ``--params-file``, ``-p``,
``-r from:=to``).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import ROOT, polywear
from launch_grammar import GRAMMAR, SUBSTITUTIONS, check_launch_document

from polywear_ros.cli import launch_file
from polywear_ros.cli.launch_file import declared_arguments, find_launch_file, load_launch_file
from polywear_ros.core.errors import InputError
from polywear_ros.io.schemas import SCHEMAS

LAUNCH_FILES = sorted((ROOT / "launch").glob("*.launch.yaml"))
_IDS = [p.name for p in LAUNCH_FILES]


def _write(tmp_path: Path, text: str, name: str = "t.launch.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_the_launch_folder_holds_launch_files_only() -> None:
    assert {p.name for p in (ROOT / "launch").iterdir()} == set(_IDS)
    assert {"demo.launch.yaml", "bag_roundtrip.launch.yaml"} <= set(_IDS)


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=_IDS)
def test_shipped_launch_file_is_in_the_frontend_grammar(path: Path) -> None:
    assert check_launch_document(yaml.safe_load(path.read_text(encoding="utf-8"))) == []


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=_IDS)
def test_shipped_launch_file_loads_with_its_defaults(path: Path) -> None:
    plan = load_launch_file(path)
    assert plan.nodes
    for node in plan.nodes:
        assert node.package == "polywear_ros"
        assert node.executable in SCHEMAS
        # Every parameter file exists and has the node's section (the file's name = the node's).
        files = [node.ros_args[i + 1] for i, a in enumerate(node.ros_args) if a == "--params-file"]
        assert files
        for file in files:
            assert node.executable in yaml.safe_load(Path(file).read_text(encoding="utf-8"))
    assert {a.name for a in declared_arguments(path)} == set(plan.arguments)
    assert "bag" in plan.arguments  # the demo bag path is a launch argument


@pytest.mark.parametrize("path", LAUNCH_FILES, ids=_IDS)
def test_the_build_installs_the_launch_file_to_share(ros_env: dict[str, str], path: Path) -> None:
    # As ros2 launch polywear_ros <name> finds it: under share/polywear_ros (setup.py data_files).
    installed = find_launch_file("polywear_ros", path.name)
    assert installed.parent.name == "launch"
    assert installed.parent.parent.name == "polywear_ros"
    assert installed.read_bytes() == path.read_bytes()
    assert "share" in installed.parts


def test_the_build_installs_the_worked_examples_to_share(ros_env: dict[str, str]) -> None:
    # `polywear fleet example` reads its history from the share folder, not the source tree
    code = "from polywear_ros.programs.fleet import example; print(example.EXAMPLE_FILE)"
    shown = subprocess.run(
        [sys.executable, "-c", code], env=ros_env, capture_output=True, text=True, check=True
    ).stdout.strip()
    installed = Path(shown)
    assert installed.parts[-4:] == ("share", "polywear_ros", "data", "table5_1_history.yaml")
    assert installed.read_bytes() == (ROOT / "data" / "table5_1_history.yaml").read_bytes()


def test_the_subset_polywear_launch_runs_is_inside_the_grammar() -> None:
    for tag, attributes in launch_file.SUPPORTED_TAGS.items():
        assert tag in GRAMMAR, tag
        assert attributes <= set(GRAMMAR[tag]), attributes - set(GRAMMAR[tag])
    assert set(launch_file.SUPPORTED_SUBSTITUTIONS) <= SUBSTITUTIONS


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        # the old home-made suite format (issue 14: Jazzy rejects it)
        ("nodes:\n  - executable: bag_record\n", "Expected 'launch' as root tag"),
        ("launch:\n  - node: {pkg: p, exec: e, colour: red}\n", "Unexpected key 'colour'"),
        ("launch:\n  - node: {pkg: p, exec: e, on_exit: ignore}\n", "expected to be shutdown"),
        ("launch:\n  - node: {pkg: p}\n", "Can not find attribute 'exec'"),
        ("launch:\n  - arg: {name: rate, default: 4.0}\n", "expected to be of type str"),
        ("launch:\n  - timer: {period: 1, children: []}\n", "expected to be of type float"),
        ("launch:\n  - node: {pkg: p, exec: e, param: [{file: x}]}\n", "key sets"),
        ("launch:\n  - node: {pkg: p, exec: $(pkg-share p)}\n", "unknown substitution"),
        ("launch:\n  - node: {pkg: p, exec: $(var e}\n", "unclosed"),
    ],
)
def test_the_grammar_check_rejects_what_the_frontend_rejects(text: str, problem: str) -> None:
    problems = check_launch_document(yaml.safe_load(text))
    assert any(problem in p for p in problems), problems


def test_node_attributes_map_to_the_launch_ros_command_line(tmp_path: Path) -> None:
    params = _write(tmp_path, "/**:\n  ros__parameters: {}\n", "p.yaml")
    path = _write(
        tmp_path,
        "launch:\n"
        "  - arg: {name: rate, default: '4.0'}\n"
        "  - arg: {name: ns, default: train1}\n"
        "  - timer:\n      period: 0.5\n      children:\n"
        "        - timer:\n            period: 1.5\n            children:\n"
        "              - node:\n"
        "                  pkg: polywear_ros\n                  exec: bag_replay\n"
        "                  name: replay_front\n                  namespace: $(var ns)\n"
        "                  args: --one 'two three'\n"
        "                  param:\n"
        "                    - from: $(dirname)/p.yaml\n"
        "                    - {name: rate, value: $(var rate)}\n"
        "                    - {name: label, value: '4.0'}\n"
        "                    - {name: count, value: 3}\n"
        "                    - {name: topics, value: [/a, /b]}\n"
        "                    - {name: tag, value: x$(var rate)}\n"
        "                  remap: [{from: /polywear/alerts, to: alerts}]\n"
        "                  on_exit: shutdown\n"
        "                  output: screen\n",
    )
    plan = load_launch_file(path, {"rate": "5.0"})
    (node,) = plan.nodes
    assert node.name == "train1/replay_front"
    assert node.delay_s == 2.0
    assert node.on_exit == "shutdown"
    assert node.args == ("--one", "two three")
    assert node.ros_args == (
        "-r",
        "__node:=replay_front",
        "-r",
        "__ns:=/train1",
        "--params-file",
        str(params),
        "-p",
        "rate:=5.0",  # substituted, then read as YAML: a float
        "-p",
        "label:='4.0'",  # a literal string stays a string
        "-p",
        "count:=3",
        "-p",
        "topics:=[/a, /b]",
        "-p",
        "tag:=x5.0",
        "-r",
        "/polywear/alerts:=alerts",
    )
    assert plan.arguments == {"rate": "5.0", "ns": "train1"}


@pytest.mark.parametrize(
    ("body", "arguments", "needle"),
    [
        ("  - group: {children: []}\n", {}, "'group'"),
        ("  - node: {pkg: polywear_ros, exec: monitor, respawn: true}\n", {}, "'respawn'"),
        ("  - node: {pkg: polywear_ros, exec: monitor, on_exit: restart}\n", {}, "'restart'"),
        ("  - node: {pkg: polywear_ros, exec: $(env HOME)}\n", {}, "$(env HOME)"),
        ("  - arg: {name: bag}\n", {}, "'bag'"),
        ("  - arg: {name: bag, default: x}\n", {"bgg": "y"}, "'bgg'"),
        ("  - node: {pkg: polywear_ros, exec: monitor, name: 2nd}\n", {}, "'2nd'"),
        ("  - node: {pkg: polywear_ros, exec: monitor, param: [{from: nope.yaml}]}\n", {}, "nope"),
        ("  - arg: {name: rate, default: 4.0}\n", {}, "4.0"),
    ],
)
def test_anything_outside_the_subset_is_a_one_line_error_naming_it(
    tmp_path: Path, body: str, arguments: dict[str, str], needle: str
) -> None:
    path = _write(tmp_path, "launch:\n" + body)
    with pytest.raises(InputError) as info:
        load_launch_file(path, arguments)
    message = str(info.value)
    assert needle in message
    assert str(path) in message
    assert "\n" not in message


def test_cli_bad_launch_file_is_one_line_with_exit_code_2(tmp_path: Path) -> None:
    path = _write(tmp_path, "nodes:\n  - executable: bag_record\n")
    result = polywear(["launch", str(path)])
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0
    assert "'launch' as root tag" in result.stderr
    assert str(path) in result.stderr


def test_cli_show_args_lists_the_declared_arguments() -> None:
    result = polywear(["launch", "--show-args", str(ROOT / "launch" / "demo.launch.yaml")])
    assert result.returncode == 0, result.stderr
    names = [line.split(" ", 1)[0] for line in result.stdout.splitlines()]
    assert names == ["bag", "rate", "alert_log"]


def test_polywear_demo_starts_the_nodes_of_the_demo_launch_file(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    from polywear_ros.cli.demo import DEMO_SUITE, _suite_nodes

    bag = tmp_path / "bag"
    nodes, notes = _suite_nodes(bag, 5.0, tmp_path)
    assert notes == []
    assert DEMO_SUITE.name == "demo.launch.yaml"
    assert [n.executable for n in nodes] == [
        "oor_estimator",
        "monitor",
        "vehicle_dynamics",
        "bag_replay",
    ]
    replay = nodes[-1]
    assert replay.delay_s == 1.0  # the timer
    assert f"bag_path:={bag}" in replay.ros_args
    assert "rate:=5.0" in replay.ros_args
    assert f"alert_log:={tmp_path / 'alerts.jsonl'}" in nodes[1].ros_args
    assert "realtime_factor:=5.0" in nodes[2].ros_args
    assert [n.on_exit for n in nodes] == ["shutdown", "shutdown", "ignore", "ignore"]
