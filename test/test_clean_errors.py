r"""The 11 bad inputs of issue 15 item 5: each gives one line naming the input, exit code 2.

Each case was reproduced first (before docs/decisions.md D49): a header-only CSV
(IndexError), ``delimiter: "\\n"`` (TypeError from numpy), a non-UTF-8 OOR CSV
(UnicodeDecodeError), an alert log that is a directory (fixed by D42, kept here), parameter
files that passed the project's check but not rcl's (four kinds), a YAML bomb (the error's
``repr`` ran for minutes), cells of 1e308 (inf in the bag, exit 0), a late timestamp error (a
partial bag left) and ``samples_per_revolution: 9`` (accepted at start). The CLI runs in-process
(:func:`polywear_ros.cli.main.main`), as the command does.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fuzzing import private_domain, require_ros

from polywear_ros.cli.main import main
from polywear_ros.core.bounds import MAX_VALUE_CHARS, quote
from polywear_ros.core.errors import BagError, ConfigError, InputError
from polywear_ros.io.config import (
    load_parameter_file,
    load_yaml,
    rcl_scalar,
    read_ros_parameter_file,
    validate_parameters,
)
from polywear_ros.io.schemas import BAG_REPLAY, MONITOR, OOR_ESTIMATOR, SCHEMAS, TRACK_EXCITATION
from polywear_ros.io.staging import staged_directory
from polywear_ros.physics.oor.profile import load_oor_csv


@pytest.fixture(scope="module")
def ros() -> None:
    """Rclpy and the built interfaces (no ROS graph is started)."""
    require_ros()


HEADER = "time_s,axle1_left_z,speed_mps\n"


def _one_line_exit_2(capsys: pytest.CaptureFixture[str], argv: list[str], *needles: str) -> str:
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


def _rows(n: int, value: str = "0.5", fs: float = 1000.0) -> str:
    return "".join(f"{i / fs!r},{value},10.0\n" for i in range(n))


@pytest.fixture
def config(tmp_path: Path) -> Path:
    path = tmp_path / "convert.yaml"
    path.write_text("block_samples: 10\nchannels:\n  axle1_left_z: {}\n")
    return path


def _convert(
    capsys: pytest.CaptureFixture[str], csv: Path, config: Path, out: Path, *needles: str
) -> str:
    line = _one_line_exit_2(
        capsys, ["bag", "convert", str(csv), "--config", str(config), "-o", str(out)], *needles
    )
    assert not out.exists()
    assert not [p for p in out.parent.iterdir() if ".partial-" in p.name]  # no staging folder
    return line


# -- CSV: shape, delimiter, encoding --------------------------------------------------------------


@pytest.mark.parametrize("text", [HEADER, HEADER.strip(), HEADER + "\n\n", "\n" + _rows(5)])
def test_header_only_or_no_header_csv(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, config: Path, text: str
) -> None:
    csv = tmp_path / "in.csv"
    csv.write_text(text)
    _convert(capsys, csv, config, tmp_path / "out", str(csv))


@pytest.mark.parametrize("header", ["time_s,,speed_mps", "time_s,time_s,speed_mps"])
def test_header_with_blank_or_repeated_column(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, config: Path, header: str
) -> None:
    csv = tmp_path / "in.csv"
    csv.write_text(header + "\n" + _rows(20))
    _convert(capsys, csv, config, tmp_path / "out", "line 1 (header)", "distinct")


@pytest.mark.parametrize("delimiter", ["\\n", "\\r", "", ",,", "1", "-", ".", "e", '\\"', "#"])
def test_bad_delimiter_in_convert_config(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, delimiter: str
) -> None:
    config = tmp_path / "c.yaml"
    config.write_text(f'delimiter: "{delimiter}"\nchannels:\n  axle1_left_z: {{}}\n')
    csv = tmp_path / "in.csv"
    csv.write_text(HEADER + _rows(20))
    _convert(capsys, csv, config, tmp_path / "out", "parameter 'delimiter'", "one character")


@pytest.mark.parametrize("delimiter", [";", "\t", "|", " "])
def test_good_delimiters_convert(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, delimiter: str
) -> None:
    config = tmp_path / "c.yaml"
    config.write_text(
        f'delimiter: "{delimiter}"\nblock_samples: 10\nchannels:\n  axle1_left_z: {{}}\n'
    )
    csv = tmp_path / "in.csv"
    csv.write_text((HEADER + _rows(20)).replace(",", delimiter))
    assert (
        main(["bag", "convert", str(csv), "--config", str(config), "-o", str(tmp_path / "o")]) == 0
    )
    assert "Messages:" in capsys.readouterr().out


def _oor_csv(path: Path) -> Path:
    angles = np.arange(0.0, 360.0, 5.0)
    values = 10.0 * np.cos(np.deg2rad(angles) * 3)
    rows = "".join(f"{a},{v}\n" for a, v in zip(angles, values, strict=True))
    path.write_text("angle_deg,r_um\n" + rows)
    return path


def test_non_utf8_oor_csv(tmp_path: Path) -> None:
    good = _oor_csv(tmp_path / "good.csv")
    assert load_oor_csv(good).shape == (4096,)  # the same file, UTF-8, is imported
    bad = tmp_path / "latin1.csv"
    data = good.read_bytes().replace(b"angle_deg", b"angle_\xb0")  # degree sign in Latin-1
    bad.write_bytes(data)
    with pytest.raises(InputError) as info:
        load_oor_csv(bad)
    text = str(info.value)
    assert str(bad) in text
    assert "0xb0 at line 1" in text
    assert "UTF-8" in text
    assert "\n" not in text


def test_non_utf8_convert_and_roughness_csv(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, config: Path
) -> None:
    from polywear_ros.physics.excitation.roughness import load_band_levels_csv

    csv = tmp_path / "in.csv"
    csv.write_bytes((HEADER + _rows(20)).encode() + b"0.5,\xff\xfe,10\n")
    _convert(capsys, csv, config, tmp_path / "out", "0xff at line 22", "UTF-8")
    bands = tmp_path / "bands.csv"
    bands.write_bytes(b"wavelength_m,level_db\n0.1,\xe9\n")
    with pytest.raises(InputError, match="UTF-8"):
        load_band_levels_csv(bands)


@pytest.mark.parametrize(
    ("data", "needle"),
    [
        (b"a,b\n1,2\x00\n", "two numeric columns"),
        (b"a,b\n" + b"1" * 200_000 + b",2\n", "field limit"),
    ],
)
def test_oor_csv_reader_errors_are_input_errors(tmp_path: Path, data: bytes, needle: str) -> None:
    path = tmp_path / "x.csv"
    path.write_bytes(data)
    with pytest.raises(InputError, match=needle):
        load_oor_csv(path)


@pytest.mark.parametrize("delimiter", ["\n", "", ";;", "5", "+"])
def test_oor_csv_bad_delimiter(tmp_path: Path, delimiter: str) -> None:
    with pytest.raises(InputError, match="delimiter"):
        load_oor_csv(_oor_csv(tmp_path / "good.csv"), delimiter=delimiter)


def test_alert_log_directory_is_refused(tmp_path: Path) -> None:
    """Fixed by D42 (test/test_alert_log_files.py runs the node); kept as a case of item 5."""
    from polywear_ros.programs.monitoring.alerts import AlertLog

    with pytest.raises(InputError, match="directory"):
        AlertLog(tmp_path)


# -- values after the float32 conversion, stamps, temp-then-rename -------------------------------


@pytest.mark.parametrize("value", ["1e308", "-3.5e38", "1e39"])
def test_cells_beyond_float32_are_refused(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, config: Path, value: str
) -> None:
    csv = tmp_path / "in.csv"
    rows = _rows(30).splitlines(keepends=True)
    rows[17] = rows[17].replace("0.5", value)
    csv.write_text(HEADER + "".join(rows))
    line = _convert(capsys, csv, config, tmp_path / "out", "line 19", "axle1_left_z", "float32")
    assert float(line.split("got ")[1].split(",")[0]) == float(value)


def test_largest_float32_cell_is_converted(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, config: Path
) -> None:
    from polywear_ros.io.bags import iter_decoded

    top = float(np.finfo(np.float32).max)
    csv = tmp_path / "in.csv"
    csv.write_text(HEADER + _rows(20, value=repr(top)))
    out = tmp_path / "out"
    assert main(["bag", "convert", str(csv), "--config", str(config), "-o", str(out)]) == 0
    capsys.readouterr()
    blocks = [m for t, _, m in iter_decoded(out) if t == "/polywear/axlebox/measured"]
    data = np.concatenate([np.asarray(m.data, np.float32) for m in blocks])
    assert data.size == 20
    assert np.all(data == np.float32(top))


def test_speed_beyond_bound_is_refused(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, config: Path
) -> None:
    csv = tmp_path / "in.csv"
    csv.write_text(HEADER + _rows(20).replace(",10.0", ",1e300"))
    _convert(capsys, csv, config, tmp_path / "out", "speed_mps", "120 m/s")


def test_late_stamp_error_leaves_no_bag(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    # the first 0.5 s of stamps are inside int32 seconds, the last ones past 2**31 s
    config = tmp_path / "c.yaml"
    config.write_text(
        f"start_time_s: {2.0**31 - 0.5!r}\nblock_samples: 10\nchannels:\n  axle1_left_z: {{}}\n"
    )
    csv = tmp_path / "in.csv"
    csv.write_text(HEADER + _rows(1000))
    _convert(capsys, csv, config, tmp_path / "out", "line 502", "stamp in [0, 2**31) s")


def test_failure_while_writing_leaves_no_bag(
    tmp_path: Path, config: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A failure after some blocks were written (here the 7th message): no bag, no folder."""
    from polywear_ros.io import convert

    real = convert.serialize
    calls = []

    def failing(msg: Any) -> bytes:
        calls.append(1)
        if len(calls) == 7:
            raise BagError("disk full (injected)")
        return real(msg)

    monkeypatch.setattr(convert, "serialize", failing)
    csv = tmp_path / "in.csv"
    csv.write_text(HEADER + _rows(100))
    out = tmp_path / "out"
    with pytest.raises(BagError, match="injected"):
        convert.convert_csv(csv, config, out)
    assert len(calls) == 7
    assert sorted(p.name for p in tmp_path.iterdir()) == ["convert.yaml", "in.csv"]


def _stage(target: Path, content: bytes | None, *, replace: bool = False) -> None:
    """Write ``<target>/bag.mcap`` through staged_directory; None: fail half way."""
    with staged_directory(target, replace=replace) as staged:
        staged.mkdir()
        (staged / "bag.mcap").write_bytes(content or b"half")
        assert not (target / "bag.mcap").exists() or replace
        if content is None:
            raise KeyboardInterrupt


def test_staged_directory_renames_only_on_success(tmp_path: Path) -> None:
    target = tmp_path / "bag"
    with pytest.raises(KeyboardInterrupt):
        _stage(target, None)
    assert sorted(tmp_path.iterdir()) == []
    _stage(target, b"new")
    assert (target / "bag.mcap").read_bytes() == b"new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bag"]
    with pytest.raises(BagError, match="exists already"):
        _stage(target, b"other")
    with pytest.raises(KeyboardInterrupt):
        _stage(target, None, replace=True)
    assert (target / "bag.mcap").read_bytes() == b"new"  # the old one is kept
    _stage(target, b"newer", replace=True)
    assert (target / "bag.mcap").read_bytes() == b"newer"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bag"]


# -- quoting bound and YAML aliases ---------------------------------------------------------------


def _laughs(levels: int) -> Any:
    value: Any = ["lol"] * 9
    for _ in range(levels):
        value = [value] * 9
    return value


def test_quote_is_bounded_for_huge_and_nested_values() -> None:
    for value in (_laughs(8), "x" * 10**7, b"\x00" * 10**6, {str(i): i for i in range(10**5)}):
        text = quote(value)
        assert len(text) <= MAX_VALUE_CHARS + 40
        assert len(str(InputError("x", value, "y"))) <= MAX_VALUE_CHARS + 60
    long_key = str(ConfigError("p.yaml", "k" * 10**6, "x" * 10**6, "a known parameter"))
    assert len(long_key) <= 2 * MAX_VALUE_CHARS + 100  # a name from a file is bounded too
    recursive: list[Any] = []
    recursive.append(recursive)
    assert len(quote(recursive)) <= MAX_VALUE_CHARS + 40
    assert quote([1.5, "a"]) == "[1.5, 'a']"  # a short value is its repr
    assert (
        str(InputError("rate", -3.0, "a number >= 0")) == "rate: got -3.0, expected a number >= 0"
    )


def _bomb(levels: int = 8) -> str:
    text = 'l0: &l0 "lol"\n'
    for i in range(1, levels + 1):
        text += f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]\n"
    return text


def test_yaml_bomb_parameter_file_and_convert_config(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    params = tmp_path / "bomb.yaml"
    params.write_text("monitor:\n  ros__parameters:\n    " + _bomb().replace("\n", "\n    "))
    with pytest.raises(ConfigError, match="aliases") as info:
        load_parameter_file(params, "monitor")
    assert len(str(info.value)) < 400
    config = tmp_path / "convert.yaml"
    config.write_text(_bomb() + "channels: *l8\n")
    csv = tmp_path / "in.csv"
    csv.write_text(HEADER + _rows(20))
    _convert(capsys, csv, config, tmp_path / "out", str(config), "more than 100000 YAML nodes")
    with pytest.raises(ConfigError, match="more than 50 YAML nodes"):
        load_yaml(config, max_nodes=50)
    small = tmp_path / "small.yaml"
    small.write_text("a: &x {scale: 2.0}\nb: *x\n")  # a small alias is fine outside rcl files
    assert load_yaml(small) == {"a": {"scale": 2.0}, "b": {"scale": 2.0}}
    with pytest.raises(ConfigError, match="without aliases"):
        load_yaml(small, allow_aliases=False)


def test_deeply_nested_yaml(tmp_path: Path) -> None:
    path = tmp_path / "deep.yaml"
    path.write_text("n:\n  ros__parameters:\n    a: " + "[" * 1200 + "]" * 1200 + "\n")
    with pytest.raises(ConfigError):
        load_parameter_file(path, "n")
    with pytest.raises(ConfigError):
        load_yaml(path)


# -- parameter files as rcl reads them ------------------------------------------------------------

#: Files the old check accepted (or crashed on) that rcl refuses or types differently, with the
#: text of the one-line error. rcl's behaviour for each is checked in
#: test_rcl_agrees_on_the_cases (rclpy.init with --params-file).
RCL_CASES: dict[str, tuple[str, str]] = {
    "mixed array": ("bag_replay:\n  ros__parameters:\n    topics: [a, 1]\n", "one type"),
    "alias": (
        "bag_replay:\n  ros__parameters:\n    rate: &r 2.0\n    clock_rate_hz: *r\n",
        "alias",
    ),
    "no value": ("bag_replay:\n  ros__parameters:\n    bag_path:\n", "no value"),
    "value before ros__parameters": ("bag_replay:\n  rate: 2.0\n", "before ros__parameters"),
    "other node not a mapping": ("other: 5\nbag_replay:\n  ros__parameters: {}\n", "other"),
    "ros__parameters scalar": ("bag_replay:\n  ros__parameters: 5\n", "a mapping of parameters"),
    "top-level list": ("- 1\n- 2\n", "<top level>"),
    "a tag alone": ("!\n", "<top level>"),  # found by make fuzz: taken as an empty file
    # found by make fuzz: the section applies to the node (rcl's wildcard match), was not read
    "wildcard namespace section": (
        "/**:\n  bag_replay:\n    ros__parameters:\n      bag_path: 5\n",
        "a string",
    ),
    "y is a bool for a string": ("bag_replay:\n  ros__parameters:\n    bag_path: y\n", "a string"),
    "double for an integer": (
        "bag_replay:\n  ros__parameters:\n    wait_for_subscribers: 1.0\n",
        "without a decimal point",
    ),
    "tilde is a string": ("bag_replay:\n  ros__parameters:\n    rate: ~\n", "a number"),
    "nested unknown key": ("bag_replay:\n  ros__parameters:\n    rate:\n      x: 1.0\n", "rate.x"),
    # found by test_fuzz_parameter_files_against_rcl (make fuzz): rclpy raised at start
    "use_sim_time not a bool": (
        "bag_replay:\n  ros__parameters:\n    use_sim_time: 5\n",
        "true or false",
    ),
    "qos override of a wrong type": (
        (
            "bag_replay:\n  ros__parameters:\n    qos_overrides:\n      /clock:\n"
            "        publisher:\n          depth: deep\n"
        ),
        "an integer >= 0",
    ),
    "unknown qos policy": (
        "bag_replay:\n  ros__parameters:\n    qos_overrides./clock.publisher.speed: 1\n",
        "a policy among",
    ),
}


@pytest.mark.parametrize("case", sorted(RCL_CASES))
def test_parameter_file_checked_as_rcl_reads_it(tmp_path: Path, case: str) -> None:
    text, needle = RCL_CASES[case]
    path = tmp_path / "p.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        validate_parameters(
            BAG_REPLAY, load_parameter_file(path, "bag_replay"), str(path), rcl_types=True
        )
    message = str(info.value)
    assert needle in message
    assert str(path) in message
    assert "\n" not in message


def test_parameter_file_forms_rcl_accepts(tmp_path: Path) -> None:
    path = tmp_path / "p.yaml"
    path.write_text(
        "/**:\n  ros__parameters:\n    rate: 5\n    vehicle_id: v1\n"
        "/ns:\n  bag_replay:\n    ros__parameters:\n      rate: 9.0\n"
        "bag_replay:\n  ros__parameters:\n    clock_rate_hz: 1e3\n    loop: yes\n"
        "    topics: ['5', b]\n    qos_overrides:\n      /clock:\n        publisher:\n"
        "          depth: 3\n"
    )
    sections = read_ros_parameter_file(path)
    assert sections["/ns/bag_replay"] == {"rate": 9.0}
    values = load_parameter_file(path, "bag_replay")
    assert values["qos_overrides./clock.publisher.depth"] == 3
    checked = validate_parameters(BAG_REPLAY, values, str(path), rcl_types=True)
    assert checked["rate"] == 5.0
    assert isinstance(checked["rate"], float)
    assert checked["clock_rate_hz"] == 1000.0
    assert checked["loop"] is True
    assert checked["topics"] == ["5", "b"]
    assert checked["vehicle_id"] == "v1"


def test_sections_match_the_node_as_rcl_matches_them() -> None:
    from polywear_ros.io.config import node_identity_from_argv, section_matches

    for key in ("/**", "monitor", "/monitor", "/**/monitor", "/*", "/**/*"):
        assert section_matches(key, "/monitor"), key
    for key in ("/ns/monitor", "/*/monitor", "monitor2", "/**/other"):
        assert not section_matches(key, "/monitor"), key
    for key in ("/ns/monitor", "/*/monitor", "/**/monitor", "/ns/*", "/**", "/ns/**"):
        assert section_matches(key, "/ns/monitor"), key
    assert not section_matches("monitor", "/ns/monitor")
    argv = ["x", "--ros-args", "-r", "__ns:=/veh1", "--remap", "__node:=mon", "-p", "a:=1"]
    assert node_identity_from_argv(argv, "monitor") == ("mon", "/veh1")
    assert node_identity_from_argv(["x"], "monitor") == ("monitor", "/")


def test_namespaced_node_checks_its_namespaced_section(tmp_path: Path) -> None:
    path = _write(
        tmp_path / "p.yaml",
        "/veh1/monitor:\n  ros__parameters:\n    samples_per_revolution: 9\n"
        "monitor:\n  ros__parameters:\n    samples_per_revolution: 128\n",
    )
    assert load_parameter_file(path, "monitor") == {"samples_per_revolution": 128}
    values = load_parameter_file(path, "monitor", "/veh1")
    assert values == {"samples_per_revolution": 9}
    with pytest.raises(ConfigError, match="even"):
        validate_parameters(MONITOR, values, str(path), rcl_types=True)


def _rcl_outcome(tmp_path: Path, text: str, node: str = "bag_replay") -> dict[str, Any] | None:
    """What rcl makes of a parameter file: the node's overrides, or None if rcl refuses it."""
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node

    path = tmp_path / "rcl.yaml"
    path.write_text(text)
    context = Context()
    try:
        rclpy.init(
            args=["x", "--ros-args", "--params-file", str(path)],
            context=context,
            domain_id=private_domain(),
        )
    except Exception:  # rclpy's RCLError: "Couldn't parse params file"
        return None
    try:
        ros_node = Node(node, context=context)
        return {k: p.value for k, p in ros_node._parameter_overrides.items()}
    finally:
        rclpy.shutdown(context=context)


#: The cases rcl itself refuses (the others it reads, with other types than the old check).
RCL_REFUSES = (
    "a tag alone",
    "alias",
    "mixed array",
    "no value",
    "other node not a mapping",
    "ros__parameters scalar",
    "top-level list",
    "value before ros__parameters",
)
#: rcl reads it, then rclpy raises while making the node (a traceback before D49)
RCLPY_REFUSES = ("use_sim_time not a bool",)
RCL_RETYPES = tuple(sorted(set(RCL_CASES) - set(RCL_REFUSES) - set(RCLPY_REFUSES)))


def test_rclpy_raises_at_start_on_what_the_check_refuses(ros: None, tmp_path: Path) -> None:
    for case in RCLPY_REFUSES:
        text, _ = RCL_CASES[case]
        with pytest.raises(Exception, match="use_sim_time"):  # rclpy's own exception
            _rcl_outcome(tmp_path, text)


@pytest.mark.parametrize("case", RCL_REFUSES)
def test_rcl_refuses_what_the_reader_refuses(ros: None, tmp_path: Path, case: str) -> None:
    text, _ = RCL_CASES[case]
    with pytest.raises(ConfigError):
        read_ros_parameter_file(_write(tmp_path / "p.yaml", text))
    assert _rcl_outcome(tmp_path, text) is None, case


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


@pytest.mark.parametrize("case", RCL_RETYPES)
def test_rcl_types_the_values_as_the_reader_does(ros: None, tmp_path: Path, case: str) -> None:
    text, _ = RCL_CASES[case]
    ours = load_parameter_file(_write(tmp_path / "p.yaml", text), "bag_replay")
    theirs = _rcl_outcome(tmp_path, text)
    assert theirs is not None
    theirs.pop("use_sim_time", None)
    assert {k: (type(v), v) for k, v in ours.items()} == {
        k: (type(v), v) for k, v in theirs.items()
    }


SCALAR_TEXTS = [
    "5",
    "-5",
    "+5",
    "0x1f",
    "0X1F",
    "017",
    "08",
    "0",
    "00",
    "1e3",
    "1E3",
    "5.",
    "-.5",
    ".5",
    "1_000",
    "~",
    "null",
    "y",
    "n",
    "Yes",
    "NO",
    "on",
    "Off",
    "true",
    "TRUE",
    "tRue",
    "inf",
    "-inf",
    "Infinity",
    "nan",
    "NaN",
    ".nan",
    ".inf",
    "-.inf",
    "+.inf",
    "+.nan",
    "1e999",
    "-1e999",
    "1e-400",
    "4e-320",
    "0e999",
    "0x1p3",
    "0x",
    "0x.8p1",
    "99999999999999999999",
    "9223372036854775807",
    "9223372036854775808",
    "-9223372036854775808",
    "nan(abc)",
    "1.5e+3",
    "1.5e",
    "abc",
    "12abc",
    "0.0",
    "-0",
    "0b101",
    "1__0",
]


def test_rcl_scalar_matches_rcl(ros: None, tmp_path: Path) -> None:
    """The scalar typing against rcl itself, one parameter per text (59 texts)."""
    lines = "".join(f"    k{i}: {t}\n" for i, t in enumerate(SCALAR_TEXTS))
    theirs = _rcl_outcome(tmp_path, "n:\n  ros__parameters:\n" + lines, node="n")
    assert theirs is not None
    for i, text in enumerate(SCALAR_TEXTS):
        ours, rcl = rcl_scalar(text), theirs[f"k{i}"]
        assert type(ours) is type(rcl), (text, ours, rcl)
        assert ours == rcl or (isinstance(rcl, float) and math.isnan(rcl) and math.isnan(ours)), (
            text
        )


def test_integer_launch_value_for_a_float_parameter_starts_the_node(
    ros: None,
) -> None:
    """``rate:=5`` reaches rclpy as an integer; the node takes it as 5.0 (rclpy refuses it)."""
    import rclpy
    from rclpy.context import Context
    from rclpy.exceptions import InvalidParameterTypeException
    from rclpy.node import Node

    from polywear_ros.nodes.base import PolywearNode

    args = ["--ros-args", "-p", "rate:=5", "-p", "band_m:=[2, 40]", "-p", "spacing_m:=abc"]
    context = Context()
    rclpy.init(args=["x", *args], context=context, domain_id=private_domain())
    try:
        plain = Node("plain", context=context)
        with pytest.raises(InvalidParameterTypeException):
            plain.declare_parameter("rate", 1.0)  # what happened before D49
        plain.destroy_node()
        node = PolywearNode("bag_replay", BAG_REPLAY, context=context)
        assert node.params["rate"] == 5.0
        assert isinstance(node.params["rate"], float)
        node.destroy_node()
        with pytest.raises(ConfigError, match=r"spacing_m.*'abc'"):
            PolywearNode("track_excitation", TRACK_EXCITATION, context=context)
    finally:
        rclpy.shutdown(context=context)


# -- cross-parameter constraints at start ---------------------------------------------------------

CROSS_CASES: list[tuple[str, dict[str, Any], str]] = [
    ("monitor", {"samples_per_revolution": 9}, "even"),
    ("monitor", {"samples_per_revolution": 128, "max_order": 33}, "samples_per_revolution / 4"),
    ("monitor", {"window_revolutions": 4, "hop_revolutions": 5}, "hop_revolutions at most"),
    ("monitor", {"history_max_points": 2, "forecast_min_points": 3}, "history_max_points"),
    ("monitor", {"reference_duration_s": 1.0, "comparison_window_s": 2.0}, "reference_duration_s"),
    ("oor_estimator", {"mode": "measured", "samples_per_revolution": 100}, "/ 4"),
    ("oor_estimator", {"mode": "simulation", "grid_size": 64, "max_order": 32}, "grid_size"),
    ("track_excitation", {"band_m": [50.0, 1.0]}, "shortest < longest"),
    ("track_excitation", {"band_m": [1.0, 50.0], "spacing_m": 0.6}, "half the shortest"),
    ("track_excitation", {"rail_roughness_band_m": [0.4]}, "two band"),
    (
        "vehicle_dynamics",
        {"speed_profile_time_s": [0.0, 5.0], "speed_profile_mps": [10.0]},
        "one speed",
    ),
    (
        "vehicle_dynamics",
        {"speed_profile_time_s": [0.0, 5.0, 5.0], "speed_profile_mps": [1.0, 2.0, 3.0]},
        "strictly",
    ),
    (
        "vehicle_dynamics",
        {"speed_profile_time_s": [1.0], "speed_profile_mps": [1.0]},
        "starting at 0",
    ),
    ("vehicle_dynamics", {"dt_s": 1.0e-4, "output_rate_hz": 20000.0}, "1 / dt_s"),
]


@pytest.mark.parametrize(("node", "values", "needle"), CROSS_CASES)
def test_cross_parameter_constraints_at_start(
    node: str, values: dict[str, Any], needle: str
) -> None:
    with pytest.raises(ConfigError) as info:
        validate_parameters(SCHEMAS[node], values, "p.yaml")
    text = str(info.value)
    assert needle in text
    assert "p.yaml" in text
    for name in values:
        if name != "mode":
            assert name in text or needle in text


def test_defaults_and_shipped_values_pass_the_constraints() -> None:
    for schema in SCHEMAS.values():
        validate_parameters(schema, {})
    # the boundary of each inequality is accepted
    validate_parameters(MONITOR, {"samples_per_revolution": 160, "max_order": 40})
    validate_parameters(MONITOR, {"window_revolutions": 4, "hop_revolutions": 4})
    validate_parameters(
        OOR_ESTIMATOR, {"mode": "simulation", "samples_per_revolution": 9, "max_order": 100}
    )
    validate_parameters(TRACK_EXCITATION, {"band_m": [1.0, 50.0], "spacing_m": 0.5})


def test_odd_samples_per_revolution_is_what_the_pipeline_fails_on() -> None:
    """The constraint is the library's: the angle resampling refuses M = 9 at the first block."""
    from polywear_ros.programs.monitoring.config import MonitorConfig
    from polywear_ros.programs.monitoring.estimate import angle_domain_resample

    phi = np.linspace(0.0, 4.0 * math.pi, 400)
    with pytest.raises(InputError, match="even"):
        angle_domain_resample(np.sin(3 * phi), phi, 9)
    assert angle_domain_resample(np.sin(3 * phi), phi, 10).shape[-1] % 10 == 0
    with pytest.raises(ConfigError, match="samples_per_revolution"):
        MonitorConfig(samples_per_revolution=9)  # library callers get it at construction too
    with pytest.raises(ConfigError, match="hop_revolutions"):
        MonitorConfig(window_revolutions=4, hop_revolutions=8)


def test_monitor_params_file_with_odd_m_is_refused_before_ros(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    from polywear_ros.nodes.base import PolywearNode, run_node

    def never() -> PolywearNode:
        raise AssertionError("ROS was started")

    path = tmp_path / "monitor.yaml"
    path.write_text("monitor:\n  ros__parameters:\n    samples_per_revolution: 9\n")
    argv = ["monitor", "--ros-args", "--params-file", str(path)]
    assert run_node(never, "monitor", MONITOR, argv) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err
    assert "samples_per_revolution = 9" in err
    assert str(path) in err
