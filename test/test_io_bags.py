"""Bag reading and writing through rosbags: round trips, metadata, and one-line errors."""

from __future__ import annotations

import json
import zlib
from pathlib import Path

import numpy as np
import pytest
import yaml
from rosbags.interfaces import QosDurability, QosHistory, QosReliability
from rosbags.rosbag2 import Reader, StoragePlugin, Writer

from polywear_ros.core.errors import BagError, InputError, MessageTypeError
from polywear_ros.io import bags
from polywear_ros.io import typestore as ts
from polywear_ros.io.samplebag import AXLEBOX_TOPIC, SPEED_TOPIC, write_sample_bag

T0 = 1_700_000_000_000_000_000
STORAGES = ["mcap", "sqlite3"]


def _one_line(exc: BaseException) -> str:
    text = str(exc)
    assert "\n" not in text
    assert "Traceback" not in text
    return text


def _write_small(path: Path, storage: str) -> list[tuple[str, int, bytes]]:
    """Write interleaved blocks and speeds, out of order, and return them in time order."""
    rng = np.random.default_rng(3)
    rows: list[tuple[str, int, bytes]] = []
    for k in range(20):
        stamp = T0 + k * 100_000_000
        block = ts.make_axlebox_block(["a", "b"], rng.normal(size=(2, 16)), 160.0, stamp)
        rows.append((AXLEBOX_TOPIC, stamp, ts.serialize(block)))
        rows.append((SPEED_TOPIC, stamp + 7, ts.serialize(ts.make_twist_stamped(stamp + 7, k))))
    with bags.open_writer(path, storage) as w:  # type: ignore[arg-type]
        w.add_topic(AXLEBOX_TOPIC, ts.AXLEBOX_TYPE)
        w.add_topic(SPEED_TOPIC, ts.TWIST_STAMPED_TYPE, bags.QOS_ALERTS)
        # Write the second half first: readers must still return receive-time order.
        for topic, stamp, raw in rows[20:] + rows[:20]:
            w.write(topic, stamp, raw)
    return sorted(rows, key=lambda r: r[1])


@pytest.mark.parametrize("storage", STORAGES)
def test_write_read_round_trip(tmp_path: Path, storage: str) -> None:
    path = tmp_path / "bag"
    rows = _write_small(path, storage)
    got = list(bags.iter_messages(path))
    assert [(m.topic, m.log_time_ns, m.data) for m in got] == rows
    assert {m.msgtype for m in got} == {ts.AXLEBOX_TYPE, ts.TWIST_STAMPED_TYPE}
    # Plain rosbags agrees, and the definitions are stored in the bag.
    with Reader(path) as reader:
        plain = [(c.topic, t, bytes(d)) for c, t, d in reader.messages()]
        assert plain == rows
        defs = {c.topic: c.msgdef.data for c in reader.connections}
    assert defs[AXLEBOX_TOPIC] == ts.msgdef(ts.AXLEBOX_TYPE)[0]


@pytest.mark.parametrize("storage", STORAGES)
def test_metadata_is_rosbag2_version_9_with_qos(tmp_path: Path, storage: str) -> None:
    path = tmp_path / "bag"
    rows = _write_small(path, storage)
    meta = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9
    assert meta["storage_identifier"] == storage
    # custom_data holds only the per-topic message digest (D48): the sum mod 2**32 of
    # zlib.crc32(log time as 8 little-endian bytes + data), computed here from the rows.
    assert set(meta["custom_data"]) == {bags.MESSAGE_CRC_KEY}
    digests: dict[str, int] = {}
    for topic, stamp, data in rows:
        crc = zlib.crc32(stamp.to_bytes(8, "little") + data)
        digests[topic] = (digests.get(topic, 0) + crc) % 2**32
    stored = json.loads(meta["custom_data"][bags.MESSAGE_CRC_KEY])
    assert {t: int(v, 16) for t, v in stored.items()} == digests
    topics = {t["topic_metadata"]["name"]: t for t in meta["topics_with_message_count"]}
    qos = topics[SPEED_TOPIC]["topic_metadata"]["offered_qos_profiles"]
    assert isinstance(qos, list)
    assert qos[0]["durability"] == "transient_local"
    assert qos[0]["reliability"] == "reliable"
    assert qos[0]["history"] == "keep_last"
    assert qos[0]["depth"] == 100
    assert topics[AXLEBOX_TOPIC]["message_count"] == 20
    assert topics[AXLEBOX_TOPIC]["topic_metadata"]["type_description_hash"].startswith("RIHS01_")
    info = bags.bag_info(path)
    speed = next(t for t in info.topics if t.name == SPEED_TOPIC)
    assert speed.offered_qos[0].durability == QosDurability.TRANSIENT_LOCAL
    assert speed.offered_qos[0].history == QosHistory.KEEP_LAST
    assert speed.offered_qos[0].reliability == QosReliability.RELIABLE


@pytest.mark.parametrize("storage", STORAGES)
def test_bag_info_and_format(tmp_path: Path, storage: str) -> None:
    path = tmp_path / "bag"
    _write_small(path, storage)
    info = bags.bag_info(path)
    assert info.storage == storage
    assert info.version == 9
    assert info.message_count == 40
    assert info.start_ns == T0
    assert info.end_ns == T0 + 19 * 100_000_000 + 7
    assert info.duration_s == pytest.approx(1.900000007)
    assert info.size_bytes > 0
    assert [(t.name, t.msgtype, t.message_count) for t in info.topics] == [
        (AXLEBOX_TOPIC, ts.AXLEBOX_TYPE, 20),
        (SPEED_TOPIC, ts.TWIST_STAMPED_TYPE, 20),
    ]
    text = bags.format_info(info)
    assert f"Storage id:        {storage}" in text
    assert "Messages:          40" in text
    assert f"Topic: {AXLEBOX_TOPIC} | Type: {ts.AXLEBOX_TYPE} | Count: 20" in text
    assert "(1700000000.000000000)" in text


def test_topic_filter_and_start_offset(tmp_path: Path) -> None:
    path = tmp_path / "bag"
    rows = _write_small(path, "mcap")
    speeds = list(bags.iter_messages(path, topics=[SPEED_TOPIC, "/not/there"]))
    assert [m.log_time_ns for m in speeds] == [r[1] for r in rows if r[0] == SPEED_TOPIC]
    late = list(bags.iter_messages(path, start_offset_s=1.0))
    assert [m.log_time_ns for m in late] == [r[1] for r in rows if r[1] >= T0 + 1_000_000_000]
    assert {m.topic for m in bags.iter_messages(path, topics=AXLEBOX_TOPIC)} == {AXLEBOX_TOPIC}


def test_topic_filter_matching_nothing(tmp_path: Path) -> None:
    path = tmp_path / "bag"
    _write_small(path, "mcap")
    with pytest.raises(InputError) as info:
        list(bags.iter_messages(path, topics=["/polywear/nope"]))
    text = _one_line(info.value)
    assert "/polywear/nope" in text
    assert AXLEBOX_TOPIC in text
    assert SPEED_TOPIC in text
    assert str(path) in text
    with pytest.raises(InputError, match="start_offset_s"):
        list(bags.iter_messages(path, start_offset_s=-1.0))


def test_missing_path(tmp_path: Path) -> None:
    missing = tmp_path / "nope"
    with pytest.raises(BagError, match="does not exist") as info:
        bags.bag_info(missing)
    assert str(missing) in _one_line(info.value)
    with pytest.raises(BagError, match="does not exist"):
        list(bags.iter_messages(missing))


def test_directory_not_a_bag(tmp_path: Path) -> None:
    (tmp_path / "x.txt").write_text("hello")
    with pytest.raises(BagError, match="not a rosbag2 bag") as info:
        bags.open_bag(tmp_path)
    assert str(tmp_path) in _one_line(info.value)


def test_file_not_a_bag(tmp_path: Path) -> None:
    junk = tmp_path / "junk.txt"
    junk.write_text("not a bag")
    with pytest.raises(BagError) as info:
        bags.open_bag(junk)
    assert str(junk) in _one_line(info.value)
    fake = tmp_path / "fake.mcap"
    fake.write_bytes(b"garbage" * 10)
    with pytest.raises(BagError, match="cannot open bag") as info:
        bags.open_bag(fake)
    assert str(fake) in _one_line(info.value)


def test_broken_metadata(tmp_path: Path) -> None:
    path = tmp_path / "bag"
    _write_small(path, "mcap")
    (path / "metadata.yaml").write_text("rosbag2_bagfile_information: [1, 2\n")
    with pytest.raises(BagError, match="cannot open bag") as info:
        bags.bag_info(path)
    assert str(path) in _one_line(info.value)


@pytest.mark.parametrize("storage", STORAGES)
def test_truncated_bag(tmp_path: Path, storage: str) -> None:
    path = tmp_path / "bag"
    write_sample_bag(path, duration_s=2.0, channels=4, storage=storage)  # type: ignore[arg-type]
    data_file = next(p for p in path.iterdir() if p.name != "metadata.yaml")
    raw = data_file.read_bytes()
    data_file.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(BagError) as info:
        list(bags.iter_messages(path))
    text = _one_line(info.value)
    assert str(path) in text
    assert info.value.__cause__ is not None


def test_truncated_bare_mcap(tmp_path: Path) -> None:
    path = tmp_path / "bag"
    write_sample_bag(path, duration_s=2.0, channels=4)
    raw = (path / "bag.mcap").read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(BagError, match="corrupt, truncated") as info:
        bags.bag_info(cut)
    assert str(cut) in _one_line(info.value)


def test_bare_mcap_file_reads(tmp_path: Path) -> None:
    path = tmp_path / "bag"
    rows = _write_small(path, "mcap")
    got = [(m.topic, m.log_time_ns, m.data) for m in bags.iter_messages(path / "bag.mcap")]
    assert got == rows
    assert bags.bag_info(path / "bag.mcap").version is None


def _write_foreign(path: Path) -> None:
    """A bag with a type the project does not know (definition embedded)."""
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection(
            "/foreign", "foo_msgs/msg/Bar", msgdef="int32 x\n", rihs01="RIHS01_" + "0" * 64
        )
        w.write(conn, T0, b"\x00\x01\x00\x00\x05\x00\x00\x00")


def test_unknown_message_type(tmp_path: Path) -> None:
    path = tmp_path / "bag"
    _write_foreign(path)
    # Raw iteration does not need the type...
    assert [m.msgtype for m in bags.iter_messages(path)] == ["foo_msgs/msg/Bar"]
    # ...deserialization does.
    with pytest.raises(MessageTypeError) as info:
        list(bags.iter_decoded(path))
    text = _one_line(info.value)
    assert "foo_msgs/msg/Bar" in text
    assert "/foreign" in text
    assert str(path) in text
    with pytest.raises(MessageTypeError, match="foo_msgs/msg/Bar"):
        bags.check_types(path)


def test_iter_decoded(tmp_path: Path) -> None:
    path = tmp_path / "bag"
    rows = _write_small(path, "sqlite3")
    got = list(bags.iter_decoded(path, topics=[SPEED_TOPIC]))
    assert [g[1] for g in got] == [r[1] for r in rows if r[0] == SPEED_TOPIC]
    assert [g[2].twist.linear.x for g in got] == list(map(float, range(20)))


def test_writer_errors(tmp_path: Path) -> None:
    path = tmp_path / "bag"
    _write_small(path, "mcap")
    with pytest.raises(BagError, match="exists already") as info:
        bags.open_writer(path)
    assert str(path) in _one_line(info.value)
    with pytest.raises(InputError, match="storage"):
        bags.open_writer(tmp_path / "b2", "rosbag1")  # type: ignore[arg-type]
    with bags.open_writer(tmp_path / "b3") as w:
        with pytest.raises(MessageTypeError, match="foo_msgs/msg/Bar"):
            w.add_topic("/x", "foo_msgs/msg/Bar")
        w.add_topic("/y", ts.TWIST_STAMPED_TYPE)
        with pytest.raises(BagError, match="added twice"):
            w.add_topic("/y", ts.TWIST_STAMPED_TYPE)
        with pytest.raises(BagError, match="was not added"):
            w.write("/z", T0, b"")
    assert bags.bag_info(tmp_path / "b3").message_count == 0


def test_writer_keeps_data_when_block_raises(tmp_path: Path) -> None:
    path = tmp_path / "bag"
    raw = ts.serialize(ts.make_twist_stamped(T0, 1.0))

    def record_then_fail() -> None:
        with bags.open_writer(path) as w:
            w.add_topic(SPEED_TOPIC, ts.TWIST_STAMPED_TYPE)
            w.write(SPEED_TOPIC, T0, raw)
            raise RuntimeError

    with pytest.raises(RuntimeError):
        record_then_fail()
    assert [m.data for m in bags.iter_messages(path)] == [raw]


def test_sample_bag_content(tmp_path: Path) -> None:
    path = tmp_path / "bag"
    sample = write_sample_bag(path, duration_s=1.05, channels=3, sample_rate_hz=1000.0, seed=4)
    assert sample.n_blocks == 10
    assert sample.samples_per_block == 100
    assert sample.channels == ("axle1_left_z", "axle1_left_y", "axle1_left_x")
    msgs = list(bags.iter_messages(path))
    blocks = [ts.decode_axlebox(m.data) for m in msgs if m.topic == AXLEBOX_TOPIC]
    stamps = [m.log_time_ns for m in msgs if m.topic == AXLEBOX_TOPIC]
    assert stamps == [b.stamp_ns for b in blocks]
    assert np.all(np.diff(stamps) == 100_000_000)
    assert blocks[0].data.shape == (3, 100)
    assert blocks[3].distance_m == pytest.approx(19.44 * 0.3)
    speed = [ts.deserialize(m.data, m.msgtype) for m in msgs if m.topic == SPEED_TOPIC]
    assert len(speed) == sample.n_speed == 10
    assert all(
        ts.stamp_to_ns(s.header) == m.log_time_ns
        for s, m in zip(speed, [m for m in msgs if m.topic == SPEED_TOPIC], strict=True)
    )
    # Deterministic: the same seed gives the same bytes, another seed does not.
    write_sample_bag(tmp_path / "again", 1.05, 3, 1000.0, seed=4)
    write_sample_bag(tmp_path / "other", 1.05, 3, 1000.0, seed=5)
    same = [m.data for m in bags.iter_messages(tmp_path / "again")]
    other = [m.data for m in bags.iter_messages(tmp_path / "other")]
    assert same == [m.data for m in msgs]
    assert other != same


def test_sample_bag_bad_parameters(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="duration_s"):
        write_sample_bag(tmp_path / "a", duration_s=0.0)
    with pytest.raises(InputError, match="block_s"):
        write_sample_bag(tmp_path / "b", block_s=1e-6, sample_rate_hz=100.0)
    with pytest.raises(InputError, match="speed_mps"):
        write_sample_bag(tmp_path / "c", speed_mps=-1.0)


def test_compare_bags_tells_equal_from_changed_and_missing(tmp_path: Path) -> None:
    original = tmp_path / "original"
    write_sample_bag(original, duration_s=1.0, channels=2, sample_rate_hz=500.0, seed=1)
    copy = tmp_path / "copy"
    write_sample_bag(copy, duration_s=1.0, channels=2, sample_rate_hz=500.0, seed=1)
    other_noise = tmp_path / "other_noise"
    write_sample_bag(other_noise, duration_s=1.0, channels=2, sample_rate_hz=500.0, seed=2)
    shorter = tmp_path / "shorter"
    write_sample_bag(shorter, duration_s=0.5, channels=2, sample_rate_hz=500.0, seed=1)
    expected_counts = dict.fromkeys((AXLEBOX_TOPIC, SPEED_TOPIC), 0)
    for message in bags.iter_messages(original):
        expected_counts[message.topic] += 1

    same = bags.compare_bags(original, copy)
    assert same == {t: (n, n, True) for t, n in expected_counts.items()}
    changed = bags.compare_bags(original, other_noise)
    assert changed[AXLEBOX_TOPIC] == (expected_counts[AXLEBOX_TOPIC],) * 2 + (False,)
    missing = bags.compare_bags(original, shorter)
    assert missing[AXLEBOX_TOPIC][1] < expected_counts[AXLEBOX_TOPIC]
    assert missing[AXLEBOX_TOPIC][2] is False
