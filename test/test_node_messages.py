"""nodes.messages: library results -> messages -> library arrays, through CDR as on a topic.

Every message built here is serialized and deserialized with rclpy (as a subscriber receives it,
with ``array.array`` fields), then converted back; the values must be the library's (float64
exactly, float32 fields to float32 rounding).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from conftest import ROOT

from polywear_ros.core.errors import InputError

MODEL_CONFIG = ROOT / "config" / "wheelset_table3_1.yaml"
SPEED = 19.44  # m/s
RATE = 5000.0  # Hz


def _received(msg: Any) -> Any:
    from rclpy.serialization import deserialize_message, serialize_message

    return deserialize_message(serialize_message(msg), type(msg))


@pytest.fixture(scope="module")
def run() -> Any:
    from polywear_ros.physics.dynamics import load_model, simulate

    model = load_model(MODEL_CONFIG)
    return model, simulate(model, SPEED, SPEED * 0.02, output_rate_hz=RATE)


def test_contact_state_carries_the_wheels_contact(ros_env: dict[str, str], run: Any) -> None:
    from polywear_ros.nodes.messages import contact_block, contact_state_message

    model, result = run
    wheel = model.wheel_ids[1]
    contact = result.contact[wheel]
    msg = _received(
        contact_state_message(
            contact,
            (10, 60),
            wheel_id=wheel,
            stamp=_stamp(2.5),
            frame_id="f",
            rate_hz=RATE,
            speed_mps=SPEED,
            nominal_radius_m=0.46,
        )
    )
    assert (msg.wheel_id, msg.header.frame_id, msg.sample_rate_hz) == (wheel, "f", RATE)
    assert (msg.speed_mps, msg.nominal_radius_m) == (SPEED, 0.46)
    block = contact_block(msg)
    assert block.size == 50
    assert block.speed_mps == SPEED
    for got, expected in (
        (block.rolling_angle_rad, contact.rolling_angle_rad),
        (block.normal_force_n, contact.normal_force_n),
        (block.creepage_longitudinal, contact.creepage_longitudinal),
        (block.creepage_lateral, contact.creepage_lateral),
        (block.spin_1pm, contact.spin_1pm),
        (block.semi_axis_a_m, contact.semi_axis_a_m),
        (block.semi_axis_b_m, contact.semi_axis_b_m),
    ):
        np.testing.assert_array_equal(got, expected[10:60])
    assert block.kalker is not None
    for got, expected in zip(block.kalker, (contact.c11, contact.c22, contact.c23), strict=True):
        np.testing.assert_array_equal(got, np.broadcast_to(expected, (result.time_s.size,))[10:60])


def _stamp(seconds: float) -> Any:
    from polywear_ros.nodes.messages import stamp_from_s

    return stamp_from_s(seconds)


def test_axlebox_block_is_channel_major(ros_env: dict[str, str], run: Any) -> None:
    from polywear_ros.nodes.messages import axlebox_channels, axlebox_message, axlebox_samples

    model, result = run
    ends = model.axle_end_ids()
    channels = axlebox_channels(ends)
    msg = _received(
        axlebox_message(
            result, ends, (5, 45), channels=channels, stamp=_stamp(1.0), frame_id="a", rate_hz=RATE
        )
    )
    assert list(msg.channels) == channels
    assert msg.samples_per_channel == 40
    assert msg.distance_m == pytest.approx(SPEED * 5 / RATE)
    data = axlebox_samples(msg)
    assert data.shape == (3 * len(ends), 40)
    for k, end in enumerate(ends):
        acc = result.axlebox[end]
        for j, axis in enumerate((acc.vertical_mps2, acc.lateral_mps2, acc.longitudinal_mps2)):
            np.testing.assert_array_equal(data[3 * k + j], axis[5:45].astype(np.float32))
    msg.samples_per_channel = 41
    with pytest.raises(InputError, match="samples_per_channel"):
        axlebox_samples(msg)


def test_oor_profile_and_wear_increment(ros_env: dict[str, str]) -> None:
    from std_msgs.msg import Header

    from polywear_ros.nodes.messages import (
        as_float64,
        oor_profile_message,
        wear_increment_message,
    )

    profile = 1e-6 * np.sin(3 * np.linspace(0.0, 2 * math.pi, 64, endpoint=False))
    msg = _received(
        oor_profile_message(
            stamp=_stamp(3.0),
            frame_id="w",
            wheel_id="1L",
            source="simulated",
            iteration=4,
            distance_m=12.5,
            nominal_radius_m=0.46,
            radius_deviation_m=profile,
            order_level_db=[1.0, math.nan],
            runout_m=2e-6,
            dominant_order=-1,
        )
    )
    np.testing.assert_array_equal(as_float64(msg.radius_deviation_m), profile)
    assert np.isnan(as_float64(msg.order_level_db)[1])
    assert (msg.iteration, msg.distance_m, msg.dominant_order) == (4, 12.5, 0)
    header = Header(frame_id="c")
    wear = _received(wear_increment_message(header, "2R", "kth/local", [0.0, 0.1], [1e-12, 0.0]))
    assert (wear.header.frame_id, wear.wheel_id, wear.wear_model) == ("c", "2R", "kth/local")
    np.testing.assert_array_equal(as_float64(wear.wear_depth_m), [1e-12, 0.0])


def test_track_block_round_trip(ros_env: dict[str, str]) -> None:
    from polywear_ros.nodes.messages import track_irregularity_message, track_rails

    rails = [np.linspace(-1e-3, 1e-3, 11) * (k + 1) for k in range(4)]
    msg = _received(
        track_irregularity_message(
            rails, start_distance_m=2.5, spacing_m=0.25, stamp=_stamp(0.0), frame_id="t"
        )
    )
    assert (msg.start_distance_m, msg.spacing_m) == (2.5, 0.25)
    for got, rail in zip(track_rails(msg), rails, strict=True):
        assert got.dtype == np.float64
        np.testing.assert_array_equal(got, rail.astype(np.float32))


@pytest.mark.parametrize(
    ("seconds", "sec", "nanosec"),
    [(0.0, 0, 0), (12.25, 12, 250_000_000), (1.9999999999, 1, 999_999_999)],
)
def test_stamps(ros_env: dict[str, str], seconds: float, sec: int, nanosec: int) -> None:
    from polywear_msgs.msg import WearIncrement

    from polywear_ros.nodes.messages import stamp_from_s, stamp_s

    stamp = stamp_from_s(seconds)
    assert (stamp.sec, stamp.nanosec) == (sec, nanosec)
    msg = WearIncrement()
    msg.header.stamp = stamp
    assert stamp_s(msg) == pytest.approx(seconds, abs=1e-9)


def test_joint_state_of_the_axle_encoders(ros_env: dict[str, str]) -> None:
    from sensor_msgs.msg import JointState

    from polywear_ros.io.typestore import make_joint_state, serialize
    from polywear_ros.nodes.messages import joint_state_positions

    msg = JointState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 1_700_000_000, 250_000_000
    msg.name = ["axle1", "axle2"]
    msg.position = [12.5, 12.25]
    msg.velocity = [31.0, 30.9]
    names, stamp, position = joint_state_positions(_received(msg))
    assert names == ["axle1", "axle2"]
    assert stamp == pytest.approx(1_700_000_000.25)
    np.testing.assert_array_equal(position, [12.5, 12.25])
    # the bytes the type store writes into bags are the ones rclpy reads (demo bag, convert)
    from rclpy.serialization import deserialize_message

    raw = serialize(make_joint_state(5 * 10**9, ["axle3"], [1.5], [2.0]))
    names, stamp, position = joint_state_positions(deserialize_message(raw, JointState))
    assert (names, stamp, position.tolist()) == (["axle3"], 5.0, [1.5])
    msg.position = [1.0]
    with pytest.raises(InputError, match="one per joint name"):
        joint_state_positions(_received(msg))
