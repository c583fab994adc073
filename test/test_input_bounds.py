"""Bounds before work (issue 15 item 1, docs/decisions.md D43): absurd message fields are rejected.

The cases of the issue: a 20 kB block with ``sample_rate_hz`` 0.01 (the monitor allocated
4.7 GiB), ``speed_mps`` 1e12, an angle jump of 1e9 rad between two samples (oor_estimator
iterated over it); then NaN/inf/negative/huge values of every sizing field, lengths that differ
from the declared shape, wheel and channel ids outside the configured ones. Each must give a
clean :class:`InputError` naming the field, before any array of the block is allocated
(tracemalloc peak), and must leave no window or alert state behind. The property tests draw
random field values for the block decoder and ``process_block``: a result or a clean
``InputError``, never another exception.
"""

from __future__ import annotations

import array
import math
import tracemalloc
from collections.abc import Callable
from types import SimpleNamespace
from typing import Any

import monitor_synth as ms
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from polywear_ros.core import bounds
from polywear_ros.core.errors import InputError
from polywear_ros.programs.monitoring.channels import ChannelMap, wheel_id_problem
from polywear_ros.programs.monitoring.config import MonitorConfig
from polywear_ros.programs.monitoring.encoder import EncoderBuffer
from polywear_ros.programs.monitoring.pipeline import BlockResult, MonitorPipeline
from polywear_ros.programs.monitoring.window import BlockRejectedError
from polywear_ros.programs.prediction.accumulate import WearAccumulator, check_wear_block

#: A 20 kB block of the issue: 5000 float32 samples (8 channels x 625).
ISSUE_CHANNELS = list(ms.CHANNELS)
ISSUE_SAMPLES = 625
ABSURD = [math.nan, math.inf, -math.inf, -1.0, 0.0, 1e12, 1e308, -1e308]


def _peak_bytes(call: Callable[[], Any]) -> tuple[Any, int]:
    """The call's result (or the exception it raised) and the tracemalloc peak, bytes."""
    tracemalloc.start()
    try:
        try:
            out: Any = call()
        except Exception as exc:  # returned for the caller to judge
            out = exc
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return out, peak


def _pipeline(**kw: Any) -> MonitorPipeline:
    cfg = MonitorConfig(frf_kind="analytic_sdof", frf_f0_hz=ms.F0_HZ, frf_zeta=ms.ZETA, **kw)
    return MonitorPipeline(cfg)


# --- the bounds table ----------------------------------------------------------------------


def test_bounds_hold_the_vehicles_they_cite() -> None:
    # an independent figure for each bound: the fastest train in service (CR400, 350 km/h)
    # is inside the speed bound, 400 km/h-plus record runs are not
    assert 350 / 3.6 < bounds.MAX_SPEED_MPS < 450 / 3.6
    # 51.2 kHz acquisition and a 2 kHz logger inside; the rate bound spans the OOR band 5-700 Hz
    assert bounds.MIN_SAMPLE_RATE_HZ <= 2000.0
    assert bounds.MAX_SAMPLE_RATE_HZ >= 51_200.0
    assert bounds.MIN_SAMPLE_RATE_HZ <= 2 * 5.0 * 10  # order 1 at 30 km/h, tenfold oversampled
    # axle speed: 120 m/s on a 0.15 m wheel
    assert pytest.approx(120.0 / 0.15) == bounds.MAX_ANGULAR_RATE_RAD_S
    # a block of 20 s at 51.2 kHz fits
    assert bounds.MAX_SAMPLES_PER_BLOCK >= 20 * 51_200 * 0.97


@pytest.mark.parametrize(
    ("field", "value"),
    [("sample_rate_hz", v) for v in [0.01, 49.9, 100_001.0, *ABSURD]]
    + [("speed_mps", v) for v in [1e12, 121.0, -1e3, math.inf, -math.inf, 1e308]]
    + [("samples_per_channel", v) for v in [-1, 1.5, 1_000_001, 1e20, math.nan, math.inf]]
    + [("distance_m", v) for v in [math.inf, -math.inf, 1e11, -1e11, 1e308]],
)
def test_block_field_outside_its_bound_is_named(field: str, value: float) -> None:
    fields = {
        "n_channels": 8,
        "samples_per_channel": 625,
        "sample_rate_hz": 2000.0,
        "speed_mps": 20.0,
        "distance_m": 0.0,
    }
    fields[field] = value
    with pytest.raises(InputError) as info:
        bounds.check_block_fields(**fields)
    assert info.value.input_name == field
    assert len(str(info.value).splitlines()) == 1


def test_block_fields_accept_unknown_speed_and_distance() -> None:
    n, fs, v, d = bounds.check_block_fields(
        n_channels=8,
        samples_per_channel=625.0,
        sample_rate_hz=2000,
        speed_mps=math.nan,
        distance_m=math.nan,
    )
    assert (n, fs) == (625, 2000.0)
    assert math.isnan(v)
    assert math.isnan(d)


def test_channel_count_and_total_size_are_bounded() -> None:
    with pytest.raises(InputError, match="channels"):
        bounds.check_block_fields(
            n_channels=257,
            samples_per_channel=10,
            sample_rate_hz=2000.0,
            speed_mps=20.0,
            distance_m=0.0,
        )
    with pytest.raises(InputError, match="data"):
        bounds.check_block_fields(
            n_channels=256,
            samples_per_channel=1_000_000,
            sample_rate_hz=2000.0,
            speed_mps=20.0,
            distance_m=0.0,
        )


def test_quote_cuts_a_huge_value() -> None:
    text = bounds.quote("x" * 10_000_000)
    assert len(text) < 260
    assert "characters" in text


# --- the block decoder (nodes.messages.axlebox_samples) ------------------------------------


def _msg(**kw: Any) -> SimpleNamespace:
    """An AxleBoxAcceleration as received (``data`` an array.array('f'))."""
    fields: dict[str, Any] = {
        "channels": ISSUE_CHANNELS,
        "samples_per_channel": ISSUE_SAMPLES,
        "sample_rate_hz": 2000.0,
        "speed_mps": 20.0,
        "distance_m": 0.0,
        "data": array.array("f", bytes(4 * len(ISSUE_CHANNELS) * ISSUE_SAMPLES)),
    }
    fields.update(kw)
    return SimpleNamespace(**fields)


@pytest.fixture(scope="module")
def axlebox_samples(ros_env: dict[str, str]) -> Callable[[Any], Any]:
    from polywear_ros.nodes.messages import axlebox_samples

    return axlebox_samples


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("sample_rate_hz", 0.01),  # the issue's 4.7 GiB block
        ("speed_mps", 1e12),  # the issue's second block
        ("sample_rate_hz", math.nan),
        ("samples_per_channel", 10**12),
        ("samples_per_channel", ISSUE_SAMPLES + 1),  # data length differs from the shape
        ("channels", ["c"] * 300),
        ("channels", [*ISSUE_CHANNELS, "x" * 100000]),
        ("distance_m", math.inf),
    ],
)
def test_decoder_rejects_before_allocating(
    axlebox_samples: Callable[[Any], Any], field: str, value: Any
) -> None:
    out, peak = _peak_bytes(lambda: axlebox_samples(_msg(**{field: value})))
    assert isinstance(out, InputError), out
    assert len(str(out)) < 600
    assert peak < 200_000  # no array of the block (20 kB) is even copied


def test_decoder_gives_the_declared_shape(axlebox_samples: Callable[[Any], Any]) -> None:
    values = np.arange(len(ISSUE_CHANNELS) * ISSUE_SAMPLES, dtype=np.float32)
    out = axlebox_samples(_msg(data=array.array("f", values.tobytes())))
    assert out.shape == (len(ISSUE_CHANNELS), ISSUE_SAMPLES)
    assert out[3, 7] == values[3 * ISSUE_SAMPLES + 7]  # channel-major


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    n_channels=st.integers(0, 300),
    samples=st.one_of(
        st.integers(-5, 2_000_000),
        st.floats(allow_nan=True, allow_infinity=True),
        st.sampled_from([10**20, -(10**20)]),
    ),
    extra=st.integers(-3, 3),
    rate=st.floats(allow_nan=True, allow_infinity=True),
    speed=st.floats(allow_nan=True, allow_infinity=True),
    distance=st.floats(allow_nan=True, allow_infinity=True),
)
def test_decoder_property(
    axlebox_samples: Callable[[Any], Any],
    *,
    n_channels: int,
    samples: Any,
    extra: int,
    rate: float,
    speed: float,
    distance: float,
) -> None:
    # the data really sent: the declared size when it is small, else a short array (a rogue
    # message declares much more than it carries); extra makes lengths differ
    declared = (
        n_channels * int(samples)
        if isinstance(samples, int) or (math.isfinite(samples) and abs(samples) < 1e7)
        else 0
    )
    size = max(0, min(declared, 20_000) + extra)
    msg = _msg(
        channels=[f"axle{k}_left_z" for k in range(n_channels)],
        samples_per_channel=samples,
        sample_rate_hz=rate,
        speed_mps=speed,
        distance_m=distance,
        data=array.array("f", bytes(4 * size)),
    )
    out, peak = _peak_bytes(lambda: axlebox_samples(msg))
    if isinstance(out, Exception):
        assert isinstance(out, InputError), repr(out)
    else:
        assert out.shape == (n_channels, int(samples))
        assert bounds.MIN_SAMPLE_RATE_HZ <= rate <= bounds.MAX_SAMPLE_RATE_HZ
        assert math.isnan(speed) or abs(speed) <= bounds.MAX_SPEED_MPS
    assert peak < 100_000 + 2 * 4 * size  # never more than a view of what was sent


# --- process_block ---------------------------------------------------------------------------


def _block(n_ch: int = len(ISSUE_CHANNELS), n: int = ISSUE_SAMPLES) -> np.ndarray:
    return np.zeros((n_ch, n), dtype=np.float32)


@pytest.mark.parametrize(
    ("field", "fs", "speed", "distance"),
    [
        ("sample_rate_hz", 0.01, 20.0, 0.0),
        ("speed_mps", 2000.0, 1e12, 0.0),
        ("sample_rate_hz", 1e9, 20.0, 0.0),
        ("speed_mps", 2000.0, math.inf, 0.0),
        ("distance_m", 2000.0, 20.0, 1e300),
    ],
)
def test_process_block_rejects_the_issue_blocks(
    field: str, fs: float, speed: float, distance: float
) -> None:
    pipe = _pipeline()
    out, peak = _peak_bytes(
        lambda: pipe.process_block(ISSUE_CHANNELS, _block(), fs, 0.0, speed, distance)
    )
    assert isinstance(out, BlockRejectedError), out
    assert out.input_name == field
    assert peak < 1_000_000  # the 20 kB block is not even converted (40 kB as float64)
    assert pipe.states() == {}
    assert pipe._windows == {}


def test_process_block_rejects_a_shape_that_differs() -> None:
    pipe = _pipeline()
    with pytest.raises(BlockRejectedError, match="shape"):
        pipe.process_block(ISSUE_CHANNELS, _block(7), 2000.0, 0.0, 20.0)
    with pytest.raises(BlockRejectedError, match="channels"):
        pipe.process_block([f"c{k}" for k in range(257)], _block(257, 2), 2000.0, 0.0, 20.0)
    assert pipe._windows == {}


@pytest.mark.parametrize(
    "channel",
    ["axle0_right_z", "axle99999999999999999999_left_z", "axle65_left_z", "axle01_left_z"],
)
def test_channel_of_no_configured_axle_is_rejected_and_creates_no_state(channel: str) -> None:
    pipe = _pipeline()
    result = pipe.process_block([channel], _block(1), 2000.0, 0.0, 20.0)
    assert [c for c, _ in result.rejected] == [channel]
    assert "outside 1..64" in result.rejected[0][1]
    assert pipe._windows == {}
    assert pipe.states() == {}


@pytest.mark.parametrize("wheel", ["", "0R", "9" * 20 + "L", "65L", "2X", "L", "02L", "x" * 10**6])
def test_unknown_wheel_id_of_an_oor_profile_is_rejected(wheel: str) -> None:
    pipe = _pipeline()
    with pytest.raises(InputError) as info:
        pipe.process_oor(wheel, 1e-4, np.zeros(20), 5, 0.0, 20.0, 0.0)
    assert info.value.input_name == "wheel_id"
    assert len(str(info.value)) < 600
    assert pipe.states() == {}


def test_explicit_channel_map_limits_the_wheels() -> None:
    pipe = _pipeline(channel_map=("axle1_left_z=1L", "axle1_right_z=1R"))
    with pytest.raises(InputError, match="not a configured wheel"):
        pipe.process_oor("2L", 1e-4, np.zeros(20), 5, 0.0, 20.0, 0.0)
    upd = pipe.process_oor("1R", 1e-4, np.zeros(20), 5, 0.0, 20.0, 0.0)
    assert upd.wheel_id == "1R"
    assert set(pipe.states()) == {"1R"}


@pytest.mark.parametrize(
    ("field", "kwargs"),
    [
        ("order_level_db", {"order_level_db": np.zeros(10**6)}),
        ("dominant_order", {"dominant_order": 10**9}),
        ("dominant_order", {"dominant_order": -1}),
        ("runout_m", {"runout_m": 1e12}),
        ("runout_m", {"runout_m": math.nan}),
        ("distance_m", {"distance_m": math.inf}),
    ],
)
def test_oor_profile_fields_are_bounded(field: str, kwargs: dict[str, Any]) -> None:
    args: dict[str, Any] = {
        "wheel_id": "1L",
        "runout_m": 1e-4,
        "order_level_db": np.zeros(20),
        "dominant_order": 5,
        "time_s": 0.0,
        "speed_mps": 20.0,
        "distance_m": 0.0,
    }
    args.update(kwargs)
    pipe = _pipeline()
    with pytest.raises(InputError) as info:
        pipe.process_oor(**args)
    assert info.value.input_name == field
    assert pipe.states() == {}


def test_wheel_id_rules() -> None:
    assert wheel_id_problem("1L") is None
    assert wheel_id_problem("64R") is None
    for bad in ("", "0R", "65L", "9" * 20 + "R", "1l", " 1L", "1L\n"):
        assert wheel_id_problem(bad) is not None, bad
    assert wheel_id_problem("3L", ("1L", "1R")) is not None
    assert ChannelMap.parse([], 0.46).spec("axle65_left_z") is None
    assert ChannelMap.parse([], 0.46).spec("axle64_left_z") is not None


def test_only_channels_of_configured_wheels_reach_the_comparison_state() -> None:
    # the monitor node passes only these rows to ComparisonBuffer / the track-class reference
    names = ["axle1_left_z", "", "axle0_left_z", "axle65_right_z", "x" * 500, "axle2_right_z"]
    assert _pipeline().monitored_rows(names) == [0, 5]
    mapped = _pipeline(channel_map=("box_a=1L",))
    assert mapped.monitored_rows(["box_a", "axle1_left_z", "box_b"]) == [0]


def test_comparison_buffer_state_is_bounded_by_the_channel_bound() -> None:
    from polywear_ros.core.bounds import MAX_CHANNELS
    from polywear_ros.programs.monitoring.compare import ComparisonBuffer

    buf = ComparisonBuffer(window_s=0.5)
    rng = np.random.default_rng(1)
    for k in range(3 * MAX_CHANNELS):  # a rogue stream of made-up names, one block each
        assert buf.add("measured", [f"rogue{k}"], rng.standard_normal((1, 20)), 200.0, 20.0) == []
    assert len(buf._buf) == 2 * MAX_CHANNELS
    # a real pair still compares after the flood (measured and simulated, 0.5 s each)
    x = rng.standard_normal((1, 100))
    assert buf.add("measured", ["axle1_left_z"], x, 200.0, 20.0) == []
    res = buf.add("simulated", ["axle1_left_z"], x, 200.0, 20.0)
    assert [r.channel for r in res] == ["axle1_left_z"]
    assert res[0].correlation == pytest.approx(1.0)


_CHANNEL_NAMES = st.sampled_from(
    [*ms.CHANNELS, "axle0_left_z", "axle65_right_z", "axle1_left_y", "", "x" * 500]
)


@pytest.fixture(scope="module")
def shared_pipeline() -> MonitorPipeline:
    return _pipeline(window_revolutions=4, hop_revolutions=2)


_ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)
#: the stamp of the next block of the property test (contiguous blocks fill the windows)
_NEXT_STAMP = [0.0]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    channels=st.lists(_CHANNEL_NAMES, min_size=0, max_size=6, unique=True),
    n=st.integers(0, 400),
    corrupt=st.sampled_from([None, None, None, None, "rate", "speed", "distance", "stamp", "rows"]),
    bad=_ANY_FLOAT,
    rate=st.sampled_from([2000.0, 1000.0, 51_200.0, 50.0]),
    speed=st.floats(1.0, 120.0),
    fill=st.sampled_from([0.0, 1.0, 1.0, 1.0, math.nan, math.inf, 1e30]),
)
def test_process_block_property(
    shared_pipeline: MonitorPipeline,
    *,
    channels: list[str],
    n: int,
    corrupt: str | None,
    bad: float,
    rate: float,
    speed: float,
    fill: float,
) -> None:
    # one field at a time is drawn from all floats, the others are those of a running vehicle,
    # blocks contiguous in time: the windows fill and estimates are made between rogue blocks
    fields = {"rate": rate, "speed": speed, "distance": math.nan, "stamp": _NEXT_STAMP[0]}
    if corrupt in fields:
        fields[corrupt] = bad
    rows = len(channels) + (1 if corrupt == "rows" else 0)
    rng = np.random.default_rng(n)
    data = rng.standard_normal((rows, n)).astype(np.float32)
    if n:
        data[:, n // 2] = fill
    out, peak = _peak_bytes(
        lambda: shared_pipeline.process_block(
            channels, data, fields["rate"], fields["stamp"], fields["speed"], fields["distance"]
        )
    )
    if isinstance(out, Exception):
        assert isinstance(out, InputError), repr(out)
    else:
        assert isinstance(out, BlockResult)
        assert bounds.MIN_SAMPLE_RATE_HZ <= fields["rate"] <= bounds.MAX_SAMPLE_RATE_HZ
        assert 0.0 < fields["speed"] <= bounds.MAX_SPEED_MPS
        _NEXT_STAMP[0] += n / rate
    assert peak < 64_000_000  # an estimate (window of 4 revolutions) included
    assert set(shared_pipeline.states()) <= set(ms.WHEELS)  # no wheel outside the map


# --- angles: the wear accumulator and the encoders -----------------------------------------


def test_wear_block_with_an_angle_jump_of_1e9_rad_is_rejected() -> None:
    phi = np.array([0.0, 0.01, 1e9, 1e9 + 0.01])
    out, _ = _peak_bytes(lambda: check_wear_block(phi, np.zeros(4)))
    assert isinstance(out, InputError)
    assert out.input_name == "rolling_angle_rad"
    assert "from sample 1 to 2" in str(out)
    acc = WearAccumulator(n_grid=64, revolutions_per_iteration=1)
    with pytest.raises(InputError):
        acc.add("1L", phi, np.zeros(4))
    assert acc.blocks("1L") == 0  # nothing of the block kept


def test_angle_jump_between_blocks_restarts_the_chain_instead_of_iterating() -> None:
    acc = WearAccumulator(n_grid=64, revolutions_per_iteration=1)
    first = np.linspace(0.0, 3.0, 31)
    assert acc.add("1L", first, np.full(31, 1e-9)) == []
    # 1e9 rad later: bridged, this would be 1.6e8 iterations of one revolution
    later = 1e9 + np.linspace(0.0, 3.0, 31)
    assert acc.add("1L", later, np.full(31, 1e-9)) == []
    assert acc.restarts("1L") == 1
    assert acc.revolutions("1L") * 2 * math.pi == pytest.approx(6.0)  # the two spans


def test_encoder_angle_faster_than_any_axle_is_rejected() -> None:
    buf = EncoderBuffer(max_gap_s=0.5)
    omega = 20.0 / 0.46  # rad/s at 72 km/h
    for k in range(10):
        buf.add(1, 0.01 * k, omega * 0.01 * k)
    with pytest.raises(InputError, match="encoder axle 1"):
        buf.add(1, 0.1, 1e9)
    assert buf.axles() == (1,)
    # the axle starts again with the next sample: the jump is never inside a window
    buf.add(1, 0.11, 1e9 + omega * 0.01)
    buf.add(1, 0.12, 1e9 + omega * 0.02)
    assert len(buf._t[1]) == 2


def test_contact_block_speed_and_size_are_bounded(ros_env: dict[str, str]) -> None:
    from polywear_ros.nodes.messages import contact_block
    from polywear_ros.physics.wear.block import SAMPLE_FIELDS, BadBlockError

    ok = {name: array.array("d", [0.0] * 4) for name in SAMPLE_FIELDS}
    with pytest.raises(BadBlockError, match="speed_mps"):
        contact_block(SimpleNamespace(speed_mps=1e12, **ok))
    big = {**ok, SAMPLE_FIELDS[0]: array.array("d", bytes(8 * (bounds.MAX_SAMPLES_PER_BLOCK + 1)))}
    out, peak = _peak_bytes(lambda: contact_block(SimpleNamespace(speed_mps=20.0, **big)))
    assert isinstance(out, BadBlockError), out
    assert SAMPLE_FIELDS[0] in str(out)
    assert peak < 1_000_000  # the 8 MB field is not converted
