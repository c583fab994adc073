"""Replay -> record round trip over a real ROS 2 graph (two nodes in separate processes).

bag_replay and bag_record run as separate processes started with ``polywear bag play`` /
``polywear bag record`` (which exec the node executables as ``polywear run`` does), on an
isolated domain with localhost discovery. Every message must arrive, in order, byte-identical.
"""

from __future__ import annotations

import signal
from pathlib import Path

import pytest
from conftest import polywear, start_polywear, wait_for_text

from polywear_ros.io.bags import iter_messages
from polywear_ros.io.samplebag import write_sample_bag

TOPICS = ("/polywear/axlebox/measured", "/polywear/vehicle/speed")


@pytest.fixture(scope="module")
def sample_bags(tmp_path_factory: pytest.TempPathFactory) -> dict[float, Path]:
    """Bags of 26 channels at 5000 Hz in 0.1 s blocks plus a speed topic, by length (s).

    60 s is the issue's bag; 15 s paces the same replay scheduler at rate 1.0 in a quarter of
    the time (the 60 s run at rate 1.0 is the slow version, and bench/bench_replay.py).
    """
    folder = tmp_path_factory.mktemp("bags")
    out = {}
    for duration_s in (15.0, 60.0):
        path = folder / f"sample_{duration_s:g}s"
        write_sample_bag(
            path, duration_s=duration_s, channels=26, sample_rate_hz=5000.0, block_s=0.1
        )
        out[duration_s] = path
    return out


def _by_topic(path: Path, topics: tuple[str, ...] = TOPICS) -> dict[str, list[bytes]]:
    out: dict[str, list[bytes]] = {t: [] for t in topics}
    for message in iter_messages(path):
        out[message.topic].append(bytes(message.data))
    return out


def _round_trip(  # noqa: PLR0917 - test helper
    bag: Path,
    tmp: Path,
    env: dict[str, str],
    rate: float,
    storage: str = "mcap",
    topics: tuple[str, ...] = TOPICS,
) -> Path:
    out = tmp / f"recorded_{rate:g}_{storage}"
    log = tmp / f"record_{rate:g}.log"
    recorder = start_polywear(["bag", "record", "-o", str(out), "-s", storage, *topics], env, log)
    try:
        wait_for_text(log, "recording", timeout=60)
        played = polywear(
            ["bag", "play", str(bag), "--rate", str(rate)], env=env, timeout=60.0 / rate + 120
        )
        assert played.returncode == 0, played.stderr
        assert "replayed" in played.stderr
    finally:
        recorder.send_signal(signal.SIGINT)
        code = recorder.wait(timeout=60)
    assert code == 0, log.read_text()
    return out


@pytest.mark.parametrize(
    ("duration_s", "rate"),
    [
        (15.0, 1.0),
        (60.0, 5.0),
        pytest.param(60.0, 1.0, marks=pytest.mark.slow),
    ],
)
def test_replay_record_round_trip_is_lossless(
    ros_env: dict[str, str],
    sample_bags: dict[float, Path],
    tmp_path: Path,
    duration_s: float,
    rate: float,
) -> None:
    bag = sample_bags[duration_s]
    recorded = _round_trip(bag, tmp_path, ros_env, rate)
    expected = _by_topic(bag)
    got = _by_topic(recorded)
    assert len(expected["/polywear/axlebox/measured"]) == round(duration_s / 0.1)
    for topic in TOPICS:
        assert len(got[topic]) == len(expected[topic]), topic
        # Byte-identical and in the same order on every topic.
        assert got[topic] == expected[topic], topic


def test_round_trip_sqlite3_storage(ros_env: dict[str, str], tmp_path: Path) -> None:
    bag = tmp_path / "short"
    write_sample_bag(bag, duration_s=3.0, channels=4, storage="sqlite3")
    recorded = _round_trip(bag, tmp_path, ros_env, 5.0, storage="sqlite3")
    assert _by_topic(recorded) == _by_topic(bag)
    assert (recorded / "metadata.yaml").read_text().count("version: 9") == 1


def test_round_trip_of_the_axle_encoders(ros_env: dict[str, str], tmp_path: Path) -> None:
    """sensor_msgs/JointState on the encoder topic is replayed and recorded like the blocks."""
    import numpy as np

    from polywear_ros.io.bags import bag_info, open_writer
    from polywear_ros.io.typestore import (
        AXLEBOX_TYPE,
        ENCODER_TOPIC,
        JOINT_STATE_TYPE,
        make_axlebox_block,
        make_joint_state,
        serialize,
    )

    bag = tmp_path / "encoders"
    start = 1_700_000_000 * 10**9
    rng = np.random.default_rng(3)
    with open_writer(bag) as w:
        w.add_topic(TOPICS[0], AXLEBOX_TYPE)
        w.add_topic(ENCODER_TOPIC, JOINT_STATE_TYPE)
        for k in range(200):  # 2 s of encoder reads at 100 Hz, a block every 0.1 s
            stamp = start + k * 10_000_000
            phi = np.floor(31.1 * k * 0.01 / 0.07) * 0.07 + np.array([0.0, 0.07])
            w.write(
                ENCODER_TOPIC,
                stamp,
                serialize(make_joint_state(stamp, ["axle1", "axle2"], phi, [31.0, 31.5])),
            )
            if k % 10 == 0:
                block = make_axlebox_block(["axle1_left_z"], rng.normal(size=(1, 500)), 5e3, stamp)
                w.write(TOPICS[0], stamp, serialize(block))
    topics = (TOPICS[0], ENCODER_TOPIC)
    recorded = _round_trip(bag, tmp_path, ros_env, 4.0, topics=topics)
    assert _by_topic(recorded, topics) == _by_topic(bag, topics)
    types = {t.name: t.msgtype for t in bag_info(recorded).topics}
    assert types[ENCODER_TOPIC] == JOINT_STATE_TYPE
