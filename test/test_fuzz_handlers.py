"""Fuzz targets of the nodes' message handlers, as library calls (issue 15 item 7, D49).

Each target builds a received message (the real message class, every field a value of its
type: what a subscriber can get from any publisher) and runs what the node's handler runs: the
decoder of :mod:`polywear_ros.nodes.messages`, then the library entry point:

- monitor and oor_estimator (measured): ``axlebox_samples`` -> ``MonitorPipeline.process_block``
  (a few blocks in a row into one pipeline), ``joint_state_positions`` -> ``process_encoder``;
- monitor (external estimate): ``OorProfile`` -> ``process_oor``;
- contact_wear: ``contact_block`` -> ``block_wear_depth``;
- oor_estimator (simulation): ``WearIncrement`` -> ``WearAccumulator.add``;
- vehicle_dynamics: ``track_rails`` -> ``TrackBuffer.add``.

An example either succeeds or raises a one-line project error (test/fuzzing.py).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from fuzzing import fuzz_settings, outcome, require_ros
from hypothesis import given
from hypothesis import strategies as st

pytestmark = pytest.mark.fuzz


@pytest.fixture(scope="module")
def ros() -> None:
    """Rclpy and the built interfaces (no ROS graph is started)."""
    require_ros()


ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)
RATE = st.one_of(st.sampled_from([1000.0, 5000.0, 0.01, 0.0, -5000.0, 1e12]), ANY_FLOAT)
SPEED = st.one_of(st.sampled_from([19.44, 0.0, -1.0, 1e12, math.nan]), ANY_FLOAT)
NAMES = st.one_of(
    st.sampled_from(["axle1_left_z", "axle1_right_z", "axle2_left_z", "axle99_left_z", "x"]),
    st.text(max_size=12),
)
WHEELS = st.one_of(st.sampled_from(["1L", "1R", "2L", "0R", "", "65L", "1l"]), st.text(max_size=8))


def _stamp(msg: Any, seconds: float) -> None:
    msg.header.stamp.sec = int(seconds)
    msg.header.stamp.nanosec = int((seconds % 1.0) * 1e9)


@pytest.fixture(scope="module")
def msgs(ros: None) -> Any:
    """The message modules (built by colcon: make test)."""
    import polywear_msgs.msg as polywear_msgs
    from sensor_msgs.msg import JointState

    return polywear_msgs, JointState


def _pipeline() -> Any:
    from polywear_ros.programs.monitoring.config import MonitorConfig
    from polywear_ros.programs.monitoring.pipeline import MonitorPipeline

    cfg = MonitorConfig(frf_kind="analytic_sdof", window_revolutions=4, hop_revolutions=2)
    return MonitorPipeline(cfg)


@st.composite
def _axlebox_fields(draw: st.DrawFn) -> dict[str, Any]:
    channels = draw(st.lists(NAMES, min_size=0, max_size=4))
    n = draw(st.one_of(st.integers(0, 600), st.sampled_from([2**32 - 1, 10**6 + 1])))
    declared = n if draw(st.integers(0, 5)) else draw(st.integers(0, 2**32 - 1))
    size = len(channels) * n if n <= 600 else draw(st.integers(0, 50))
    kind = draw(st.integers(0, 3))
    if kind == 0:
        data = np.zeros(size, np.float32)
    elif kind == 1:
        data = np.sin(np.arange(size, dtype=np.float64) * 0.37).astype(np.float32)
    else:
        values = draw(st.lists(st.floats(width=32, allow_nan=True), min_size=1, max_size=8))
        data = np.resize(np.array(values, np.float32), size)
    return {
        "channels": channels,
        "samples_per_channel": declared,
        "sample_rate_hz": draw(RATE),
        "speed_mps": draw(SPEED),
        "distance_m": draw(st.one_of(st.just(0.0), ANY_FLOAT)),
        "data": data,
        "stamp_s": draw(st.floats(0.0, 2.0e9)),
    }


@fuzz_settings(40)
@given(blocks=st.lists(_axlebox_fields(), min_size=1, max_size=3))
def test_fuzz_axlebox_block_handler(msgs: Any, blocks: list[dict[str, Any]]) -> None:
    from polywear_ros.nodes.messages import axlebox_samples, stamp_s

    polywear_msgs, _ = msgs
    pipeline = _pipeline()
    for fields in blocks:
        msg = polywear_msgs.AxleBoxAcceleration()
        msg.channels = fields["channels"]
        msg.samples_per_channel = fields["samples_per_channel"]
        msg.sample_rate_hz = fields["sample_rate_hz"]
        msg.speed_mps = fields["speed_mps"]
        msg.distance_m = fields["distance_m"]
        msg.data = fields["data"]
        _stamp(msg, fields["stamp_s"])

        def handle(msg: Any = msg) -> Any:
            data = axlebox_samples(msg)
            return pipeline.process_block(
                list(msg.channels),
                data,
                float(msg.sample_rate_hz),
                stamp_s(msg),
                float(msg.speed_mps),
                float(msg.distance_m),
            )

        outcome(handle)


@fuzz_settings(40)
@given(
    names=st.lists(st.one_of(st.sampled_from(["axle1", "axle2", "axle0"]), st.text(max_size=6))),
    positions=st.lists(ANY_FLOAT, max_size=5),
    stamps=st.lists(st.floats(0.0, 2.0e9), min_size=1, max_size=4),
)
def test_fuzz_encoder_handler(
    msgs: Any, names: list[str], positions: list[float], stamps: list[float]
) -> None:
    from polywear_ros.nodes.messages import joint_state_positions

    _, joint_state = msgs
    pipeline = _pipeline()
    for t in stamps:
        msg = joint_state()
        msg.name = names
        msg.position = positions
        _stamp(msg, t)
        outcome(lambda msg=msg: pipeline.process_encoder(*joint_state_positions(msg)))


@fuzz_settings(40)
@given(
    wheel=WHEELS,
    runout=st.one_of(st.sampled_from([2e-4, 0.0, -1e-4, 1.0]), ANY_FLOAT),
    levels=st.lists(ANY_FLOAT, max_size=20),
    dominant=st.integers(0, 2**32 - 1),
    distance=ANY_FLOAT,
    source=st.text(max_size=6),
    now=st.floats(-1e10, 1e10),
)
def test_fuzz_external_oor_handler(  # noqa: PLR0917 - hypothesis passes the fields
    msgs: Any,
    wheel: str,
    runout: float,
    levels: list[float],
    dominant: int,
    distance: float,
    source: str,
    now: float,
) -> None:
    polywear_msgs, _ = msgs
    msg = polywear_msgs.OorProfile()
    msg.wheel_id, msg.source, msg.runout_m, msg.dominant_order = wheel, source, runout, dominant
    msg.order_level_db, msg.distance_m = levels, distance
    pipeline = _pipeline()
    outcome(
        lambda: pipeline.process_oor(
            str(msg.wheel_id),
            float(msg.runout_m),
            np.asarray(msg.order_level_db, dtype=np.float64),
            int(msg.dominant_order),
            now,
            19.44,
            float(msg.distance_m),
            str(msg.source) or "measured",
        )
    )


CONTACT_FIELDS = (
    "rolling_angle_rad",
    "normal_force_n",
    "creepage_longitudinal",
    "creepage_lateral",
    "spin_1pm",
    "semi_axis_a_m",
    "semi_axis_b_m",
    "kalker_c11",
    "kalker_c22",
    "kalker_c23",
)
#: One sample of the seed's Table 4-3 contact (a valid block), then fields mutated.
CONTACT_SAMPLE = {
    "rolling_angle_rad": 0.0,
    "normal_force_n": 1.1e5,
    "creepage_longitudinal": 1e-3,
    "creepage_lateral": 1e-3,
    "spin_1pm": 0.1,
    "semi_axis_a_m": 6e-3,
    "semi_axis_b_m": 4e-3,
}


@pytest.fixture(scope="module")
def wear_options() -> Any:
    from polywear_ros.io.config import validate_parameters
    from polywear_ros.io.schemas import CONTACT_WEAR
    from polywear_ros.nodes.contact_wear import wear_options as options
    from polywear_ros.physics.wear.block import block_wear_depth, check_contact_block

    chosen = options(validate_parameters(CONTACT_WEAR, {"nx": 8, "ny": 8}))
    # the numba kernels compiled (or loaded) here, outside the hang guard of the examples
    arrays = {
        k: np.array([CONTACT_SAMPLE[k]]) if k in CONTACT_SAMPLE else np.zeros(0)
        for k in CONTACT_FIELDS
    }
    block = check_contact_block(19.44, arrays)
    block_wear_depth(block, chosen)
    return chosen


@fuzz_settings(40)
@given(
    n=st.integers(0, 6),
    speed=SPEED,
    changes=st.dictionaries(
        st.sampled_from(CONTACT_FIELDS),
        st.lists(st.one_of(ANY_FLOAT, st.sampled_from([0.0, -1.0, 1e30])), max_size=7),
        max_size=3,
    ),
)
def test_fuzz_contact_handler(
    msgs: Any, wear_options: Any, n: int, speed: float, changes: dict[str, list[float]]
) -> None:
    from polywear_ros.nodes.messages import contact_block
    from polywear_ros.physics.wear.block import block_wear_depth

    polywear_msgs, _ = msgs
    msg = polywear_msgs.ContactState()
    msg.wheel_id, msg.speed_mps, msg.sample_rate_hz = "1L", speed, 5000.0
    for name, value in CONTACT_SAMPLE.items():
        values = [value + (1e-3 * k if name == "rolling_angle_rad" else 0.0) for k in range(n)]
        setattr(msg, name, values)
    for name, values in changes.items():
        setattr(msg, name, values)
    outcome(lambda: block_wear_depth(contact_block(msg), wear_options))


@fuzz_settings(40)
@given(
    blocks=st.lists(
        st.tuples(
            WHEELS,
            st.lists(st.one_of(st.floats(-10.0, 100.0), ANY_FLOAT), max_size=30),
            st.lists(st.one_of(st.floats(0.0, 1e-9), ANY_FLOAT), max_size=30),
            st.booleans(),
        ),
        min_size=1,
        max_size=4,
    )
)
def test_fuzz_wear_increment_handler(
    msgs: Any, blocks: list[tuple[str, list[float], list[float], bool]]
) -> None:
    from polywear_ros.nodes.messages import as_float64
    from polywear_ros.programs.prediction.accumulate import WearAccumulator

    polywear_msgs, _ = msgs
    accumulator = WearAccumulator(n_grid=256, revolutions_per_iteration=1.0)
    for wheel, angles, depths, sort in blocks:
        msg = polywear_msgs.WearIncrement()
        msg.wheel_id = wheel
        msg.rolling_angle_rad = sorted(angles) if sort else angles
        msg.wear_depth_m = depths
        outcome(
            lambda msg=msg: accumulator.add(
                msg.wheel_id, as_float64(msg.rolling_angle_rad), as_float64(msg.wear_depth_m)
            )
        )


@fuzz_settings(40)
@given(
    blocks=st.lists(
        st.tuples(
            st.one_of(st.floats(-100.0, 1e4), ANY_FLOAT),
            st.one_of(st.sampled_from([0.05, 0.0, -0.05, 1e-300]), ANY_FLOAT),
            st.lists(st.integers(0, 50), min_size=4, max_size=4),
            st.floats(width=32, allow_nan=True),
        ),
        min_size=1,
        max_size=4,
    )
)
def test_fuzz_track_handler(msgs: Any, blocks: list[tuple[float, float, list[int], float]]) -> None:
    from polywear_ros.nodes.messages import track_rails
    from polywear_ros.physics.dynamics.streaming import TrackBuffer

    polywear_msgs, _ = msgs
    track = TrackBuffer()
    for start, spacing, sizes, value in blocks:
        msg = polywear_msgs.TrackIrregularity()
        msg.start_distance_m, msg.spacing_m = start, spacing
        for name, size in zip(
            ("vertical_left_m", "vertical_right_m", "lateral_left_m", "lateral_right_m"),
            sizes,
            strict=True,
        ):
            setattr(msg, name, np.full(size, value, np.float32))
        outcome(
            lambda msg=msg: track.add(
                float(msg.start_distance_m), float(msg.spacing_m), track_rails(msg)
            )
        )
