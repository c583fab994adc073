"""Node track_excitation over a real ROS 2 graph: the blocks are the library's seeded sample.

The node runs as a separate process (``polywear run track_excitation --ros-args --params-file
config/track_excitation.yaml`` with a few ``-p`` overrides) and waits for this process's
subscription; the received blocks concatenated must equal
:func:`polywear_ros.physics.excitation.track.track_irregularity` with the same seed (float32), and
another seed must give another track.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import ROOT, polywear, start_polywear

from polywear_ros.io.config import load_parameter_file, validate_parameters
from polywear_ros.io.schemas import TRACK_EXCITATION

CONFIG = ROOT / "config" / "track_excitation.yaml"
CHANNELS = ("vertical_left_m", "vertical_right_m", "lateral_left_m", "lateral_right_m")
LENGTH_M = 300.0


def _receive(ros_env: dict[str, str], log: Path, seed: int, **overrides: Any) -> list[Any]:
    """Start the node with a seed, collect every block until it exits (exit code 0)."""
    import rclpy
    from polywear_msgs.msg import TrackIrregularity
    from rclpy.executors import SingleThreadedExecutor

    from polywear_ros.nodes.base import SAMPLE_QOS

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("track_excitation_test", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    blocks: list[Any] = []
    node.create_subscription(
        TrackIrregularity, "/polywear/track/irregularity", blocks.append, SAMPLE_QOS
    )
    values = {"seed": seed, "length_m": LENGTH_M, "lookahead_m": 1.0e6, **overrides}
    args = [arg for k, v in values.items() for arg in ("-p", f"{k}:={v}")]
    process = start_polywear(
        ["run", "track_excitation", "--ros-args", "--params-file", str(CONFIG), *args], ros_env, log
    )
    try:
        deadline = time.monotonic() + 60
        while process.poll() is None:
            assert time.monotonic() < deadline, log.read_text()
            executor.spin_once(timeout_sec=0.05)
        for _ in range(10):  # what is still in the queue
            executor.spin_once(timeout_sec=0.05)
    finally:
        if process.poll() is None:
            process.kill()
        node.destroy_node()
        context.try_shutdown()
    assert process.wait(timeout=30) == 0, log.read_text()
    return blocks


def _concatenate(blocks: list[Any]) -> dict[str, np.ndarray]:
    return {
        name: np.concatenate([np.frombuffer(getattr(b, name), dtype=np.float32) for b in blocks])
        for name in CHANNELS
    }


def _library(seed: int, length_m: float = LENGTH_M) -> Any:
    """The library's track for the config file's parameters."""
    from polywear_ros.physics.excitation.track import track_irregularity

    p = validate_parameters(TRACK_EXCITATION, load_parameter_file(CONFIG, "track_excitation"))
    return track_irregularity(
        p["spectrum"],
        length_m,
        p["spacing_m"],
        seed,
        tuple(p["band_m"]),
        include=p["include"] or None,
    )


def test_blocks_are_the_seeded_library_track(ros_env: dict[str, str], tmp_path: Path) -> None:
    blocks = _receive(ros_env, tmp_path / "seed7.log", 7)
    expected = _library(7)
    spacing = expected.spacing_m
    n = expected.distance_m.shape[0]
    assert len(blocks) > 1
    starts = [b.start_distance_m for b in blocks]
    sizes = [len(b.vertical_left_m) for b in blocks]
    np.testing.assert_allclose(starts, np.cumsum([0, *sizes[:-1]]) * spacing, rtol=1e-12)
    assert all(b.spacing_m == spacing for b in blocks)
    assert all(b.header.frame_id == "track" for b in blocks)
    got = _concatenate(blocks)
    for name in CHANNELS:
        assert got[name].shape == (n,), name
        np.testing.assert_array_equal(
            got[name], np.asarray(getattr(expected, name), np.float32), err_msg=name
        )
        assert np.std(got[name]) > 0, name

    other = _concatenate(_receive(ros_env, tmp_path / "seed8.log", 8))
    expected8 = _library(8)
    for name in CHANNELS:
        np.testing.assert_array_equal(other[name], np.asarray(getattr(expected8, name), np.float32))
        correlation = np.corrcoef(other[name], got[name])[0, 1]
        assert abs(correlation) < 0.5, (name, correlation)


def test_position_paces_the_blocks(ros_env: dict[str, str], tmp_path: Path) -> None:
    """At 200 m/s with a 20 m look-ahead, 300 m take about 1.4 s: blocks are not all at once."""
    log = tmp_path / "paced.log"
    start = time.monotonic()
    blocks = _receive(ros_env, log, 7, lookahead_m=20.0, speed_mps=200.0)
    assert time.monotonic() - start > 1.4 - 0.1
    stamps = np.array([b.header.stamp.sec + 1e-9 * b.header.stamp.nanosec for b in blocks])
    starts = np.array([b.start_distance_m for b in blocks])
    # Every block leaves the node at most lookahead_m ahead of the position speed * t.
    ahead = starts - 200.0 * (stamps - stamps[0])
    # The stamp is taken just after the pacing decision: allow 10 ms of scheduling jitter on a
    # loaded 2-core machine (2 m at 200 m/s), far below one more block (10 m) or the look-ahead.
    assert np.all(ahead <= 20.0 + 2.0), ahead.max()
    assert stamps[-1] - stamps[0] > 1.0


def test_out_of_range_parameter_is_one_line_exit_2(ros_env: dict[str, str], tmp_path: Path) -> None:
    bad = tmp_path / "track_excitation.yaml"
    bad.write_text(CONFIG.read_text().replace("spacing_m: 0.05", "spacing_m: -0.05"))
    result = polywear(
        ["run", "track_excitation", "--ros-args", "--params-file", str(bad)],
        env=ros_env,
        timeout=60,
    )
    assert result.returncode == 2, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    for needle in (str(bad), "spacing_m", "-0.05", "[0.0001, 10]"):
        assert needle in lines[0], (needle, lines[0])


@pytest.mark.parametrize(("name", "value"), [("band_m", "[0.05, 50.0]")])
def test_band_below_nyquist_is_one_line_exit_2(
    ros_env: dict[str, str], tmp_path: Path, name: str, value: str
) -> None:
    """A band the spacing cannot hold fails in the node (the library's check), exit 2."""
    bad = tmp_path / "track_excitation.yaml"
    bad.write_text(CONFIG.read_text().replace("band_m: [1.0, 50.0]", f"{name}: {value}"))
    result = polywear(
        ["run", "track_excitation", "--ros-args", "--params-file", str(bad)],
        env=ros_env,
        timeout=60,
    )
    assert result.returncode == 2, result.stderr
    assert name in result.stderr
    assert "Nyquist" in result.stderr


def test_speed_integrator_trapezoid_and_bad_samples() -> None:
    from polywear_ros.nodes.track_excitation import SpeedIntegrator

    speed = SpeedIntegrator(5.0)
    assert speed.add(10.0, 10.0) is None  # the first sample only sets the reference
    assert speed.position() == 0.0
    assert speed.add(12.0, 20.0) is None
    assert speed.position() == pytest.approx(30.0)
    assert "not finite" in (speed.add(13.0, float("nan")) or "")
    assert "negative" in (speed.add(13.0, -1.0) or "")
    assert "went back" in (speed.add(11.0, 20.0) or "")
    assert speed.add(12.0, 20.0) is None
    assert speed.position() == pytest.approx(50.0)


def test_follow_speed_topic(ros_env: dict[str, str], tmp_path: Path) -> None:
    """Standing still only the look-ahead is published; speed messages move the vehicle on."""
    import rclpy
    from geometry_msgs.msg import TwistStamped
    from polywear_msgs.msg import TrackIrregularity
    from rclpy.executors import SingleThreadedExecutor

    from polywear_ros.nodes.base import SAMPLE_QOS

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("track_speed_test", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    blocks: list[Any] = []
    node.create_subscription(
        TrackIrregularity, "/polywear/track/irregularity", blocks.append, SAMPLE_QOS
    )
    speed = node.create_publisher(TwistStamped, "/polywear/vehicle/speed", SAMPLE_QOS)
    log = tmp_path / "speed.log"
    values = {
        "seed": 7,
        "length_m": 100.0,
        "lookahead_m": 20.0,
        "speed_mps": 0.0,
        "follow_speed_topic": "true",
    }
    args = [arg for k, v in values.items() for arg in ("-p", f"{k}:={v}")]
    process = start_polywear(
        ["run", "track_excitation", "--ros-args", "--params-file", str(CONFIG), *args], ros_env, log
    )

    def spin_for(seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline and process.poll() is None:
            executor.spin_once(timeout_sec=0.02)

    try:
        deadline = time.monotonic() + 60
        while speed.get_subscription_count() < 1 or not blocks:
            assert time.monotonic() < deadline, log.read_text()
            assert process.poll() is None, log.read_text()
            executor.spin_once(timeout_sec=0.05)
        spin_for(1.0)
        # Blocks of 10 m starting at 0, 10, 20 m cover the 20 m look-ahead of the standing vehicle.
        assert [b.start_distance_m for b in blocks] == pytest.approx([0.0, 10.0, 20.0])
        for k in range(13):  # 100 m/s for 0.1 s per message: 10 m per message
            msg = TwistStamped()
            msg.header.stamp.sec, msg.header.stamp.nanosec = 1000, 100_000_000 * (k % 10)
            msg.header.stamp.sec += k // 10
            msg.twist.linear.x = 100.0
            speed.publish(msg)
            spin_for(0.1)
        spin_for(10.0)
    finally:
        if process.poll() is None:
            process.kill()
        node.destroy_node()
        context.try_shutdown()
    assert process.wait(timeout=30) == 0, log.read_text()
    expected = _library(7, 100.0)
    got = _concatenate(blocks)
    for name in CHANNELS:
        np.testing.assert_array_equal(got[name], np.asarray(getattr(expected, name), np.float32))


def test_forever_repeats_the_sample_seamlessly(ros_env: dict[str, str], tmp_path: Path) -> None:
    """length_m = 0: the repeat_length_m sample over and over, positions growing; SIGINT ends."""
    import signal

    import rclpy
    from polywear_msgs.msg import TrackIrregularity
    from rclpy.executors import SingleThreadedExecutor

    from polywear_ros.nodes.base import SAMPLE_QOS

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("track_forever_test", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    blocks: list[Any] = []
    node.create_subscription(
        TrackIrregularity, "/polywear/track/irregularity", blocks.append, SAMPLE_QOS
    )
    log = tmp_path / "forever.log"
    values = {
        "seed": 3,
        "length_m": 0.0,
        "repeat_length_m": 60.0,
        "lookahead_m": 200.0,
        "speed_mps": 0.0,
    }
    args = [arg for k, v in values.items() for arg in ("-p", f"{k}:={v}")]
    process = start_polywear(
        ["run", "track_excitation", "--ros-args", "--params-file", str(CONFIG), *args], ros_env, log
    )
    try:
        deadline = time.monotonic() + 60
        while not blocks or blocks[-1].start_distance_m < 200.0:
            assert time.monotonic() < deadline, log.read_text()
            assert process.poll() is None, log.read_text()
            executor.spin_once(timeout_sec=0.05)
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=30) == 0, log.read_text()
    finally:
        if process.poll() is None:
            process.kill()
        node.destroy_node()
        context.try_shutdown()
    sample = _library(3, 60.0)
    n = sample.distance_m.shape[0]
    got = _concatenate(blocks)
    total = got["vertical_left_m"].shape[0]
    assert total > 3 * n
    for name in CHANNELS:
        one = np.asarray(getattr(sample, name), np.float32)
        np.testing.assert_array_equal(got[name], np.resize(one, total), err_msg=name)


def test_rail_roughness_is_the_library_track_with_roughness(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    """rail_roughness: iso3095 publishes the library's rough track on the 1 mm grid."""
    from polywear_ros.physics.excitation.roughness import track_with_roughness

    length = 40.0
    blocks = _receive(
        ros_env,
        tmp_path / "rough.log",
        3,
        length_m=length,
        rail_roughness="iso3095",
        rail_roughness_offset_db=5.0,
    )
    p = validate_parameters(TRACK_EXCITATION, load_parameter_file(CONFIG, "track_excitation"))
    expected, spec = track_with_roughness(
        _library(3, length),
        "iso3095",
        seed=3,
        offset_db=5.0,
        wavelength_band_m=tuple(p["rail_roughness_band_m"]),
        spacing_m=p["rail_roughness_spacing_m"],
        contact_semi_length_m=p["contact_semi_length_m"],
    )
    assert spec is not None
    assert all(b.spacing_m == pytest.approx(0.001) for b in blocks)
    got = _concatenate(blocks)
    for name in CHANNELS:
        np.testing.assert_array_equal(
            got[name], np.asarray(getattr(expected, name), np.float32), err_msg=name
        )
    # the roughness is there: left minus right differs from the long-wave cross-level
    smooth = _library(3, length)
    rough_diff = got["vertical_left_m"][::50] - got["vertical_right_m"][::50]
    assert np.std(rough_diff - smooth.cross_level_m) > 1e-6
