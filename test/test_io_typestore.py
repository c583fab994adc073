"""Type store: polywear_msgs registration, lookup order, CDR round trips of the seven types."""

from __future__ import annotations

import dataclasses
import math
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from polywear_ros.core.errors import BagError, InputError, MessageTypeError
from polywear_ros.io import typestore as ts

STAMP = 1_700_000_000_123_456_789


def _fields_equal(a: object, b: object) -> None:
    """Assert two rosbags message objects are equal field by field (NaN == NaN, arrays)."""
    assert type(a).__name__ == type(b).__name__
    for f in dataclasses.fields(a):  # type: ignore[arg-type]
        x, y = getattr(a, f.name), getattr(b, f.name)
        if dataclasses.is_dataclass(x):
            _fields_equal(x, y)
        elif isinstance(x, np.ndarray):
            assert x.dtype == y.dtype, f.name
            np.testing.assert_array_equal(x, y, err_msg=f.name)
        elif isinstance(x, float) and math.isnan(x):
            assert math.isnan(y), f.name
        else:
            assert x == y, f.name


def _samples() -> dict[str, object]:
    rng = np.random.default_rng(1)
    contact = {name: rng.normal(size=7) for name in ts._CONTACT_ARRAYS}
    return {
        "AxleBoxAcceleration": ts.make_axlebox_block(
            ["axle1_left_z", "axle1_right_z", "axle2_left_z"],
            rng.normal(size=(3, 50)),
            5000.0,
            STAMP,
            speed_mps=19.44,
            frame_id="bogie1",
        ),
        "TrackIrregularity": ts.make_track_irregularity(
            STAMP,
            start_distance_m=12.5,
            spacing_m=0.25,
            vertical_left_m=rng.normal(size=9),
            vertical_right_m=rng.normal(size=9),
            lateral_left_m=rng.normal(size=9),
            lateral_right_m=rng.normal(size=9),
        ),
        "ContactState": ts.make_contact_state(
            STAMP,
            "1L",
            sample_rate_hz=2000.0,
            speed_mps=50.0,
            nominal_radius_m=0.46,
            arrays=contact,
        ),
        "WearIncrement": ts.make_wear_increment(
            STAMP,
            "2R",
            wear_model="kth/local",
            rolling_angle_rad=np.linspace(0, 6, 11),
            wear_depth_m=np.full(11, 1e-12),
        ),
        "OorProfile": ts.make_oor_profile(
            STAMP,
            "1L",
            "estimated",
            rng.normal(scale=1e-5, size=4096),
            rng.normal(size=40),
            iteration=3,
            distance_m=1.2e5,
            nominal_radius_m=0.46,
            runout_m=4e-5,
            dominant_order=20,
        ),
        "ReprofilingAlert": ts.make_reprofiling_alert(
            STAMP, "1L", 2, "run-out 0.45 mm > limit 0.4 mm", runout_m=4.5e-4, source="measured"
        ),
        "AccelerationComparison": ts.make_acceleration_comparison(
            STAMP,
            "axle1_left_z",
            speed_mps=80.0,
            measured_rms_mps2=12.0,
            simulated_rms_mps2=11.0,
            band_center_hz=[100.0, 125.0, 160.0],
            measured_band_db=[1.0, 2.0, 3.0],
            simulated_band_db=[1.5, 2.5, 3.5],
            correlation=0.9,
        ),
    }


def test_all_seven_types_registered_with_standard_types() -> None:
    store = ts.get_typestore()
    for name in ts.POLYWEAR_TYPES:
        assert f"polywear_msgs/msg/{name}" in store.fielddefs
    for std in (
        "sensor_msgs/msg/Imu",
        "geometry_msgs/msg/TwistStamped",
        "std_msgs/msg/Header",
        "diagnostic_msgs/msg/DiagnosticArray",
    ):
        assert std in store.fielddefs
    assert set(_samples()) == set(ts.POLYWEAR_TYPES)


@pytest.mark.parametrize("name", ts.POLYWEAR_TYPES)
def test_cdr_round_trip_each_type(name: str) -> None:
    msg = _samples()[name]
    raw = ts.serialize(msg)
    back = ts.deserialize(raw, f"polywear_msgs/msg/{name}")
    _fields_equal(msg, back)
    assert ts.serialize(back) == raw


def test_reprofiling_alert_constants() -> None:
    cls: Any = ts.get_typestore().types["polywear_msgs/msg/ReprofilingAlert"]
    assert (cls.OK, cls.WARN, cls.ERROR, cls.STALE) == (0, 1, 2, 3)


@settings(max_examples=30, deadline=None)
@given(
    n_ch=st.integers(1, 6),
    n_s=st.integers(0, 200),
    stamp=st.integers(0, 2**31 * 10**9 - 1),
    speed=st.floats(0, 150),
)
def test_axlebox_round_trip_property(n_ch: int, n_s: int, stamp: int, speed: float) -> None:
    data = np.arange(n_ch * n_s, dtype=np.float32).reshape(n_ch, n_s) * 0.5
    names = [f"c{i}" for i in range(n_ch)]
    raw = ts.serialize(ts.make_axlebox_block(names, data, 5000.0, stamp, speed_mps=speed))
    block = ts.decode_axlebox(raw)
    assert block.stamp_ns == stamp
    assert block.channels == tuple(names)
    assert block.speed_mps == speed
    assert math.isnan(block.distance_m)
    np.testing.assert_array_equal(block.data, data)


def test_msgdef_contains_dependencies() -> None:
    text, rihs = ts.msgdef(ts.AXLEBOX_TYPE)
    assert text.startswith("std_msgs/Header header\n")
    assert "MSG: builtin_interfaces/Time" in text
    assert rihs.startswith("RIHS01_")


def test_unknown_type_errors() -> None:
    with pytest.raises(MessageTypeError, match="unknown message type 'foo_msgs/msg/Bar'"):
        ts.msgdef("foo_msgs/msg/Bar")
    with pytest.raises(MessageTypeError, match="foo_msgs/msg/Bar"):
        ts.deserialize(b"\x00\x01\x00\x00", "foo_msgs/msg/Bar")


def test_bad_cdr_is_bag_error() -> None:
    with pytest.raises(BagError, match="cannot deserialize 3 bytes as polywear_msgs"):
        ts.deserialize(b"abc", ts.AXLEBOX_TYPE)
    raw = ts.serialize(_samples()["AxleBoxAcceleration"])
    with pytest.raises(BagError, match="cannot deserialize"):
        ts.deserialize(raw[: len(raw) // 2], ts.AXLEBOX_TYPE)


def test_builder_input_errors() -> None:
    with pytest.raises(InputError, match="data: got 'array of shape"):
        ts.make_axlebox_block(["a", "b"], np.zeros((3, 4)), 100.0, 0)
    with pytest.raises(InputError, match="sample_rate_hz"):
        ts.make_axlebox_block(["a"], np.zeros((1, 4)), 0.0, 0)
    with pytest.raises(InputError, match="stamp_ns"):
        ts.make_header(-1)
    with pytest.raises(InputError, match="wear_depth_m"):
        ts.make_wear_increment(
            0, "1L", wear_model="brr", rolling_angle_rad=[1, 2], wear_depth_m=[1]
        )
    with pytest.raises(InputError, match="level"):
        ts.make_reprofiling_alert(0, "1L", 7, "x")


def test_msg_lookup_prefers_ament_prefix(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    share = tmp_path / "install" / "share" / "polywear_msgs" / "msg"
    share.mkdir(parents=True)
    src = ts._SOURCE_MSG_DIR
    for name in ts.POLYWEAR_TYPES:
        shutil.copy(src / f"{name}.msg", share / f"{name}.msg")
    incomplete = tmp_path / "other" / "share" / "polywear_msgs" / "msg"
    incomplete.mkdir(parents=True)
    monkeypatch.setenv("AMENT_PREFIX_PATH", f"{tmp_path / 'other'}:{tmp_path / 'install'}")
    assert ts.find_msg_dir() == share
    monkeypatch.setenv("AMENT_PREFIX_PATH", "")
    assert ts.find_msg_dir() == src


def test_msg_lookup_failure_names_places(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setattr(ts, "_SOURCE_MSG_DIR", tmp_path / "nothing")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path))
    with pytest.raises(MessageTypeError, match=r"the \.msg files were not found") as info:
        ts.find_msg_dir()
    assert "\n" not in str(info.value)
    assert str(tmp_path / "nothing") in str(info.value)


def test_joint_state_round_trip_and_rclpy_hash() -> None:
    names = ["axle1", "axle2", "axle3"]
    pos = np.array([0.0, 12.566370614359172, -1.5e3])
    msg = ts.make_joint_state(STAMP, names, pos, [31.1, 31.2, 0.0], frame_id="bogie1")
    raw = ts.serialize(msg)
    back = ts.deserialize(raw, ts.JOINT_STATE_TYPE)
    _fields_equal(msg, back)
    stamp, got_names, got_pos, got_vel = ts.decode_joint_state(raw)
    assert stamp == STAMP
    assert got_names == tuple(names)
    np.testing.assert_array_equal(got_pos, pos)
    np.testing.assert_array_equal(got_vel, [31.1, 31.2, 0.0])
    # no velocity: an empty field, as sensor_msgs/JointState allows
    _, _, _, vel = ts.decode_joint_state(ts.serialize(ts.make_joint_state(0, ["axle1"], [1.0])))
    assert vel.size == 0
    # the definition stored in bags is the standard one (the hash rclpy publishes with)
    text, rihs = ts.msgdef(ts.JOINT_STATE_TYPE)
    assert text.startswith("std_msgs/Header header\nstring[] name\nfloat64[] position\n")
    assert rihs.startswith("RIHS01_")
    assert ts.ENCODER_TOPIC == "/polywear/vehicle/joint_states"


def test_joint_state_errors() -> None:
    with pytest.raises(InputError, match=r"position_rad: got '1 values'.*one per name"):
        ts.make_joint_state(0, ["axle1", "axle2"], [1.0])
    with pytest.raises(InputError, match="velocity_radps"):
        ts.make_joint_state(0, ["axle1"], [1.0], [1.0, 2.0])
    with pytest.raises(InputError, match="finite angles"):
        ts.make_joint_state(0, ["axle1"], [math.nan])
    cls: Any = ts.get_typestore().types[ts.JOINT_STATE_TYPE]
    bad = cls(
        header=ts.make_header(0),
        name=["axle1", "axle2"],
        position=np.array([1.0]),
        velocity=np.zeros(0),
        effort=np.zeros(0),
    )
    with pytest.raises(BagError, match="2 names with 1 positions"):
        ts.decode_joint_state(ts.serialize(bad))
