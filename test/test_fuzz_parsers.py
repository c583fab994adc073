"""Fuzz targets of the file inputs (issue 15 item 7, docs/decisions.md D49).

Each target feeds generated or mutated input to a library call and accepts only a result or a
one-line project error (test/fuzzing.py): the bag reading wrapper on mutated bags, ``bag
convert`` on generated CSVs and configs, the OOR CSV import, the parameter files (and, where
the reader accepts one, rcl must accept it with the same values), and the alert-log restore.
"""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fuzzing import fuzz_settings, outcome, private_domain, require_ros
from hypothesis import given
from hypothesis import strategies as st

from polywear_ros.io.bags import bag_info, iter_decoded
from polywear_ros.io.config import load_parameter_file, read_ros_parameter_file, validate_parameters
from polywear_ros.io.convert import convert_csv
from polywear_ros.io.samplebag import write_sample_bag
from polywear_ros.io.schemas import BAG_REPLAY
from polywear_ros.physics.oor.profile import load_oor_csv

pytestmark = pytest.mark.fuzz


@pytest.fixture(scope="module")
def ros() -> None:
    """Rclpy and the built interfaces (no ROS graph is started)."""
    require_ros()


# -- the bag reading wrapper: mutated bags -------------------------------------------------------


@pytest.fixture(scope="module")
def small_bag(tmp_path_factory: pytest.TempPathFactory) -> tuple[bytes, str, str]:
    """A 0.3 s bag of 2 channels at 1 kHz: (the .mcap bytes, its name, metadata.yaml)."""
    path = tmp_path_factory.mktemp("bag") / "small"
    write_sample_bag(path, duration_s=0.3, channels=2, sample_rate_hz=1000.0)
    mcap = next(path.glob("*.mcap"))
    return mcap.read_bytes(), mcap.name, (path / "metadata.yaml").read_text()


MUTATION = st.one_of(
    st.tuples(st.just("flip"), st.floats(0.0, 1.0), st.integers(0, 7)),
    st.tuples(st.just("truncate"), st.floats(0.0, 1.0), st.just(0)),
    st.tuples(st.just("insert"), st.floats(0.0, 1.0), st.binary(min_size=1, max_size=16)),
    st.tuples(st.just("zero"), st.floats(0.0, 1.0), st.integers(1, 64)),
)


def _mutate(data: bytes, mutations: list[tuple[str, float, Any]]) -> bytes:
    out = bytearray(data)
    for kind, where, arg in mutations:
        k = min(int(where * len(out)), max(len(out) - 1, 0))
        if kind == "flip" and out:
            out[k] ^= 1 << arg
        elif kind == "truncate":
            del out[k:]
        elif kind == "insert":
            out[k:k] = arg
        elif kind == "zero":
            out[k : k + arg] = bytes(len(out[k : k + arg]))
    return bytes(out)


def _read_all(path: Path) -> int:
    info = bag_info(path)
    count = sum(1 for _ in iter_decoded(path))
    return count + 0 * info.message_count


@fuzz_settings(40)
@given(mutations=st.lists(MUTATION, min_size=1, max_size=4), in_metadata=st.booleans())
def test_fuzz_mutated_bag_reading(
    small_bag: tuple[bytes, str, str],
    tmp_path_factory: pytest.TempPathFactory,
    mutations: list[tuple[str, float, Any]],
    in_metadata: bool,
) -> None:
    data, name, metadata = small_bag
    path = tmp_path_factory.mktemp("mutated") / "bag"
    path.mkdir()
    if in_metadata:  # the metadata is mutated instead of the MCAP file
        (path / name).write_bytes(data)
        (path / "metadata.yaml").write_bytes(_mutate(metadata.encode(), mutations))
    else:
        (path / name).write_bytes(_mutate(data, mutations))
        (path / "metadata.yaml").write_text(metadata)
    outcome(lambda: _read_all(path))


# -- bag convert: generated CSVs and configs -----------------------------------------------------

CELL = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**20), 10**20).map(str),
    st.sampled_from(["", " ", "nan", "1e308", "-1e39", "0x10", "1,5", "abc", '"1"', "1e-400"]),
)
COLUMNS = ("time_s", "axle1_left_z", "speed_mps", "enc")


@st.composite
def _convert_inputs(draw: st.DrawFn) -> tuple[str, str]:
    delimiter = draw(st.sampled_from([",", ",", ",", ";", "\t", " ", "|", "\n", "1", ".", "é"]))
    header = draw(st.lists(st.sampled_from(COLUMNS), min_size=0, max_size=5))
    if draw(st.booleans()):
        header = list(COLUMNS[:3])
    n = draw(st.integers(0, 40))
    fs = draw(st.sampled_from([1000.0, 5000.0, 10.0, 1e6]))
    rows = []
    for i in range(n):
        cells = [repr(i / fs), "0.5", "10.0", repr(float(i))][: len(header)]
        for j in range(len(cells)):  # a few cells replaced by generated ones
            if draw(st.integers(0, 30)) == 0:
                cells[j] = draw(CELL)
        if draw(st.integers(0, 40)) == 0:
            cells = cells[:-1]
        rows.append(delimiter.join(cells))
    csv = delimiter.join(header) + "\n" + "\n".join(rows) + draw(st.sampled_from(["", "\n"]))
    options = draw(
        st.fixed_dictionaries(
            {},
            optional={
                "block_samples": st.integers(-2, 50),
                "start_time_s": st.one_of(st.floats(-10.0, 3e9), st.just(2.0**31 - 0.01)),
                "speed_scale": st.floats(allow_nan=True, allow_infinity=True),
                "rate_tolerance": st.floats(0.0, 2.0),
                "sample_rate_hz": st.sampled_from([1000.0, 5000.0, 0.0, -1.0]),
                "encoders": st.just({"axle1": {"angle_column": "enc", "unit": "rad"}}),
                "encoder_rate_hz": st.floats(0.1, 1e4),
            },
        )
    )
    scale = draw(st.sampled_from([1.0, 9.80665, 1e300, -2.0]))
    config = {"channels": {"axle1_left_z": {"scale": scale}}, "delimiter": delimiter, **options}
    return csv, json.dumps(config, allow_nan=True)  # JSON is YAML (NaN written as NaN: a str)


@fuzz_settings(40)
@given(inputs=_convert_inputs())
def test_fuzz_bag_convert(
    tmp_path_factory: pytest.TempPathFactory, inputs: tuple[str, str]
) -> None:
    csv_text, config_text = inputs
    folder = tmp_path_factory.mktemp("convert")
    csv, config, out = folder / "in.csv", folder / "c.yaml", folder / "out"
    csv.write_text(csv_text)
    config.write_text(config_text)
    result, error = outcome(lambda: convert_csv(csv, config, out))
    if error is not None:  # nothing is left behind
        assert not out.exists()
        assert sorted(p.name for p in folder.iterdir()) == ["c.yaml", "in.csv"]
        return
    assert result is not None
    assert result.n_blocks >= 1
    for topic, _, msg in iter_decoded(out):  # what was written is finite, in float32 too
        if topic == "/polywear/axlebox/measured":
            assert np.isfinite(np.asarray(msg.data, np.float32)).all()
            assert math.isfinite(msg.speed_mps)
            assert math.isfinite(msg.distance_m)


# -- the OOR CSV import ----------------------------------------------------------------------------


@st.composite
def _oor_csv(draw: st.DrawFn) -> bytes:
    n = draw(st.integers(0, 80))
    closing = draw(st.booleans())
    angles = np.linspace(0.0, 360.0, n, endpoint=closing) if n else np.zeros(0)
    orders = draw(st.integers(1, 30))
    amplitude = draw(st.sampled_from([10.0, 1e-12, 1e6, 0.0]))
    lines = [f"{a!r},{amplitude * math.cos(orders * math.radians(a))!r}" for a in angles]
    for _ in range(draw(st.integers(0, 3))):  # a few lines replaced or inserted
        k = draw(st.integers(0, max(len(lines), 1)))
        line = draw(
            st.one_of(
                st.text(max_size=20),
                st.tuples(CELL, CELL).map(",".join),
                st.just("# comment"),
                st.just("angle,value"),
            )
        )
        lines.insert(k, line)
    data = ("\n".join(lines)).encode("utf-8", errors="surrogatepass")
    if draw(st.integers(0, 10)) == 0:
        data = data[: draw(st.integers(0, len(data)))] + draw(st.binary(max_size=8))
    return data


@fuzz_settings(60)
@given(
    data=_oor_csv(),
    angle_unit=st.sampled_from(["deg", "rad", "m", "grad"]),
    value_unit=st.sampled_from(["um", "mm", "m"]),
    spikes=st.sampled_from(["keep", "remove", "remove_with_pits"]),
    method=st.sampled_from(["cubic", "linear", "fourier"]),
    delimiter=st.sampled_from([",", ";", "\n", ""]),
)
def test_fuzz_oor_csv_import(  # noqa: PLR0917 - hypothesis passes the options
    tmp_path_factory: pytest.TempPathFactory,
    data: bytes,
    angle_unit: Any,
    value_unit: Any,
    spikes: Any,
    method: Any,
    delimiter: str,
) -> None:
    path = tmp_path_factory.mktemp("oor") / "profile.csv"
    path.write_bytes(data)
    profile, _ = outcome(
        lambda: load_oor_csv(
            path,
            angle_unit=angle_unit,
            value_unit=value_unit,
            spikes=spikes,
            method=method,
            delimiter=delimiter,
            circumference_m=2.9,
            n=256,
        )
    )
    if profile is not None:
        assert profile.shape == (256,)
        assert np.isfinite(profile).all()


# -- the parameter files ---------------------------------------------------------------------------

SCALAR = st.one_of(
    st.sampled_from(
        ["5", "5.0", "1e3", "y", "no", "~", "''", "'5'", "0x10", "1_000", "abc", ".inf"]
    ),
    st.sampled_from(["-1", "2.5", "1000000", "true", "/tmp/x", "mcap", "[]", "!!str 5", "!!int 3"]),
    st.text(alphabet="ab1.-_ e", max_size=6),
)
NAMES = st.sampled_from(
    [s.name for s in BAG_REPLAY]
    + ["use_sim_time", "unknown", "a.b", "qos_overrides./diagnostics.publisher.depth"]
    + ["qos_overrides./diagnostics.publisher.reliability", "qos_overrides./x.publisher.speed"]
)


@st.composite
def _value(draw: st.DrawFn, depth: int = 0) -> str:
    kind = draw(st.integers(0, 5 if depth < 2 else 3))
    if kind <= 2:
        return draw(SCALAR)
    if kind == 3:
        return "[" + ", ".join(draw(st.lists(SCALAR, max_size=4))) + "]"
    if kind == 4:
        return "{" + ", ".join(f"{draw(NAMES)}: {draw(_value(depth + 1))}" for _ in range(2)) + "}"
    return "*a" if draw(st.booleans()) else "&a 1.5"


@st.composite
def _parameter_file(draw: st.DrawFn) -> str:
    sections = []
    for _ in range(draw(st.integers(0, 3))):
        node = draw(st.sampled_from(["bag_replay", "/bag_replay", "/**", "other", "/ns"]))
        params = ", ".join(
            f"{draw(NAMES)}: {draw(_value())}" for _ in range(draw(st.integers(0, 4)))
        )
        body = draw(
            st.sampled_from(
                [
                    f"{{ros__parameters: {{{params}}}}}",
                    f"{{bag_replay: {{ros__parameters: {{{params}}}}}}}",
                    f"{{{params}}}",
                    "{ros__parameters: 5}",
                    "7",
                ]
            )
        )
        sections.append(f"{node}: {body}")
    text = "\n".join(sections) + "\n"
    if draw(st.integers(0, 8)) == 0:
        text = draw(st.text(max_size=40))
    return text


#: rcl read the file, and rclpy raised while making a node from it
RCLPY_REFUSED: dict[str, Any] = {"<rclpy refused>": True}


def _rcl_overrides(path: Path, *, start_node: bool) -> dict[str, Any] | None:
    """The values rcl reads from the file (None: rcl refused it).

    With ``start_node`` the node's base (parameters declared from the schema, the
    /diagnostics publisher) is made from them too.
    """
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node

    from polywear_ros.nodes.base import PolywearNode

    context = Context()
    try:
        rclpy.init(
            args=["x", "--ros-args", "--params-file", str(path)],
            context=context,
            domain_id=private_domain(),
        )
    except Exception:  # RCLError: rcl refused the file
        return None
    try:
        try:
            node = Node("bag_replay", context=context)
        except Exception:  # rclpy's own parameters of a wrong type (use_sim_time: 5)
            if start_node:
                raise  # the check let it through: a crash
            return RCLPY_REFUSED
        values = {k: p.value for k, p in node._parameter_overrides.items()}
        node.destroy_node()
        if start_node:  # any exception here is a crash the check let through
            PolywearNode("bag_replay", BAG_REPLAY, context=context).destroy_node()
        return values
    finally:
        rclpy.shutdown(context=context)


@fuzz_settings(60)
@given(text=_parameter_file())
def test_fuzz_parameter_files_against_rcl(
    ros: None, tmp_path_factory: pytest.TempPathFactory, text: str
) -> None:
    """What the reader accepts, rcl accepts with the same values; what the check accepts starts.

    A file the check accepts starts the node's base without an exception.
    """
    path = tmp_path_factory.mktemp("params") / "p.yaml"
    path.write_text(text, encoding="utf-8", errors="surrogateescape")
    _, error = outcome(lambda: read_ros_parameter_file(path))
    if error is not None:
        return
    _, invalid = outcome(
        lambda: validate_parameters(
            BAG_REPLAY, load_parameter_file(path, "bag_replay"), str(path), rcl_types=True
        )
    )
    theirs = _rcl_overrides(path, start_node=invalid is None)  # checked: the node starts
    assert theirs is not None, text  # rcl accepts what the reader accepted
    if theirs is RCLPY_REFUSED:
        return  # and the check refused it (else _rcl_overrides raised)
    ours = load_parameter_file(path, "bag_replay")
    for name, value in ours.items():
        got = theirs.get(name)
        if isinstance(value, list) and not value:
            assert got is None, (text, name)  # rcl: an empty array is "not set"
            continue
        same = type(got) is type(value) and (
            got == value or (isinstance(value, float) and math.isnan(value) and math.isnan(got))
        )
        assert same, (text, name, value, got)


# -- the alert-log restore -------------------------------------------------------------------------

GOOD_LINE = '{"wheel_id":"1L","level":2,"time_s":1.0,"reason":"run-out","runout_m":0.00021}'


@st.composite
def _log_bytes(draw: st.DrawFn) -> bytes:
    lines: list[bytes] = []
    for _ in range(draw(st.integers(0, 6))):
        kind = draw(st.integers(0, 4))
        if kind == 0:
            lines.append(GOOD_LINE.encode())
        elif kind == 1:
            rec = json.loads(GOOD_LINE)
            rec[draw(st.sampled_from([*rec, "data_level", "dominant_order", "x"]))] = draw(
                st.one_of(
                    st.none(),
                    st.booleans(),
                    st.integers(-(2**80), 2**80),
                    st.floats(allow_nan=True, allow_infinity=True),
                    st.text(max_size=8),
                    st.lists(st.integers(), max_size=2),
                )
            )
            lines.append(json.dumps(rec, allow_nan=True).encode())
        elif kind == 2:
            lines.append(draw(st.binary(max_size=30)))
        elif kind == 3:
            lines.append(GOOD_LINE.encode()[: draw(st.integers(0, len(GOOD_LINE)))])
        else:
            lines.append(b'{"wheel_id":' + draw(st.binary(max_size=10)))
    return b"\n".join(lines)


@fuzz_settings(40)
@given(data=_log_bytes())
def test_fuzz_alert_log_restore(tmp_path_factory: pytest.TempPathFactory, data: bytes) -> None:
    from polywear_ros.programs.monitoring.alerts import AlertLog, AlertLogWarning

    path = tmp_path_factory.mktemp("log") / "alerts.jsonl"
    path.write_bytes(data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AlertLogWarning)
        log, _ = outcome(lambda: AlertLog(path, wheel_ok=lambda w: w in ("1L", "1R")))
    if log is None:  # refused as not a log: left untouched
        assert path.read_bytes() == data
        return
    log.close()
    for alert in log.last_states().values():  # whatever was restored is in range
        assert alert.wheel_id in {"1L", "1R"}
        assert alert.level in {0, 1, 2, 3}
