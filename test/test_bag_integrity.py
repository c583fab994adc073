"""Nothing read from a bag is lost or corrupted silently (issue 15 item 4, D48).

- Counts: a topic whose storage channel differs from metadata.yaml by one bit of its QoS text
  (rosbags then skips it), a metadata count that is not the storage's, and a short read are
  one-line errors naming the topic, the expected and the read count; ``polywear bag info`` and
  ``polywear bag play`` exit 2.
- CRCs: the bags the project writes carry chunk, data-section and summary CRCs, checked here
  with the independent ``mcap`` reader (``validate_crcs=True``) and with plain ``zlib``; a
  flipped bit in a chunk is an error naming the file, the chunk, its offset and the CRC
  expected; random flips anywhere in an MCAP or sqlite3 bag give an error or the identical
  messages, never other data (0 silent).
- Reindex: a bag whose writer process was killed (SIGKILL) at random points is made readable,
  with every whole chunk: the count equals the messages the independent ``mcap`` stream reader
  finds in the torn file's whole chunks, and the recovered messages are the first ones the
  writer logged, byte for byte.
"""

from __future__ import annotations

import os
import shutil
import signal
import sqlite3
import struct
import subprocess
import sys
import time
import zlib
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import polywear
from mcap.exceptions import McapError
from mcap.reader import make_reader
from mcap.records import Chunk, DataEnd, Footer, Message
from mcap.stream_reader import CRCValidationError, StreamReader

from polywear_ros.core.errors import BagError, InputError
from polywear_ros.io import bags
from polywear_ros.io.bag_integrity import verify_mcap
from polywear_ros.io.bag_reindex import format_reindex, reindex_bag
from polywear_ros.io.samplebag import AXLEBOX_TOPIC, SPEED_TOPIC, write_sample_bag

N_BLOCKS = 80  # 8 s of 0.1 s blocks; 8 channels of 5 kHz: 16 kB per block, 2 chunks of 1 MiB


@pytest.fixture(scope="module")
def sample(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("integrity")
    out = {}
    for storage in ("mcap", "sqlite3"):
        out[storage] = folder / storage
        write_sample_bag(
            out[storage], duration_s=N_BLOCKS * 0.1, channels=8, sample_rate_hz=5000.0,
            storage=storage,
        )  # fmt: skip
    return out


def _copy(src: Path, tmp: Path, name: str = "bag") -> Path:
    dst = tmp / name
    shutil.copytree(src, dst)
    return dst


def _read_all(path: Path) -> list[tuple[str, int, bytes]]:
    return [(m.topic, m.log_time_ns, bytes(m.data)) for m in bags.iter_messages(path)]


def _one_line_exit_2(result: subprocess.CompletedProcess[str], *needles: str) -> None:
    assert result.returncode == 2, result.stdout + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])


# --------------------------------------------------------------------------------------------
# counts
# --------------------------------------------------------------------------------------------


def test_one_bit_of_qos_text_drops_no_topic_silently(
    sample: dict[str, Path], tmp_path: Path
) -> None:
    """The issue's case: depth 100 -> 101 in metadata.yaml (one bit) for the speed topic."""
    bag = _copy(sample["mcap"], tmp_path)
    meta = bag / "metadata.yaml"
    text = meta.read_text()
    at = text.rfind("depth: 100")  # the last topic's profile: /polywear/vehicle/speed
    assert text[:at].count("name:") == 2
    meta.write_text(text[:at] + "depth: 101" + text[at + 10 :])
    # rosbags alone reads the bag with one topic silently missing (what made play exit 0).
    from rosbags.rosbag2 import Reader

    with Reader(bag) as reader:
        plain = {c.topic for c, _, _ in reader.messages()}
    assert plain == {AXLEBOX_TOPIC}
    with pytest.raises(BagError) as err:
        bags.open_bag(bag)
    text = str(err.value)
    for needle in (f"topic {SPEED_TOPIC}", f"says {N_BLOCKS} messages", "has 0 that the reader"):
        assert needle in text
    assert "offered QoS profiles" in text
    for command in (["bag", "info", str(bag)], ["bag", "play", str(bag)]):
        _one_line_exit_2(polywear(command, timeout=60), SPEED_TOPIC, f"says {N_BLOCKS}", "has 0")


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_metadata_count_not_the_storages(
    sample: dict[str, Path], tmp_path: Path, storage: str
) -> None:
    bag = _copy(sample[storage], tmp_path)
    meta = bag / "metadata.yaml"
    data = yaml.safe_load(meta.read_text())
    info = data["rosbag2_bagfile_information"]
    info["topics_with_message_count"][0]["message_count"] = N_BLOCKS + 7
    meta.write_text(yaml.safe_dump(data, sort_keys=False))
    topic = info["topics_with_message_count"][0]["topic_metadata"]["name"]
    result = polywear(["bag", "info", str(bag)], timeout=60)
    _one_line_exit_2(result, topic, f"says {N_BLOCKS + 7} messages", f"has {N_BLOCKS}")


def _patch_statistics(file: Path, extra: int) -> None:
    """Add ``extra`` to the MCAP summary's message count and its first channel's count.

    The summary then promises messages the chunks do not hold; its CRC is zeroed, as a writer
    without CRCs would leave it.
    """
    raw = bytearray(file.read_bytes())
    summary_start = struct.unpack_from("<Q", raw, len(raw) - 37 + 9)[0]
    pos = summary_start
    while raw[pos] != 0x0B:
        pos += 9 + struct.unpack_from("<Q", raw, pos + 1)[0]
    body = pos + 9
    struct.pack_into("<Q", raw, body, struct.unpack_from("<Q", raw, body)[0] + extra)
    first = body + 8 + 2 + 4 * 4 + 16 + 4  # the first (channel id, count) entry
    struct.pack_into("<Q", raw, first + 2, struct.unpack_from("<Q", raw, first + 2)[0] + extra)
    struct.pack_into("<I", raw, len(raw) - 12, 0)
    file.write_bytes(bytes(raw))


def test_short_read_is_an_error_naming_topic_and_counts(
    sample: dict[str, Path], tmp_path: Path
) -> None:
    bag = _copy(sample["mcap"], tmp_path)
    _patch_statistics(next(bag.glob("*.mcap")), 3)
    meta = bag / "metadata.yaml"
    data = yaml.safe_load(meta.read_text())
    first = data["rosbag2_bagfile_information"]["topics_with_message_count"][0]
    first["message_count"] += 3
    meta.write_text(yaml.safe_dump(data, sort_keys=False))
    topic = first["topic_metadata"]["name"]
    with bags.open_bag(bag) as reader:  # the storage's summary agrees with the metadata
        assert reader.expected_counts()[topic] == N_BLOCKS + 3
        with pytest.raises(BagError, match="short read") as err:
            for _ in reader.messages():
                pass
    assert f"topic {topic}: read {N_BLOCKS} messages, the metadata says {N_BLOCKS + 3}" in str(
        err.value
    )
    _one_line_exit_2(polywear(["bag", "info", str(bag)], timeout=60), topic, "short read")


# --------------------------------------------------------------------------------------------
# CRCs
# --------------------------------------------------------------------------------------------


def test_written_mcap_carries_valid_crcs_by_the_independent_reader(
    sample: dict[str, Path],
) -> None:
    file = sample["mcap"] / "mcap.mcap"
    chunks, data_end, footer, messages = [], None, None, 0
    with file.open("rb") as stream:
        for record in StreamReader(stream, validate_crcs=True, emit_chunks=True).records:
            if isinstance(record, Chunk):
                chunks.append(record)
            elif isinstance(record, DataEnd):
                data_end = record
            elif isinstance(record, Footer):
                footer = record
    assert len(chunks) >= 2
    for chunk in chunks:
        assert chunk.compression == ""
        assert chunk.uncompressed_crc != 0
        assert chunk.uncompressed_crc == zlib.crc32(chunk.data)
    raw = file.read_bytes()
    assert data_end is not None
    assert footer is not None
    assert data_end.data_section_crc == zlib.crc32(raw[: footer.summary_start - 13])
    assert footer.summary_crc == zlib.crc32(raw[footer.summary_start : len(raw) - 12])
    with file.open("rb") as stream:  # every message, every chunk CRC checked
        messages = sum(1 for _ in make_reader(stream, validate_crcs=True).iter_messages())
    assert messages == 2 * N_BLOCKS
    assert verify_mcap(file).chunks_with_crc == len(chunks)


def _chunk_spans(file: Path) -> list[tuple[int, int, int]]:
    """(record offset, first data byte, end) of each chunk record, by plain parsing."""
    raw = file.read_bytes()
    spans, pos = [], 8
    while pos < len(raw):
        opcode, length = raw[pos], struct.unpack_from("<Q", raw, pos + 1)[0]
        if opcode == 0x0F:
            break
        if opcode == 0x06:
            name_len = struct.unpack_from("<I", raw, pos + 9 + 28)[0]
            spans.append((pos, pos + 9 + 28 + 4 + name_len + 8, pos + 9 + length))
        pos += 9 + length
    return spans


def test_a_flipped_bit_in_a_chunk_names_file_chunk_offset_and_crc(
    sample: dict[str, Path], tmp_path: Path
) -> None:
    bag = _copy(sample["mcap"], tmp_path)
    file = next(bag.glob("*.mcap"))
    spans = _chunk_spans(file)
    chunk_at, data_start, end = spans[1]
    raw = bytearray(file.read_bytes())
    raw[(data_start + end) // 2] ^= 0x10
    file.write_bytes(bytes(raw))
    # the independent reader agrees that the chunk is bad
    with file.open("rb") as stream, pytest.raises(CRCValidationError) as independent:
        for _ in StreamReader(stream, validate_crcs=True).records:
            pass
    expected = independent.value.expected
    result = polywear(["bag", "info", str(bag)], timeout=60)
    _one_line_exit_2(result, str(file), f"chunk 1 at byte {chunk_at}", f"expected {expected:#010x}")
    with pytest.raises(BagError, match=f"chunk 1 at byte {chunk_at}"):
        _read_all(bag)


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_random_flips_are_detected_or_harmless(
    sample: dict[str, Path], tmp_path: Path, storage: str
) -> None:
    """24 single-bit flips at random offsets: every read is an error or the original data."""
    original = _read_all(sample[storage])
    file = next(sample[storage].glob("*.mcap" if storage == "mcap" else "*.db3"))
    rng = np.random.default_rng(15)
    size = file.stat().st_size
    outcomes = {"error": 0, "identical": 0}
    for k in range(24):
        bag = _copy(sample[storage], tmp_path, f"flip{k}")
        target = bag / file.name
        raw = bytearray(target.read_bytes())
        raw[int(rng.integers(0, size))] ^= 1 << int(rng.integers(0, 8))
        target.write_bytes(bytes(raw))
        try:
            got = _read_all(bag)
            bags.bag_info(bag)
        except BagError:
            outcomes["error"] += 1
            continue
        assert got == original, f"flip {k}: other data read without an error"
        outcomes["identical"] += 1
    assert outcomes["error"] >= 12, outcomes  # most bytes are message data


def test_sqlite3_message_bytes_changed_in_place_are_detected(
    sample: dict[str, Path], tmp_path: Path
) -> None:
    """A valid database with one message's bytes changed: quick_check passes, the digest not."""
    bag = _copy(sample["sqlite3"], tmp_path)
    with sqlite3.connect(next(bag.glob("*.db3"))) as conn:
        (data,) = conn.execute("SELECT data FROM messages WHERE id = 7").fetchone()
        changed = bytearray(data)
        changed[len(changed) // 2] ^= 1
        conn.execute("UPDATE messages SET data = ? WHERE id = 7", (bytes(changed),))
    conn.close()
    result = polywear(["bag", "info", str(bag)], timeout=60)
    _one_line_exit_2(result, "message digest", "corrupt messages")


# --------------------------------------------------------------------------------------------
# reindex after a killed writer
# --------------------------------------------------------------------------------------------

WRITER = r"""
import sys
from polywear_ros.io.bags import open_writer
from polywear_ros.io.samplebag import AXLEBOX_TOPIC, AXLEBOX_TYPE

path, storage, pad = sys.argv[1], sys.argv[2], int(sys.argv[3])
with open_writer(path, storage) as w:
    w.add_topic(AXLEBOX_TOPIC, AXLEBOX_TYPE)
    for i in range(10**7):
        data = i.to_bytes(8, "little") * (pad // 8)
        w.write(AXLEBOX_TOPIC, 1_700_000_000_000_000_000 + i * 1_000_000, data)
        print(i, flush=True)  # after the write: the log is a lower bound of what was written
"""


def _independent_whole_chunk_messages(file: Path) -> int:
    """Messages in the whole, CRC-valid chunks of a torn MCAP file (the mcap stream reader)."""
    count = 0
    with file.open("rb") as stream:
        try:
            for record in StreamReader(stream, validate_crcs=True).records:
                count += isinstance(record, Message)
        except (McapError, EOFError, struct.error, ValueError):
            pass  # the torn tail
    return count


@pytest.mark.parametrize(
    ("storage", "seed"),
    [
        ("mcap", 1),
        ("sqlite3", 3),
        *(pytest.param("mcap", seed, marks=pytest.mark.slow) for seed in (2, 4, 5, 6)),
        *(pytest.param("sqlite3", seed, marks=pytest.mark.slow) for seed in (7, 8)),
    ],
)
def test_killed_writer_reindexed_to_a_prefix(tmp_path: Path, storage: str, seed: int) -> None:
    rng = np.random.default_rng(seed)
    bag, log = tmp_path / "bag", tmp_path / "writer.log"
    script = tmp_path / "writer.py"
    script.write_text(WRITER)
    with log.open("wb") as out:
        proc = subprocess.Popen(
            [sys.executable, str(script), str(bag), storage, "3000"], stdout=out, env=os.environ
        )
        # kill at a random point after the writer passed its second MiB (the log says so)
        deadline = time.monotonic() + 60
        threshold = int(rng.integers(700, 2500))
        while time.monotonic() < deadline and log.read_bytes().count(b"\n") < threshold:
            time.sleep(0.01)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    logged = [int(x) for x in log.read_text().split()]
    assert len(logged) >= threshold
    assert not (bag / "metadata.yaml").exists()
    with pytest.raises(BagError, match=r"no metadata\.yaml"):
        bags.open_bag(bag)
    report = reindex_bag(bag)
    text = format_reindex(report)
    assert f"{report.messages} messages recovered" in text
    got = [int.from_bytes(m.data[:8], "little") for m in bags.iter_messages(bag)]
    assert got == list(range(len(got)))  # a prefix of what the writer sent, in order
    assert report.messages == len(got) == report.topics[AXLEBOX_TOPIC]
    assert len(got) <= len(logged) + 1  # the write of the message after the last logged one
    original = report.backup / f"bag.{'mcap' if storage == 'mcap' else 'db3'}"
    if storage == "mcap":
        assert len(got) == _independent_whole_chunk_messages(original)
        assert report.chunks >= 1
        assert report.chunks == report.chunks_with_crc
        with (bag / "bag.mcap").open("rb") as stream:
            reader = make_reader(stream, validate_crcs=True)
            again = [int.from_bytes(m.data[:8], "little") for _, _, m in reader.iter_messages()]
        assert again == got
    else:
        copy = tmp_path / "copy.db3"
        for part in original.parent.glob("bag.db3*"):
            shutil.copy2(part, tmp_path / part.name.replace("bag.db3", "copy.db3"))
        with sqlite3.connect(copy) as conn:  # SQLite's own recovery of the journal
            (committed,) = conn.execute("SELECT count(*) FROM messages").fetchone()
        conn.close()
        assert len(got) == committed
        assert committed >= 1
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["message_count"] == len(got)
    assert meta["starting_time"]["nanoseconds_since_epoch"] == 1_700_000_000_000_000_000
    assert meta["duration"]["nanoseconds"] == (len(got) - 1) * 1_000_000
    assert bags.bag_info(bag).message_count == len(got)  # verified read: CRCs and digest


def test_reindex_of_a_closed_bag_keeps_every_message(
    sample: dict[str, Path], tmp_path: Path
) -> None:
    bag = _copy(sample["mcap"], tmp_path)
    before = _read_all(bag)
    result = polywear(["bag", "reindex", str(bag), "--no-backup"], timeout=60)
    assert result.returncode == 0, result.stderr
    assert f"{len(before)} messages recovered" in result.stdout
    assert "0 bytes of torn tail (the file had been closed)" in result.stdout
    assert _read_all(bag) == before
    assert not bag.with_name("bag.orig").exists()


def test_reindex_errors_are_one_line(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="an existing bag folder"):
        reindex_bag(tmp_path / "none")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match=r"exactly one \.mcap or \.db3 file"):
        reindex_bag(tmp_path / "empty")
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "junk.mcap").write_bytes(b"not an mcap file")
    _one_line_exit_2(polywear(["bag", "reindex", str(tmp_path / "junk")]), "not an MCAP file")
    assert (tmp_path / "junk" / "junk.mcap").read_bytes() == b"not an mcap file"
    with pytest.raises(InputError):
        reindex_bag(tmp_path / "junk.mcap")
