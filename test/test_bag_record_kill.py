"""``bag record`` killed with SIGKILL mid-run, then ``bag reindex``; ``bag play`` of a short bag.

A real graph: ``polywear bag play`` of a sample bag (the publisher; its own record of what it
sent is the source bag, in order) and ``polywear bag record`` (flush every 0.5 s) in separate
processes; the recorder is killed with SIGKILL at a random time during the replay. The left
folder has no metadata.yaml and nothing reads it; ``polywear bag reindex`` makes it readable:
the project reader and the independent ``mcap`` reader (CRCs validated) read the same messages,
as many as the independent stream reader finds in the torn file's whole chunks, and on every
topic they are the first messages the publisher sent, byte for byte (D48).
"""

from __future__ import annotations

import signal
import struct
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import polywear, start_polywear, wait_for_text
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Message
from mcap.stream_reader import StreamReader

from polywear_ros.io.bags import iter_messages
from polywear_ros.io.samplebag import AXLEBOX_TOPIC, SPEED_TOPIC, write_sample_bag

TOPICS = (AXLEBOX_TOPIC, SPEED_TOPIC)


@pytest.fixture(scope="module")
def source(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """20 s of 0.1 s blocks, 26 channels at 5 kHz (52 kB a block) and the speed topic."""
    path = tmp_path_factory.mktemp("kill") / "source"
    write_sample_bag(path, duration_s=20.0, channels=26, sample_rate_hz=5000.0, block_s=0.1)
    return path


def _by_topic(path: Path) -> dict[str, list[bytes]]:
    out: dict[str, list[bytes]] = {t: [] for t in TOPICS}
    for message in iter_messages(path):
        out[message.topic].append(bytes(message.data))
    return out


def _whole_chunk_messages(file: Path) -> int:
    count = 0
    with file.open("rb") as stream:
        try:
            for record in StreamReader(stream, validate_crcs=True).records:
                count += isinstance(record, Message)
        except (McapError, EOFError, struct.error, ValueError):
            pass  # the torn tail
    return count


@pytest.mark.parametrize("seed", [11, pytest.param(12, marks=pytest.mark.slow)])
def test_sigkill_of_bag_record_then_reindex(
    ros_env: dict[str, str], source: Path, tmp_path: Path, seed: int
) -> None:
    sent = _by_topic(source)
    out, log = tmp_path / "recorded", tmp_path / "record.log"
    recorder = start_polywear(
        ["bag", "record", "-o", str(out), "--flush-period", "0.5", *TOPICS], ros_env, log
    )
    play_log = tmp_path / "play.log"
    player = None
    try:
        wait_for_text(log, "recording", timeout=60)
        player = start_polywear(["bag", "play", str(source), "--rate", "4"], ros_env, play_log)
        wait_for_text(play_log, "replaying", timeout=60)
        wait_for_text(log, f"subscribed to {SPEED_TOPIC}", timeout=60)
        time.sleep(float(np.random.default_rng(seed).uniform(1.5, 3.5)))  # a random point
        recorder.send_signal(signal.SIGKILL)
        assert recorder.wait(timeout=30) == -signal.SIGKILL
        player.send_signal(signal.SIGINT)  # the rest of the replay goes nowhere
        player.wait(timeout=60)
    finally:
        for proc in (recorder, player):
            if proc is not None and proc.poll() is None:
                proc.kill()
                proc.wait(timeout=30)
    assert not (out / "metadata.yaml").exists()
    unreadable = polywear(["bag", "info", str(out)], env=ros_env)
    assert unreadable.returncode == 2
    assert "no metadata.yaml" in unreadable.stderr
    result = polywear(["bag", "reindex", str(out)], env=ros_env)
    assert result.returncode == 0, result.stderr
    got = _by_topic(out)
    recovered = sum(len(v) for v in got.values())
    assert f"{recovered} messages recovered" in result.stdout
    assert "not closed" in result.stdout
    # every topic: the first messages the publisher sent, in order, byte for byte
    for topic in TOPICS:
        assert got[topic] == sent[topic][: len(got[topic])], topic
    # every whole chunk of the torn file, as the independent stream reader counts them
    (torn,) = (tmp_path / "recorded.orig").glob("*.mcap")
    assert recovered == _whole_chunk_messages(torn)
    assert recovered > 0  # at least one flush (0.5 s) before the kill (>= 1.5 s of replay)
    (file,) = out.glob("*.mcap")
    with file.open("rb") as stream:
        reader = make_reader(stream, validate_crcs=True)
        independent = [bytes(m.data) for _, _, m in reader.iter_messages(log_time_order=False)]
    assert sorted(independent) == sorted(b for v in got.values() for b in v)
    meta = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    counts = {
        t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]
    }
    assert counts == {t: len(v) for t, v in got.items() if v or t in counts}
    # no metadata survived the kill: the distribution bag_record writes (D32)
    assert meta["ros_distro"] == (ros_env.get("ROS_DISTRO") or "jazzy")


def _short_read_bag(src: Path, dst: Path, extra: int = 3) -> None:
    """A bag whose metadata and MCAP summary both promise ``extra`` more blocks than stored."""
    import shutil

    shutil.copytree(src, dst)
    (file,) = dst.glob("*.mcap")
    raw = bytearray(file.read_bytes())
    summary_start = struct.unpack_from("<Q", raw, len(raw) - 37 + 9)[0]
    pos = summary_start
    while raw[pos] != 0x0B:
        pos += 9 + struct.unpack_from("<Q", raw, pos + 1)[0]
    body = pos + 9
    struct.pack_into("<Q", raw, body, struct.unpack_from("<Q", raw, body)[0] + extra)
    first = body + 8 + 2 + 4 * 4 + 16 + 4
    struct.pack_into("<Q", raw, first + 2, struct.unpack_from("<Q", raw, first + 2)[0] + extra)
    struct.pack_into("<I", raw, len(raw) - 12, 0)
    file.write_bytes(bytes(raw))
    meta = dst / "metadata.yaml"
    data = yaml.safe_load(meta.read_text())
    data["rosbag2_bagfile_information"]["topics_with_message_count"][0]["message_count"] += extra
    meta.write_text(yaml.safe_dump(data, sort_keys=False))


def test_play_of_a_short_bag_exits_2_naming_topic_and_counts(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    src = tmp_path / "src"
    write_sample_bag(src, duration_s=2.0, channels=2)
    bag = tmp_path / "short"
    _short_read_bag(src, bag)
    played = polywear(
        ["bag", "play", str(bag), "--rate", "10", "--wait-for-subscribers", "0"], env=ros_env
    )
    assert played.returncode == 2, played.stderr
    errors = [line for line in played.stderr.splitlines() if "ERROR" in line]
    assert len(errors) == 1, played.stderr
    assert (
        f"topic {AXLEBOX_TOPIC}: read 20 messages, the metadata says 23 (short read)" in errors[0]
    )
    assert "replayed" not in played.stderr  # nothing presented as a success
