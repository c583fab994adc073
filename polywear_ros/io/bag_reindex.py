"""``polywear bag reindex``: make a bag whose writer was killed readable again (D48).

A recorder killed mid-run (SIGKILL, power loss) leaves its bag folder without
``metadata.yaml`` and, for MCAP, a storage file without summary and footer whose last record
may be cut. :func:`reindex_bag` reads what can be read (:func:`~polywear_ros.io.bag_integrity.
recover_messages`: the messages of every whole chunk whose CRC is valid, in file order; for
sqlite3 every committed row, after SQLite's own recovery of its journal), writes them into a
new bag of the same storage with the project's writer (so it has chunk CRCs, a summary, and a
``metadata.yaml`` with the counts, time range and topics of what was recovered), and puts it in
the bag's place. The original folder is kept beside it as ``<bag>.orig`` (``backup=False``
deletes it). A bag that was closed normally is rebuilt the same way (the same messages).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import sqlite3
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import yaml
from rosbags.rosbag2.metadata import parse_qos

from polywear_ros.core.errors import BagError, InputError, MessageTypeError
from polywear_ros.io.bag_integrity import (
    RecoveredChannel,
    RecoveredMessage,
    Recovery,
    recover_messages,
)
from polywear_ros.io.bags import BagWriter, Storage, open_writer
from polywear_ros.io.typestore import msgdef

if TYPE_CHECKING:
    from collections.abc import Iterator

__all__ = ["ReindexReport", "format_reindex", "reindex_bag"]

_NS_PER_S = 1_000_000_000


@dataclass(frozen=True)
class ReindexReport:
    """What :func:`reindex_bag` recovered and what it cut.

    Attributes:
        path: The rebuilt bag (the same folder).
        storage: ``mcap`` or ``sqlite3``.
        backup: The original folder kept (None when deleted).
        messages: Messages recovered.
        topics: Messages recovered per topic.
        start_ns: Log time of the first recovered message, ns (0 if none).
        end_ns: Log time of the last recovered message, ns (0 if none).
        chunks: Whole MCAP chunks recovered (0 for sqlite3).
        chunks_with_crc: Of these, chunks whose CRC was checked.
        corrupt_chunks: Whole chunks dropped because their CRC did not match.
        cut_bytes: Bytes of the torn tail dropped (the open chunk of a killed writer).
        dropped_messages: Messages of recovered chunks not written: of a channel whose record
            was lost, or of a type whose definition could not be recovered.
        closed: Whether the storage file had been closed normally (a DataEnd record; for
            sqlite3 whether a metadata.yaml existed).
        skipped_topics: Topics dropped, each with the reason.
    """

    path: Path
    storage: str
    backup: Path | None
    messages: int
    topics: dict[str, int]
    start_ns: int
    end_ns: int
    chunks: int = 0
    chunks_with_crc: int = 0
    corrupt_chunks: int = 0
    cut_bytes: int = 0
    dropped_messages: int = 0
    closed: bool = False
    skipped_topics: dict[str, str] = field(default_factory=dict)


def _storage_file(bag: Path) -> tuple[Path, Storage]:
    """The one storage file of a bag folder (``.mcap`` or ``.db3``)."""
    files = sorted(p for p in bag.iterdir() if p.suffix in {".mcap", ".db3"} and p.is_file())
    if len(files) != 1:
        names = ", ".join(p.name for p in files) or "none"
        raise InputError(
            f"{bag}: storage files", names, "exactly one .mcap or .db3 file in the bag folder"
        )
    return files[0], "mcap" if files[0].suffix == ".mcap" else "sqlite3"


def _definition(channel: RecoveredChannel) -> tuple[str, str]:
    """``(definition text, RIHS01 hash)`` of a recovered channel's type."""
    try:
        text, rihs01 = msgdef(channel.msgtype)
    except MessageTypeError:
        if channel.msgdef and channel.type_hash:
            return channel.msgdef, channel.type_hash
        raise
    return (channel.msgdef or text), rihs01


class _Rebuild:
    """Writes recovered channels and messages into the new bag, counting what it drops."""

    def __init__(self, writer: BagWriter) -> None:
        self.writer = writer
        self.topic_of: dict[int, str] = {}
        self.counts: dict[str, int] = {}
        self.skipped: dict[str, str] = {}
        self.dropped = 0
        self.written = 0
        self.start_ns = 0
        self.end_ns = 0

    def add(self, item: RecoveredChannel | RecoveredMessage) -> None:
        if isinstance(item, RecoveredChannel):
            self._channel(item)
            return
        topic = self.topic_of.get(item.channel_id)
        if topic is None:
            self.dropped += 1
            return
        self.writer.write(topic, item.log_time_ns, item.data)
        self.counts[topic] += 1
        self.written += 1
        if self.written == 1:
            self.start_ns = self.end_ns = item.log_time_ns
        self.start_ns = min(self.start_ns, item.log_time_ns)
        self.end_ns = max(self.end_ns, item.log_time_ns)

    def _channel(self, channel: RecoveredChannel) -> None:
        if channel.topic in self.counts:  # a second channel of a topic: same connection
            self.topic_of[channel.channel_id] = channel.topic
            return
        try:
            definition = _definition(channel)
            qos = parse_qos(channel.offered_qos) if channel.offered_qos else []
        except (MessageTypeError, ValueError, TypeError, KeyError) as exc:
            self.skipped[channel.topic] = f"type {channel.msgtype}: {exc}"
            return
        except Exception as exc:  # rosbags' ReaderError on bad QoS YAML
            self.skipped[channel.topic] = f"offered QoS: {exc}"
            return
        self.writer.add_topic(channel.topic, channel.msgtype, qos, definition=definition)
        self.topic_of[channel.channel_id] = channel.topic
        self.counts[channel.topic] = 0


def _sqlite_items(file: Path, work: Path) -> Iterator[RecoveredChannel | RecoveredMessage]:
    """The topics and committed messages of a ``.db3`` file.

    A copy is read, so that SQLite rolls back the journal of a killed writer (the uncommitted
    tail) without touching the original.
    """
    copy = work / file.name
    for part in file.parent.glob(f"{file.name}*"):  # the file, its -journal / -wal / -shm
        shutil.copy2(part, work / part.name)
    try:
        with contextlib.closing(sqlite3.connect(copy)) as conn:
            defs = {
                row[0]: (row[1], row[2], row[3])
                for row in conn.execute(
                    "SELECT topic_type, encoding, encoded_message_definition, "
                    "type_description_hash FROM message_definitions"
                )
            }
            topics = conn.execute(
                "SELECT id, name, type, offered_qos_profiles, type_description_hash FROM topics"
            ).fetchall()
            for tid, name, msgtype, qos, digest in topics:
                encoding, text, _ = defs.get(msgtype, ("ros2msg", "", ""))
                yield RecoveredChannel(tid, name, msgtype, text, encoding, qos or "", digest)
            for tid, stamp, data in conn.execute(
                "SELECT topic_id, timestamp, data FROM messages ORDER BY id"
            ):
                yield RecoveredMessage(int(tid), int(stamp), bytes(data))
    except sqlite3.Error as exc:
        raise BagError(f"{file}: cannot read the sqlite3 storage: {exc}") from exc


def _ros_distro(bag: Path) -> str | None:
    """The ``ros_distro`` of the bag's metadata.yaml, if it has a readable one."""
    with contextlib.suppress(OSError, yaml.YAMLError, KeyError, TypeError, AttributeError):
        meta = yaml.safe_load((bag / "metadata.yaml").read_text("utf-8"))
        value = meta["rosbag2_bagfile_information"].get("ros_distro")
        return str(value) if value else None
    return None


def reindex_bag(
    path: str | Path, *, backup: bool = True, ros_distro: str | None = None
) -> ReindexReport:
    """Rebuild a bag from what its storage file holds (module docstring).

    Args:
        path: The bag folder (with one ``.mcap`` or ``.db3`` file; ``metadata.yaml`` may be
            missing or wrong).
        backup: Keep the original folder as ``<bag>.orig`` (it must not exist yet).
        ros_distro: ``ros_distro`` of the new metadata (None: the old metadata's, else
            ``$ROS_DISTRO``, else "jazzy", as ``bag_record`` writes it).

    Returns:
        The :class:`ReindexReport`.

    Raises:
        InputError: ``path`` is not a folder with one storage file, or ``<bag>.orig`` exists.
        BagError: The storage file cannot be read at all (not MCAP, not a database).
    """
    bag = Path(path)
    if not bag.is_dir():
        raise InputError("bag", str(bag), "an existing bag folder (a killed recording's folder)")
    file, storage = _storage_file(bag)
    orig = bag.with_name(bag.name + ".orig")
    if backup and orig.exists():
        raise InputError("backup", str(orig), "a path that does not exist yet (move it away)")
    distro = ros_distro or _ros_distro(bag) or os.environ.get("ROS_DISTRO") or "jazzy"
    had_metadata = (bag / "metadata.yaml").is_file()
    work = Path(tempfile.mkdtemp(prefix=f".{bag.name}.reindex-", dir=bag.parent))
    try:
        recovery: list[Recovery] = []
        out = work / "new" / bag.name
        out.parent.mkdir()
        with open_writer(out, storage, ros_distro=distro) as writer:
            rebuild = _Rebuild(writer)
            if storage == "mcap":
                items: Iterator[RecoveredChannel | RecoveredMessage] = recover_messages(
                    file, recovery
                )
            else:
                (work / "db").mkdir()
                items = _sqlite_items(file, work / "db")
            for item in items:
                rebuild.add(item)
        bag.rename(orig if backup else work / "old")
        out.rename(bag)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    scan = recovery[0] if recovery else None
    return ReindexReport(
        path=bag,
        storage=storage,
        backup=orig if backup else None,
        messages=sum(rebuild.counts.values()),
        topics=dict(sorted(rebuild.counts.items())),
        start_ns=rebuild.start_ns,
        end_ns=rebuild.end_ns,
        chunks=scan.chunks if scan else 0,
        chunks_with_crc=scan.chunks_with_crc if scan else 0,
        corrupt_chunks=len(scan.corrupt_chunks) if scan else 0,
        cut_bytes=scan.cut_bytes if scan else 0,
        dropped_messages=rebuild.dropped + (scan.unknown_channel_messages if scan else 0),
        closed=scan.complete if scan else had_metadata,
        skipped_topics=rebuild.skipped,
    )


def format_reindex(report: ReindexReport) -> str:
    """The lines ``polywear bag reindex`` prints.

    Args:
        report: The report.

    Returns:
        Multi-line text (no trailing newline).
    """
    span = (report.end_ns - report.start_ns) / _NS_PER_S if report.messages else 0.0
    lines = [
        (
            f"reindexed {report.path} ({report.storage}): {report.messages} messages recovered"
            f" over {span:.3f} s"
        )
    ]
    if report.storage == "mcap":
        lines.append(
            f"chunks: {report.chunks} whole recovered ({report.chunks_with_crc} with a CRC"
            f" checked), {report.corrupt_chunks} dropped for a bad CRC; cut: {report.cut_bytes}"
            f" bytes of torn tail"
            + (
                " (the file had been closed)"
                if report.closed
                else " (not closed: what the writer still held in memory is lost)"
            )
        )
    for topic, count in report.topics.items():
        lines.append(f"  {topic}: {count}")
    if report.dropped_messages:
        lines.append(f"dropped: {report.dropped_messages} messages of a lost channel or type")
    for topic, why in report.skipped_topics.items():
        lines.append(f"skipped topic {topic}: {why}")
    if report.backup is not None:
        lines.append(f"original kept as {report.backup}")
    return "\n".join(lines)
