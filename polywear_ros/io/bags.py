"""rosbag2 bags (MCAP and sqlite3) through rosbags, with one-line errors and no rclpy.

Reading: :func:`open_bag` (a context manager), :func:`bag_info` and :func:`format_info` (what
``ros2 bag info`` prints), :func:`iter_messages` (raw CDR bytes in receive-time order).
Writing: :func:`open_writer` returns a :class:`BagWriter` that stores every connection with its
message definition (from the project's type store) and offered QoS profiles, and writes
``metadata.yaml`` in rosbag2 format version 9, the version ROS 2 Jazzy's rosbag2 writes and reads.

Every failure of the layers below (a missing path, a folder that is not a bag, a truncated or
corrupt file, an unknown type) is raised as :class:`~polywear_ros.core.errors.BagError` or
:class:`~polywear_ros.core.errors.MessageTypeError` with a message naming the path and the problem;
the original exception is kept as ``__cause__``.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import json
import math
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, NamedTuple

import yaml
from rosbags.interfaces import (
    ConnectionExtRosbag2,
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import Reader, StoragePlugin

from polywear_ros.core.bounds import quote
from polywear_ros.core.errors import BagError, InputError, MessageTypeError, PolywearError
from polywear_ros.io.bag_integrity import verify_mcap, verify_sqlite3
from polywear_ros.io.bag_storage import Rosbag2Writer
from polywear_ros.io.typestore import deserialize, msgdef

if TYPE_CHECKING:
    from collections.abc import Iterable, Iterator, Sequence
    from types import TracebackType

    from rosbags.interfaces import Connection

__all__ = [
    "BAG_VERSION",
    "MESSAGE_CRC_KEY",
    "QOS_ALERTS",
    "QOS_SAMPLES",
    "BagInfo",
    "BagMessage",
    "BagReader",
    "BagWriter",
    "Storage",
    "TopicInfo",
    "bag_info",
    "check_types",
    "compare_bags",
    "format_info",
    "iter_decoded",
    "iter_messages",
    "message_crc",
    "offered_qos",
    "open_bag",
    "open_writer",
    "qos_profile",
]

BAG_VERSION: Literal[9] = 9
"""rosbag2 metadata version written (ROS 2 Jazzy)."""

MESSAGE_CRC_KEY = "polywear_message_crc32"
"""``custom_data`` key of the per-topic message digest (JSON: topic -> ``0x`` + 8 hex digits).

The digest of a topic is the sum, mod 2**32, of the CRC-32 of every message (its log time as
8 little-endian bytes, then its CDR bytes): independent of the reading order, and any change of
one message's bytes or time changes it. A whole read of the topic verifies it (D48)."""

Storage = Literal["mcap", "sqlite3"]
_STORAGES: dict[str, StoragePlugin] = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}
_NS_PER_S = 1_000_000_000
# RMW_DURATION_INFINITE as rosbag2 Jazzy writes it for publishers that set no deadline etc.
_INFINITE = QosTime(sec=9_223_372_036, nsec=854_775_807)


def qos_profile(depth: int = 100, *, reliable: bool = True, transient_local: bool = False) -> Qos:
    """A KEEP_LAST offered QoS profile in the form rosbag2 stores per topic.

    Args:
        depth: History depth (>= 1).
        reliable: RELIABLE if true, else BEST_EFFORT.
        transient_local: TRANSIENT_LOCAL durability if true, else VOLATILE.

    Returns:
        The profile (deadline, lifespan and lease duration infinite, liveliness AUTOMATIC).

    Raises:
        InputError: ``depth`` < 1.
    """
    if depth < 1:
        raise InputError("depth", depth, "an integer >= 1")
    return Qos(
        history=QosHistory.KEEP_LAST,
        depth=int(depth),
        reliability=QosReliability.RELIABLE if reliable else QosReliability.BEST_EFFORT,
        durability=QosDurability.TRANSIENT_LOCAL if transient_local else QosDurability.VOLATILE,
        deadline=_INFINITE,
        lifespan=_INFINITE,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=_INFINITE,
        avoid_ros_namespace_conventions=False,
    )


def _qos_time(ns: int) -> QosTime:
    ns = max(0, int(ns))
    return QosTime(sec=ns // _NS_PER_S, nsec=ns % _NS_PER_S)


def offered_qos(  # noqa: PLR0917 - the QoS policies, in rmw's order
    history: int,
    depth: int,
    reliability: int,
    durability: int,
    deadline_ns: int,
    lifespan_ns: int,
    liveliness: int,
    liveliness_lease_ns: int,
    avoid_ros_namespace_conventions: bool = False,
) -> Qos:
    """A publisher's offered QoS as rosbag2 stores it (``offered_qos_profiles`` in metadata).

    The policies are rmw's enum values (those of ``rclpy.qos`` and of rosbags agree), as
    ``get_publishers_info_by_topic`` reports them; DDS discovery does not carry the history,
    so a remote publisher's is UNKNOWN (3) with depth 0, which rosbag2 records as is.

    Args:
        history: 0 system default, 1 KEEP_LAST, 2 KEEP_ALL, 3 unknown.
        depth: History depth (0 when unknown).
        reliability: 1 RELIABLE, 2 BEST_EFFORT, ...
        durability: 1 TRANSIENT_LOCAL, 2 VOLATILE, ...
        deadline_ns: Deadline, ns (2**63 - 1: infinite).
        lifespan_ns: Lifespan, ns.
        liveliness: 1 AUTOMATIC, 3 MANUAL_BY_TOPIC, ...
        liveliness_lease_ns: Liveliness lease duration, ns.
        avoid_ros_namespace_conventions: The rmw flag.

    Returns:
        The profile.

    Raises:
        InputError: A value that is not one of the enum's.
    """
    try:
        return Qos(
            history=QosHistory(int(history)),
            depth=max(0, int(depth)),
            reliability=QosReliability(int(reliability)),
            durability=QosDurability(int(durability)),
            deadline=_qos_time(deadline_ns),
            lifespan=_qos_time(lifespan_ns),
            liveliness=QosLiveliness(int(liveliness)),
            liveliness_lease_duration=_qos_time(liveliness_lease_ns),
            avoid_ros_namespace_conventions=bool(avoid_ros_namespace_conventions),
        )
    except ValueError as exc:
        raise InputError("offered QoS", str(exc), "rmw QoS policy values") from exc


QOS_SAMPLES = qos_profile(100)
"""Sample and wear blocks: RELIABLE, KEEP_LAST 100, VOLATILE (docs/architecture.md section 5.4)."""
QOS_ALERTS = qos_profile(100, transient_local=True)
"""Alerts: RELIABLE, KEEP_LAST 100, TRANSIENT_LOCAL (docs/architecture.md section 5.4)."""


@dataclass(frozen=True)
class TopicInfo:
    """One topic of a bag.

    Attributes:
        name: Topic name.
        msgtype: Message type name (``pkg/msg/Name``).
        message_count: Number of messages.
        serialization_format: Serialization format (``cdr``).
        offered_qos: Offered QoS profiles recorded with the topic.
    """

    name: str
    msgtype: str
    message_count: int
    serialization_format: str
    offered_qos: tuple[Qos, ...]


@dataclass(frozen=True)
class BagInfo:
    """What a bag holds (the content of ``ros2 bag info``).

    Attributes:
        path: The bag (folder, or a bare ``.mcap``/``.db3`` file).
        storage: Storage identifier, ``mcap`` or ``sqlite3``.
        version: rosbag2 metadata version (None for a bare storage file).
        ros_distro: ROS distribution that wrote the bag, if recorded.
        start_ns: Receive time of the first message, ns since the epoch (0 if empty).
        end_ns: Receive time of the last message, ns since the epoch (0 if empty).
        duration_s: ``end_ns - start_ns``, s.
        message_count: Number of messages.
        size_bytes: Size on disk of the bag's files, bytes.
        compression: Compression mode and format (e.g. ``"file/zstd"``), empty if none.
        topics: Topics sorted by name.
        files: Names of the storage files.
    """

    path: Path
    storage: str
    version: int | None
    ros_distro: str | None
    start_ns: int
    end_ns: int
    duration_s: float
    message_count: int
    size_bytes: int
    compression: str
    topics: tuple[TopicInfo, ...]
    files: tuple[str, ...] = ()


class BagMessage(NamedTuple):
    """One message of a bag: ``(topic, msgtype, log_time_ns, data)``."""

    topic: str
    msgtype: str
    log_time_ns: int
    data: bytes


def _fail(path: Path, problem: str, exc: BaseException | None = None) -> BagError:
    """A one-line BagError naming the path (the cause's text without its newlines)."""
    detail = f": {' '.join(str(exc).split())}" if exc is not None and str(exc) else ""
    if exc is not None and not detail:
        detail = f": {type(exc).__name__}"
    return BagError(f"{path}: {problem}{detail}")


def _storage_of(path: Path) -> str:
    """Storage identifier of an existing bag folder or bare storage file."""
    if path.is_dir():
        meta = path / "metadata.yaml"
        try:
            data = yaml.safe_load(meta.read_text("utf-8"))
            return str(data["rosbag2_bagfile_information"]["storage_identifier"])
        except (OSError, yaml.YAMLError, KeyError, TypeError) as exc:
            raise _fail(path, "cannot read metadata.yaml", exc) from exc
    return {".mcap": "mcap", ".db3": "sqlite3"}.get(path.suffix, path.suffix)


def _version_of(path: Path) -> int | None:
    """rosbag2 metadata version of a bag folder, None for a bare file."""
    if not path.is_dir():
        return None
    data = yaml.safe_load((path / "metadata.yaml").read_text("utf-8"))
    return int(data["rosbag2_bagfile_information"]["version"])


class BagReader:
    """An open rosbag2 bag (use :func:`open_bag`).

    Attributes:
        path: The bag.
    """

    def __init__(self, path: str | Path) -> None:
        """Open a bag.

        Args:
            path: Bag folder (with ``metadata.yaml``) or a bare ``.mcap``/``.db3`` file.

        Raises:
            BagError: The path does not exist, is not a bag, or the bag is corrupt or truncated.
        """
        self.path = Path(path)
        if not self.path.exists():
            raise BagError(f"{self.path}: no such bag (the path does not exist)")
        if self.path.is_dir() and not (self.path / "metadata.yaml").is_file():
            raise BagError(f"{self.path}: not a rosbag2 bag (the folder has no metadata.yaml)")
        try:
            self._reader = Reader(self.path)
            self._reader.open()
        except PolywearError:
            raise
        except Exception as exc:
            raise _fail(
                self.path, "cannot open bag (corrupt, truncated or not a bag)", exc
            ) from exc
        self._verified = False
        try:
            self._check_storage()
        except BaseException:
            self.close()
            raise

    def _check_storage(self) -> None:
        """Raise if metadata.yaml lists messages the reader cannot reach, or the reverse.

        rosbags reads a topic of metadata.yaml from the storage channels with the same topic,
        type, serialization format, offered QoS and type hash; a channel that differs in one
        of them (one bit of its QoS text) is silently skipped. Here every metadata topic's
        count must equal the message count of its matching storage channels, and every storage
        channel with messages must match a metadata topic (a bare storage file has no
        metadata.yaml: its own summary is used as is).
        """
        stores = getattr(self._reader.storage, "storages", None)
        if not stores:
            return
        meta = list(self._reader.connections)
        stored = [c for store in stores for c in store.connections]
        for conn in meta:
            matched = [c for c in stored if _same_connection(conn, c)]
            have = sum(c.msgcount for c in matched)
            if have != conn.msgcount:
                why = "" if matched else _why_unmatched(conn, stored)
                raise BagError(
                    f"{self.path}: topic {conn.topic}: metadata.yaml says {conn.msgcount} "
                    f"messages, the storage has {have} that the reader can read{why}"
                )
        for conn in stored:
            if conn.msgcount and not any(_same_connection(m, conn) for m in meta):
                raise BagError(
                    f"{self.path}: topic {conn.topic}: the storage has {conn.msgcount} messages "
                    f"of type {conn.msgtype} that metadata.yaml does not list (they would not "
                    "be read)"
                )

    def verify_storage(self) -> None:
        """Check the storage files: every MCAP chunk CRC, SQLite's quick_check (once).

        Raises:
            BagError: A chunk whose CRC does not match (file, chunk, byte offset, the stored
                and the computed CRC), a torn MCAP file, or a failed quick_check.
        """
        if self._verified:
            return
        stores = getattr(self._reader.storage, "storages", None) or [self._reader.storage]
        for store in stores:
            file = Path(getattr(store, "path", self.path))
            if file.suffix == ".mcap":
                verify_mcap(file)
            elif file.suffix == ".db3":
                verify_sqlite3(file)
        self._verified = True

    def expected_counts(self) -> dict[str, int]:
        """Messages per topic, as the metadata (or a bare file's summary) lists them."""
        counts: dict[str, int] = {}
        for conn in self._reader.connections:
            counts[conn.topic] = counts.get(conn.topic, 0) + conn.msgcount
        return counts

    def expected_digests(self) -> dict[str, int]:
        """Per-topic message digests stored by the project's writer (:data:`MESSAGE_CRC_KEY`).

        Returns:
            Topic -> digest; empty for a bag written by another tool (no check then).

        Raises:
            BagError: The ``custom_data`` entry is not a JSON object of hex digests.
        """
        custom = getattr(self._reader.storage.metadata, "custom", None) or {}
        text = custom.get(MESSAGE_CRC_KEY) if isinstance(custom, dict) else None
        if text is None:
            return {}
        try:
            data = json.loads(text)
            return {str(k): int(str(v), 16) for k, v in data.items()}
        except (ValueError, TypeError, AttributeError) as exc:
            raise BagError(
                f"{self.path}: custom_data {MESSAGE_CRC_KEY}: {quote(text)} is not a "
                "JSON object of topic -> hex CRC-32 digest"
            ) from exc

    def verify(self) -> dict[str, int]:
        """Read every message and check it against the metadata (what ``bag info`` does).

        Returns:
            Messages read per topic (equal to :meth:`expected_counts`).

        Raises:
            BagError: A bad chunk CRC, a short read of a topic, or a wrong message digest.
        """
        counts: dict[str, int] = dict.fromkeys(self.expected_counts(), 0)
        for message in self.messages():
            counts[message.topic] = counts.get(message.topic, 0) + 1
        return counts

    def __enter__(self) -> BagReader:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc_val: BaseException | None,
        exc_tb: TracebackType | None,
    ) -> None:
        self.close()

    def close(self) -> None:
        """Close the bag (idempotent)."""
        if self._reader.is_open:
            self._reader.close()

    @property
    def topics(self) -> dict[str, str]:
        """Topic name -> message type name, sorted by topic."""
        return {c.topic: c.msgtype for c in sorted(self._reader.connections, key=_topic_key)}

    def info(self) -> BagInfo:
        """Summarise the bag.

        Returns:
            The :class:`BagInfo`.

        Raises:
            BagError: The metadata cannot be read.
        """
        rdr = self._reader
        topics: dict[str, list[Connection]] = {}
        for conn in rdr.connections:
            topics.setdefault(conn.topic, []).append(conn)
        infos = []
        for name in sorted(topics):
            conns = topics[name]
            ext = conns[0].ext
            fmt = ext.serialization_format if isinstance(ext, ConnectionExtRosbag2) else "cdr"
            qos = tuple(
                q
                for c in conns
                if isinstance(c.ext, ConnectionExtRosbag2)
                for q in c.ext.offered_qos_profiles
            )
            infos.append(
                TopicInfo(
                    name=name,
                    msgtype=" | ".join(sorted({c.msgtype for c in conns})),
                    message_count=sum(c.msgcount for c in conns),
                    serialization_format=fmt,
                    offered_qos=qos,
                )
            )
        count = rdr.message_count
        # rosbags reports end_time and duration one ns past the last message.
        start = rdr.start_time if count else 0
        end = rdr.end_time - 1 if count else 0
        mode, fmt = rdr.compression_mode or "", rdr.compression_format or ""
        files = [self.path] if self.path.is_file() else list(self.path.iterdir())
        try:
            version = _version_of(self.path)
        except (OSError, yaml.YAMLError, KeyError, TypeError, ValueError) as exc:
            raise _fail(self.path, "cannot read metadata.yaml", exc) from exc
        return BagInfo(
            path=self.path,
            storage=_storage_of(self.path),
            version=version,
            ros_distro=rdr.ros_distro,
            start_ns=start,
            end_ns=end,
            duration_s=(end - start) / _NS_PER_S,
            message_count=count,
            size_bytes=sum(f.stat().st_size for f in files if f.is_file()),
            compression=f"{mode}/{fmt}" if mode else "",
            topics=tuple(infos),
            files=tuple(sorted(f.name for f in files if f.name != "metadata.yaml")),
        )

    def messages(
        self, topics: Iterable[str] | None = None, start_offset_s: float = 0.0
    ) -> Iterator[BagMessage]:
        """Iterate over the messages in receive-time order.

        Args:
            topics: Topic names to keep; None keeps all. Names not in the bag are ignored as
                long as one matches.
            start_offset_s: Skip messages received before ``start + start_offset_s``, s (>= 0).

        Yields:
            :class:`BagMessage` tuples ``(topic, msgtype, log_time_ns, data)``.

        Raises:
            InputError: The filter matches no topic of the bag, or the offset is not >= 0.
            BagError: The bag turns out corrupt or truncated while reading.
        """
        if not (math.isfinite(start_offset_s) and start_offset_s >= 0):
            raise InputError("start_offset_s", start_offset_s, "a finite number of seconds >= 0")
        conns = list(self._reader.connections)
        if topics is not None:
            wanted = [topics] if isinstance(topics, str) else list(topics)
            conns = [c for c in conns if c.topic in wanted]
            if not conns:
                have = ", ".join(self.topics) or "none"
                raise InputError(
                    f"{self.path}: topics", wanted, f"one of the bag's topics ({have})"
                )
        if not conns:
            return
        self.verify_storage()
        start = None
        if start_offset_s > 0:
            start = self._reader.start_time + round(start_offset_s * _NS_PER_S)
        counts = dict.fromkeys((c.topic for c in conns), 0)
        digests = dict.fromkeys(counts, 0)
        try:
            for conn, stamp, data in self._reader.messages(conns, start=start):
                counts[conn.topic] += 1
                digests[conn.topic] = (digests[conn.topic] + message_crc(stamp, data)) & _MASK32
                yield BagMessage(conn.topic, conn.msgtype, stamp, data)
        except PolywearError:
            raise
        except Exception as exc:
            raise _fail(self.path, "cannot read messages (corrupt or truncated bag)", exc) from exc
        if start is None:
            self._check_read(counts, digests)

    def _check_read(self, counts: dict[str, int], digests: dict[str, int]) -> None:
        """Raise if a whole read of the topics got fewer messages, or other bytes, than listed."""
        expected = self.expected_counts()
        stored = self.expected_digests()
        for topic, count in sorted(counts.items()):
            if count != expected.get(topic, 0):
                raise BagError(
                    f"{self.path}: topic {topic}: read {count} messages, the metadata says "
                    f"{expected.get(topic, 0)} (short read)"
                )
            if topic in stored and digests[topic] != stored[topic]:
                raise BagError(
                    f"{self.path}: topic {topic}: message digest {digests[topic]:#010x} of the "
                    f"{count} messages read, expected {stored[topic]:#010x} "
                    f"(custom_data {MESSAGE_CRC_KEY}): corrupt messages"
                )


def _topic_key(conn: Connection) -> str:
    return conn.topic


_MASK32 = 0xFFFFFFFF


def message_crc(log_time_ns: int, data: bytes | memoryview) -> int:
    """CRC-32 of one message: its log time (8 bytes, little-endian), then its bytes.

    Args:
        log_time_ns: Receive time, ns.
        data: CDR bytes.

    Returns:
        The CRC-32 (zlib's, the MCAP chunk CRC's polynomial).
    """
    return zlib.crc32(data, zlib.crc32(int(log_time_ns).to_bytes(8, "little")))


def _same_connection(meta: Connection, stored: Connection) -> bool:
    """Whether rosbags reads ``meta``'s messages from the storage channel ``stored``."""
    return (
        meta.topic == stored.topic
        and meta.msgtype == stored.msgtype
        and meta.ext == stored.ext
        and (not stored.digest or not meta.digest or meta.digest == stored.digest)
    )


def _why_unmatched(meta: Connection, stored: Sequence[Connection]) -> str:
    """Which field keeps a metadata topic from the storage channels of the same name."""
    same = [c for c in stored if c.topic == meta.topic]
    if not same:
        return " (no storage channel of that topic)"
    other = same[0]
    fields = []
    if other.msgtype != meta.msgtype:
        fields.append(f"type {other.msgtype} against {meta.msgtype}")
    m_ext, s_ext = meta.ext, other.ext
    if isinstance(m_ext, ConnectionExtRosbag2) and isinstance(s_ext, ConnectionExtRosbag2):
        if m_ext.serialization_format != s_ext.serialization_format:
            fields.append("serialization format")
        if m_ext.offered_qos_profiles != s_ext.offered_qos_profiles:
            fields.append("offered QoS profiles")
    if other.digest and meta.digest and other.digest != meta.digest:
        fields.append("type hash")
    return f" (its storage channel differs from metadata.yaml in {', '.join(fields) or 'a field'})"


def open_bag(path: str | Path) -> BagReader:
    """Open a rosbag2 bag for reading (a context manager).

    Args:
        path: Bag folder or bare ``.mcap``/``.db3`` file.

    Returns:
        The open :class:`BagReader`.

    Raises:
        BagError: The path does not exist, is not a bag, or the bag is corrupt or truncated.
    """
    return BagReader(path)


def bag_info(path: str | Path, *, verify: bool = True) -> BagInfo:
    """Summarise a bag; with ``verify``, after reading every message and checking it.

    Args:
        path: Bag folder or bare storage file.
        verify: Read every message (:meth:`BagReader.verify`: chunk CRCs, SQLite's
            quick_check, per-topic counts and message digests against the metadata); False
            reads the metadata only (the storage's counts are compared with it either way).

    Returns:
        The :class:`BagInfo`.

    Raises:
        BagError: As :func:`open_bag`; with ``verify``, a bad chunk CRC, a short read or a
            wrong message digest.
    """
    with open_bag(path) as bag:
        if verify:
            bag.verify()
        return bag.info()


def iter_messages(
    path: str | Path, topics: Iterable[str] | None = None, start_offset_s: float = 0.0
) -> Iterator[BagMessage]:
    """Iterate over a bag's messages in receive-time order (raw CDR bytes).

    Args:
        path: Bag folder or bare storage file.
        topics: Topic names to keep (None: all).
        start_offset_s: Skip the first ``start_offset_s`` seconds of the bag, s (>= 0).

    Yields:
        :class:`BagMessage` tuples ``(topic, msgtype, log_time_ns, data)``.

    Raises:
        BagError: The bag cannot be opened or read.
        InputError: The topic filter matches nothing (the message lists the bag's topics).
    """
    with open_bag(path) as bag:
        yield from bag.messages(topics, start_offset_s)


def compare_bags(expected: str | Path, got: str | Path) -> dict[str, tuple[int, int, bool]]:
    """Compare two bags topic by topic, as a replay-and-record round trip must keep them.

    Args:
        expected: The bag that was replayed.
        got: The bag that was recorded.

    Returns:
        Per topic of ``expected``: (messages in ``expected``, messages of that topic in ``got``,
        whether every message is byte-identical and in the same order). Topics only in ``got``
        are not listed.

    Raises:
        BagError: Either bag cannot be opened or read.
    """
    sent: dict[str, list[bytes]] = {}
    received: dict[str, list[bytes]] = {}
    for message in iter_messages(expected):
        sent.setdefault(message.topic, []).append(bytes(message.data))
    for message in iter_messages(got):
        received.setdefault(message.topic, []).append(bytes(message.data))
    return {
        topic: (len(data), len(received.get(topic, [])), received.get(topic) == data)
        for topic, data in sorted(sent.items())
    }


def _fmt_stamp(ns: int) -> str:
    """``Mon DD YYYY HH:MM:SS.fff (sec.nsec)`` in UTC, as ros2 bag info prints it."""
    when = dt.datetime.fromtimestamp(ns / _NS_PER_S, tz=dt.UTC)
    sec, nsec = divmod(ns, _NS_PER_S)
    return f"{when:%b %d %Y %H:%M:%S}.{nsec // 1_000_000:03d} ({sec}.{nsec:09d})"


def _fmt_size(size: int) -> str:
    """Human-readable size (KiB, MiB, GiB)."""
    value = float(size)
    for unit in ("B", "KiB", "MiB", "GiB"):
        if value < 1024 or unit == "GiB":
            return f"{value:.0f} {unit}" if unit == "B" else f"{value:.1f} {unit}"
        value /= 1024
    return f"{size} B"  # pragma: no cover


def format_info(info: BagInfo) -> str:
    """Format a :class:`BagInfo` like ``ros2 bag info`` does.

    Args:
        info: The summary.

    Returns:
        Multi-line text (no trailing newline).
    """
    lines = [
        f"Files:             {', '.join(info.files) or info.path.name}",
        f"Bag size:          {_fmt_size(info.size_bytes)}",
        f"Storage id:        {info.storage}",
        f"ROS Distro:        {info.ros_distro or 'unknown'}",
        f"Metadata version:  {info.version if info.version is not None else 'n/a'}",
        f"Duration:          {info.duration_s:.9f}s",
    ]
    if info.message_count:
        lines += [f"Start:             {_fmt_stamp(info.start_ns)}"]
        lines += [f"End:               {_fmt_stamp(info.end_ns)}"]
    lines += [f"Messages:          {info.message_count}"]
    if info.compression:
        lines += [f"Compression:       {info.compression}"]
    width = max((len(t.name) for t in info.topics), default=0)
    for i, t in enumerate(info.topics):
        head = "Topic information: " if i == 0 else " " * 19
        lines.append(
            f"{head}Topic: {t.name:<{width}} | Type: {t.msgtype} | Count: {t.message_count} | "
            f"Serialization Format: {t.serialization_format}"
        )
    if not info.topics:
        lines.append("Topic information: ")
    return "\n".join(lines)


class BagWriter:
    """A rosbag2 bag being written (use :func:`open_writer`).

    Connections carry their message definitions (``ros2msg`` text from the type store) and
    offered QoS profiles, so ``ros2 bag play`` and other readers need no type packages.
    Leaving the ``with`` block closes the bag and writes ``metadata.yaml``, also when the block
    raised (what was written is kept); only if closing fails is the bag aborted.

    Attributes:
        path: The bag folder.
        storage: ``mcap`` or ``sqlite3``.
    """

    def __init__(
        self, path: str | Path, storage: Storage = "mcap", *, ros_distro: str | None = None
    ) -> None:
        """Create a new bag.

        Args:
            path: Bag folder to create (must not exist; its parent is created if needed).
            storage: ``mcap`` (default) or ``sqlite3``.
            ros_distro: The ``ros_distro`` of the metadata (None: rosbags' own "rosbags", what
                a bag written without ROS says).

        Raises:
            InputError: Unknown storage.
            BagError: The path exists or cannot be created.
        """
        self.path = Path(path)
        if storage not in _STORAGES:
            raise InputError("storage", storage, "'mcap' or 'sqlite3'")
        self.storage = storage
        if self.path.exists():
            raise BagError(f"{self.path}: cannot write bag (the path exists already)")
        try:
            self._writer = Rosbag2Writer(
                self.path, version=BAG_VERSION, storage_plugin=_STORAGES[storage]
            )
            self._writer.open()
        except Exception as exc:
            raise _fail(self.path, "cannot create bag", exc) from exc
        self._conns: dict[str, Connection] = {}
        self._digests: dict[str, int] = {}
        self._closed = False
        self._ros_distro = ros_distro

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc_val: BaseException | None,
        exc_tb: TracebackType | None,
    ) -> None:
        self.close()

    def add_topic(
        self,
        topic: str,
        msgtype: str,
        qos: Sequence[Qos] | Qos = QOS_SAMPLES,
        *,
        definition: tuple[str, str] | None = None,
    ) -> None:
        """Add a connection for a topic, with the type's definition stored in the bag.

        Args:
            topic: Topic name (absolute, e.g. ``/polywear/axlebox/measured``).
            msgtype: Type name known to the type store (``pkg/msg/Name``).
            qos: Offered QoS profile(s) recorded for the topic.
            definition: ``(message definition text, RIHS01 hash)`` to store instead of the
                type store's (a recovered bag keeps the definition it was recorded with).

        Raises:
            MessageTypeError: The type is unknown (and no ``definition`` is given).
            BagError: The topic was added already or the bag is closed.
        """
        if self._closed:
            raise BagError(f"{self.path}: cannot add topic {topic!r} (bag closed)")
        if topic in self._conns:
            raise BagError(f"{self.path}: topic {topic!r} added twice")
        text, rihs01 = definition if definition is not None else msgdef(msgtype)
        profiles = [qos] if isinstance(qos, Qos) else list(qos)
        try:
            self._conns[topic] = self._writer.add_connection(
                topic, msgtype, msgdef=text, rihs01=rihs01, offered_qos_profiles=profiles
            )
        except Exception as exc:
            raise _fail(self.path, f"cannot add topic {topic!r}", exc) from exc

    def write(self, topic: str, log_time_ns: int, data: bytes | memoryview) -> None:
        """Write one serialized message.

        Args:
            topic: A topic added with :meth:`add_topic`.
            log_time_ns: Receive time, ns since the epoch (>= 0).
            data: CDR bytes of the message.

        Raises:
            BagError: Unknown topic, closed bag or a storage failure.
            InputError: Negative time.
        """
        conn = self._conns.get(topic)
        if conn is None:
            have = ", ".join(self._conns) or "none"
            raise BagError(f"{self.path}: topic {topic!r} was not added (added: {have})")
        if self._closed:
            raise BagError(f"{self.path}: cannot write to {topic!r} (bag closed)")
        if log_time_ns < 0:
            raise InputError("log_time_ns", log_time_ns, "ns since the epoch >= 0")
        try:
            self._writer.write(conn, int(log_time_ns), data)
        except Exception as exc:
            raise _fail(self.path, f"cannot write a message on {topic!r}", exc) from exc
        crc = message_crc(log_time_ns, data)
        self._digests[topic] = (self._digests.get(topic, 0) + crc) & _MASK32

    def flush(self) -> None:
        """Put every message written so far on disk (a whole MCAP chunk / a sqlite3 commit).

        A recorder killed afterwards leaves these messages recoverable by
        :func:`polywear_ros.io.bag_reindex.reindex_bag`.

        Raises:
            BagError: The bag is closed or the storage fails.
        """
        if self._closed:
            raise BagError(f"{self.path}: cannot flush (bag closed)")
        try:
            self._writer.flush()
        except Exception as exc:
            raise _fail(self.path, "cannot flush the bag", exc) from exc

    def close(self) -> None:
        """Finish the bag and write ``metadata.yaml`` (idempotent).

        Raises:
            BagError: Closing failed (the bag is then aborted, without metadata).
        """
        if self._closed:
            return
        self._closed = True
        digests = {t: f"{self._digests.get(t, 0):#010x}" for t in self._conns}
        try:
            self._writer.set_custom_data(MESSAGE_CRC_KEY, json.dumps(digests, sort_keys=True))
            self._writer.close()
        except Exception as exc:
            with contextlib.suppress(Exception):
                self._writer.abort()
            raise _fail(self.path, "cannot finish bag", exc) from exc
        try:
            _normalise_metadata(self.path / "metadata.yaml", self._ros_distro)
        except (OSError, yaml.YAMLError) as exc:
            raise _fail(self.path, "cannot rewrite metadata.yaml", exc) from exc


def _normalise_metadata(meta: Path, ros_distro: str | None = None) -> None:
    """Rewrite rosbags' metadata.yaml in the form rosbag2 (yaml-cpp) reads without surprises.

    rosbags writes ``custom_data: null`` (rosbag2 decodes ``custom_data`` as a string map) and
    folds long scalars such as ``type_description_hash`` onto a second line; the rewrite keeps
    every value and writes ``custom_data: {}`` and one scalar per line; ``ros_distro`` replaces
    rosbags' placeholder when given.
    """
    data = yaml.safe_load(meta.read_text("utf-8"))
    info = data["rosbag2_bagfile_information"]
    if ros_distro:
        info["ros_distro"] = ros_distro
    if info.get("custom_data") is None:
        info["custom_data"] = {}
    tmp = meta.with_suffix(".yaml.tmp")
    tmp.write_text(yaml.safe_dump(data, sort_keys=False, width=2**16), "utf-8")
    tmp.replace(meta)


def open_writer(
    path: str | Path, storage: Storage = "mcap", *, ros_distro: str | None = None
) -> BagWriter:
    """Create a new rosbag2 bag (version 9 metadata) for writing (a context manager).

    Args:
        path: Bag folder to create (must not exist).
        storage: ``mcap`` (default) or ``sqlite3``.
        ros_distro: The metadata's ``ros_distro`` (None: rosbags' "rosbags").

    Returns:
        The :class:`BagWriter`.

    Raises:
        InputError: Unknown storage.
        BagError: The path exists or cannot be created.
    """
    return BagWriter(path, storage, ros_distro=ros_distro)


def _ensure_known(msgtype: str) -> None:
    """Raise MessageTypeError when ``msgtype`` is not in the type store."""
    msgdef(msgtype)


def check_types(path: str | Path, topics: Iterable[str] | None = None) -> dict[str, str]:
    """Check that every (selected) topic of a bag has a type the project can deserialize.

    Args:
        path: The bag.
        topics: Topics to check (None: all).

    Returns:
        Topic -> type name of the checked topics.

    Raises:
        MessageTypeError: A topic's type is unknown to the type store (names topic and type).
        BagError: The bag cannot be opened.
    """
    with open_bag(path) as bag:
        wanted = None if topics is None else set(topics)
        found = {t: m for t, m in bag.topics.items() if wanted is None or t in wanted}
    for topic, msgtype in found.items():
        try:
            _ensure_known(msgtype)
        except MessageTypeError as exc:
            raise MessageTypeError(f"{path}: topic {topic!r}: {exc}") from exc
    return found


def iter_decoded(
    path: str | Path, topics: Iterable[str] | None = None, start_offset_s: float = 0.0
) -> Iterator[tuple[str, int, Any]]:
    """Iterate over a bag's messages deserialized to rosbags message objects.

    The types are checked before the first message is read.

    Args:
        path: The bag.
        topics: Topics to keep (None: all).
        start_offset_s: Skip the first ``start_offset_s`` seconds of the bag, s (>= 0).

    Yields:
        ``(topic, log_time_ns, message)``.

    Raises:
        MessageTypeError: A selected topic's type is unknown to the type store.
        BagError: The bag cannot be read or a message does not deserialize.
        InputError: The topic filter matches nothing.
    """
    check_types(path, topics)
    for topic, msgtype, stamp, data in iter_messages(path, topics, start_offset_s):
        try:
            yield topic, stamp, deserialize(data, msgtype)
        except BagError as exc:
            raise BagError(f"{path}: topic {topic!r} at {stamp} ns: {exc}") from exc
