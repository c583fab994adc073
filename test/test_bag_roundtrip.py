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


def _by_topic(path: Path) -> dict[str, list[bytes]]:
    out: dict[str, list[bytes]] = {t: [] for t in TOPICS}
    for message in iter_messages(path):
        out[message.topic].append(bytes(message.data))
    return out


def _round_trip(
    bag: Path, tmp: Path, env: dict[str, str], rate: float, storage: str = "mcap"
) -> Path:
    out = tmp / f"recorded_{rate:g}_{storage}"
    log = tmp / f"record_{rate:g}.log"
    recorder = start_polywear(["bag", "record", "-o", str(out), "-s", storage, *TOPICS], env, log)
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
