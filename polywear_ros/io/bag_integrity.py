"""Integrity of stored bags: MCAP chunk CRCs, sqlite3 checks, and recovery of a killed recording.

- :class:`McapScanner` walks an MCAP file record by record from its start (the data section,
  without the summary), checks every chunk's CRC-32 (MCAP specification, "Chunk":
  ``uncompressed_crc`` over the uncompressed records; 0 means "no CRC"), and stops at the first
  record that does not fit in the file (the torn tail of a killed writer).
- :func:`verify_mcap` raises a one-line :class:`~polywear_ros.core.errors.BagError` naming the
  file, the chunk, its byte offset, the stored and the computed CRC on the first bad chunk.
- :func:`verify_sqlite3` runs SQLite's ``PRAGMA quick_check`` (the structure of the database
  file); the message bytes themselves are covered by the per-topic CRC-32 that the project's
  writer stores in ``custom_data`` (see :mod:`polywear_ros.io.bags`).
- :func:`recover_messages` yields what can be read of a bag's storage file: the schemas and
  channels in whole chunks, and the messages of every whole chunk with a valid (or absent) CRC,
  in file order; :class:`Recovery` counts what was recovered and what was cut.
"""

from __future__ import annotations

import contextlib
import sqlite3
import struct
import zlib
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, BinaryIO

from rosbags.rosbag2.storage_mcap import DECOMPRESSORS

from polywear_ros.core.errors import BagError

if TYPE_CHECKING:
    from collections.abc import Iterator
    from pathlib import Path

__all__ = [
    "MCAP_MAGIC",
    "McapScanner",
    "RecoveredChannel",
    "RecoveredMessage",
    "Recovery",
    "recover_messages",
    "verify_mcap",
    "verify_sqlite3",
]

MCAP_MAGIC = b"\x89MCAP0\r\n"
_OP_FOOTER, _OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK, _OP_DATA_END = 2, 3, 4, 5, 6, 15
_U16, _U32, _U64 = struct.Struct("<H"), struct.Struct("<I"), struct.Struct("<Q")
_CHUNK_HEAD = struct.Struct("<QQQI")  # message start/end time, uncompressed size, crc
_MESSAGE_HEAD = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
#: Footer record (opcode, length, summary_start, summary_offset_start, summary_crc) + magic.
_FOOTER_BYTES = 1 + 8 + 8 + 8 + 4 + 8
#: Largest record the scanner reads into memory, bytes (a corrupt length field is a tear).
_MAX_RECORD = 2**32


@dataclass(frozen=True)
class RecoveredChannel:
    """A channel of a recovered MCAP file (or a topic of a sqlite3 file).

    Attributes:
        channel_id: The storage's id of the channel.
        topic: Topic name.
        msgtype: Message type name (the schema's name).
        msgdef: Message definition text (the schema's data), empty if the schema was lost.
        encoding: Schema encoding (``ros2msg`` or ``ros2idl``).
        offered_qos: The channel's ``offered_qos_profiles`` text (YAML), empty if none.
        type_hash: ``RIHS01_...`` hash if the storage has one, else empty.
    """

    channel_id: int
    topic: str
    msgtype: str
    msgdef: str
    encoding: str
    offered_qos: str
    type_hash: str = ""


@dataclass(frozen=True)
class RecoveredMessage:
    """One recovered message: its channel id, log time (ns) and CDR bytes."""

    channel_id: int
    log_time_ns: int
    data: bytes


@dataclass
class Recovery:
    """What :func:`recover_messages` found (filled while it is iterated).

    Attributes:
        file: The storage file.
        size_bytes: Its size, bytes.
        chunks: Whole chunks with a valid or absent CRC (their messages are recovered).
        chunks_with_crc: Of these, the chunks that carry a CRC.
        corrupt_chunks: ``(index, byte offset, stored CRC, computed CRC)`` of each whole chunk
            whose CRC does not match (its records are dropped).
        messages: Messages recovered.
        unknown_channel_messages: Messages dropped because their channel record was lost.
        malformed_records: Records of whole, valid chunks that did not parse (dropped).
        read_bytes: Bytes of whole records from the file's start (the rest is cut).
        cut_bytes: Bytes after the last whole record (the torn tail), 0 for a whole file.
        complete: True if the file ended with its DataEnd record (it was closed).
        data_section_crc_ok: False if the DataEnd record's CRC does not match.
        tail: What stopped the scan ("" for a closed file).
    """

    file: Path
    size_bytes: int = 0
    chunks: int = 0
    chunks_with_crc: int = 0
    corrupt_chunks: list[tuple[int, int, int, int]] = field(default_factory=list)
    messages: int = 0
    unknown_channel_messages: int = 0
    malformed_records: int = 0
    read_bytes: int = 0
    cut_bytes: int = 0
    complete: bool = False
    data_section_crc_ok: bool = True
    tail: str = ""


class McapScanner:
    """Record-by-record walk of an MCAP file's data section (see the module docstring).

    Attributes:
        file: The MCAP file.
        recovery: The counts of the walk, filled by :meth:`records`.
    """

    def __init__(self, file: Path) -> None:
        """Prepare a walk of ``file`` (nothing is read yet)."""
        self.file = file
        self.recovery = Recovery(file=file)

    def records(self, *, strict: bool) -> Iterator[tuple[int, bytes, int]]:
        """Yield ``(opcode, content, chunk index)`` of every record, chunk contents unpacked.

        The records inside a chunk are yielded with that chunk's index (-1 outside chunks);
        chunks themselves are not yielded.

        Args:
            strict: Raise on a bad chunk CRC or a torn file (reading); otherwise record them
                in :attr:`recovery` and go on (a bad chunk) or stop (a tear).

        Yields:
            ``(opcode, record content, chunk index)``.

        Raises:
            BagError: ``strict`` and a chunk's CRC does not match, or the file is torn; or the
                file cannot be read or is not MCAP.
        """
        rec = self.recovery
        try:
            with self.file.open("rb") as stream:
                rec.size_bytes = self.file.stat().st_size
                if stream.read(8) != MCAP_MAGIC:
                    raise BagError(f"{self.file}: not an MCAP file (no MCAP magic at byte 0)")
                yield from self._walk(stream, strict=strict)
        except OSError as exc:
            raise BagError(f"{self.file}: cannot read: {exc.strerror or exc}") from exc

    def _tear(self, offset: int, why: str, *, strict: bool) -> None:
        rec = self.recovery
        rec.read_bytes = offset
        rec.cut_bytes = rec.size_bytes - offset
        rec.tail = f"{why} at byte {offset}"
        if strict:
            raise BagError(
                f"{self.file}: torn MCAP file: {why} at byte {offset} of {rec.size_bytes}"
            )

    def _walk(self, stream: BinaryIO, *, strict: bool) -> Iterator[tuple[int, bytes, int]]:
        rec = self.recovery
        chunk_index = 0
        crc = zlib.crc32(MCAP_MAGIC)  # of the data section so far (DataEnd's CRC)
        while True:
            offset = stream.tell()
            head = stream.read(9)
            if len(head) < 9:
                self._tear(offset, "the file ends before its DataEnd record", strict=strict)
                return
            opcode, length = head[0], _U64.unpack_from(head, 1)[0]
            if opcode == 0 or length > min(_MAX_RECORD, rec.size_bytes - offset - 9):
                why = f"a record (opcode {opcode:#04x}, {length} bytes) past the end of the file"
                self._tear(offset, why, strict=strict)
                return
            content = stream.read(length)
            if opcode in {_OP_DATA_END, _OP_FOOTER}:
                rec.read_bytes = offset + 9 + length
                rec.complete = True
                stored = _U32.unpack_from(content, 0)[0] if opcode == _OP_DATA_END else 0
                if stored and stored != crc:
                    rec.data_section_crc_ok = False
                    if strict:
                        raise BagError(
                            f"{self.file}: data section (bytes 0-{offset}): CRC-32 {crc:#010x},"
                            f" expected {stored:#010x} from its DataEnd record (corrupt bag)"
                        )
                return
            crc = zlib.crc32(content, zlib.crc32(head, crc))
            if opcode != _OP_CHUNK:
                rec.read_bytes = offset + 9 + length
                yield opcode, content, -1
                continue
            records = self._chunk_records(content, chunk_index, offset, strict=strict)
            chunk_index += 1
            rec.read_bytes = offset + 9 + length
            if records is not None:
                yield from ((op, body, chunk_index - 1) for op, body in records)

    def _chunk_records(
        self, content: bytes, index: int, offset: int, *, strict: bool
    ) -> list[tuple[int, bytes]] | None:
        """The records of one chunk, or None (recorded in :attr:`recovery`) if it is bad."""
        rec = self.recovery
        try:
            _, _, size, stored = _CHUNK_HEAD.unpack_from(content, 0)
            pos = _CHUNK_HEAD.size
            (name_len,) = _U32.unpack_from(content, pos)
            compression = content[pos + 4 : pos + 4 + name_len].decode()
            pos += 4 + name_len
            (data_len,) = _U64.unpack_from(content, pos)
            packed = content[pos + 8 : pos + 8 + data_len]
            raw = DECOMPRESSORS[compression](packed, size)
        except Exception as exc:  # any decoder's error (zstd, lz4, a bad length) is a bad chunk
            raw, stored, size = b"", -1, -1
            problem = f"unreadable chunk header or data ({type(exc).__name__})"
        else:
            problem = "" if len(raw) == size else f"{len(raw)} bytes, expected {size}"
        computed = zlib.crc32(raw)
        if not problem and stored and computed != stored:
            problem = f"CRC-32 {computed:#010x} of its {size} bytes, expected {stored:#010x}"
        if problem:
            rec.corrupt_chunks.append((index, offset, max(stored, 0), computed))
            if strict:
                raise BagError(
                    f"{self.file}: chunk {index} at byte {offset}: {problem} (corrupt bag)"
                )
            return None
        rec.chunks += 1
        rec.chunks_with_crc += bool(stored)
        records = []
        pos = 0
        while pos + 9 <= len(raw):
            opcode, length = raw[pos], _U64.unpack_from(raw, pos + 1)[0]
            records.append((opcode, raw[pos + 9 : pos + 9 + length]))
            pos += 9 + length
        return records


def verify_mcap(file: Path) -> Recovery:
    """Check every chunk CRC of an MCAP file and that the file is whole.

    Args:
        file: The ``.mcap`` file.

    Returns:
        The counts (chunks, chunks with a CRC).

    Raises:
        BagError: The first chunk whose CRC does not match (file, chunk index, byte offset,
            stored and computed CRC), a torn file, or a file that is not MCAP.
    """
    scanner = McapScanner(file)
    for _ in scanner.records(strict=True):
        pass
    _verify_summary(file)
    return scanner.recovery


def _verify_summary(file: Path) -> None:
    """Check the footer's ``summary_crc`` (when not 0) against the summary's bytes."""
    with file.open("rb") as stream:
        size = stream.seek(0, 2)
        if size < 8 + _FOOTER_BYTES:
            return
        stream.seek(size - _FOOTER_BYTES)
        footer = stream.read(_FOOTER_BYTES)
        if footer[0] != _OP_FOOTER or footer[-8:] != MCAP_MAGIC:
            raise BagError(f"{file}: torn MCAP file: no footer in its last {_FOOTER_BYTES} bytes")
        summary_start = _U64.unpack_from(footer, 9)[0]
        stored = _U32.unpack_from(footer, 25)[0]
        crc_at = size - _FOOTER_BYTES + 25
        if not stored or not 0 < summary_start <= crc_at:
            return
        stream.seek(summary_start)
        crc = 0
        left = crc_at - summary_start
        while left > 0:
            piece = stream.read(min(left, 2**20))
            if not piece:
                break
            crc = zlib.crc32(piece, crc)
            left -= len(piece)
    if crc != stored:
        raise BagError(
            f"{file}: summary (bytes {summary_start}-{crc_at}): CRC-32 {crc:#010x}, expected "
            f"{stored:#010x} from its footer (corrupt bag)"
        )


def verify_sqlite3(file: Path) -> None:
    """Run SQLite's ``PRAGMA quick_check`` on a ``.db3`` file (read-only).

    Args:
        file: The ``.db3`` file.

    Raises:
        BagError: The check reports a problem, or the file is not a database.
    """
    try:
        with contextlib.closing(sqlite3.connect(f"file:{file}?mode=ro", uri=True)) as conn:
            rows = conn.execute("PRAGMA quick_check").fetchall()
    except sqlite3.Error as exc:
        raise BagError(f"{file}: SQLite quick_check failed: {exc}") from exc
    if rows != [("ok",)]:
        text = "; ".join(str(r[0]) for r in rows[:3])
        raise BagError(f"{file}: SQLite quick_check: {text} (corrupt bag)")


def _string(content: bytes, pos: int) -> tuple[str, int]:
    (n,) = _U32.unpack_from(content, pos)
    return content[pos + 4 : pos + 4 + n].decode(), pos + 4 + n


def _channel_metadata(content: bytes, pos: int) -> dict[str, str]:
    (n,) = _U32.unpack_from(content, pos)
    end, pos, out = pos + 4 + n, pos + 4, {}
    while pos < end:
        key, pos = _string(content, pos)
        value, pos = _string(content, pos)
        out[key] = value
    return out


def recover_messages(
    file: Path, recovery_out: list[Recovery] | None = None
) -> Iterator[RecoveredChannel | RecoveredMessage]:
    """Yield the channels and messages that can be read from an MCAP file, in file order.

    A channel is yielded before its first message. Records of a chunk with a bad CRC, a
    message of a channel whose record was lost, and everything after the first torn record
    are not yielded; they are counted in the :class:`Recovery` appended to ``recovery_out``.

    Args:
        file: The ``.mcap`` file (closed, or torn by a killed writer).
        recovery_out: A list the :class:`Recovery` of the walk is appended to (filled as the
            iteration goes on; final when it ends).

    Yields:
        :class:`RecoveredChannel` and :class:`RecoveredMessage`.

    Raises:
        BagError: The file cannot be read or is not MCAP.
    """
    scanner = McapScanner(file)
    if recovery_out is not None:
        recovery_out.append(scanner.recovery)
    schemas: dict[int, tuple[str, str, str]] = {}
    channels: set[int] = set()
    for opcode, content, _ in scanner.records(strict=False):
        try:
            if opcode == _OP_SCHEMA:
                (sid,) = _U16.unpack_from(content, 0)
                name, pos = _string(content, 2)
                encoding, pos = _string(content, pos)
                (n,) = _U32.unpack_from(content, pos)
                schemas[sid] = (name, encoding, content[pos + 4 : pos + 4 + n].decode())
            elif opcode == _OP_CHANNEL:
                cid, sid = struct.unpack_from("<HH", content, 0)
                topic, pos = _string(content, 4)
                _, pos = _string(content, pos)
                meta = _channel_metadata(content, pos)
                if cid in channels or sid not in schemas:
                    continue
                name, encoding, text = schemas[sid]
                channels.add(cid)
                yield RecoveredChannel(
                    cid,
                    topic,
                    name,
                    text,
                    encoding,
                    meta.get("offered_qos_profiles", ""),
                    meta.get("topic_type_hash", ""),
                )
            elif opcode == _OP_MESSAGE:
                cid, _, log_time, _ = _MESSAGE_HEAD.unpack_from(content, 0)
                if cid not in channels:
                    scanner.recovery.unknown_channel_messages += 1
                    continue
                scanner.recovery.messages += 1
                yield RecoveredMessage(cid, log_time, content[_MESSAGE_HEAD.size :])
        except (struct.error, UnicodeDecodeError):
            # a malformed record inside a whole chunk with a valid CRC: skipped, counted
            scanner.recovery.malformed_records += 1
