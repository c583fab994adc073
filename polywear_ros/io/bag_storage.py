"""Storage writers of the project's bags: MCAP chunks with CRCs, sqlite3 with periodic commits.

rosbags' own MCAP writer stores 0 (no CRC) in every chunk's ``uncompressed_crc`` and keeps the
open chunk (up to 1 MiB) and the file's write buffer in memory; its sqlite3 writer commits only
at close. A killed recorder therefore left an MCAP file of whole chunks plus a torn tail (and
nothing readable without the summary), and a sqlite3 file with no message at all.

- :class:`CrcMcapWriter` writes each chunk through rosbags, then fills in the chunk's CRC-32
  (of the uncompressed records, MCAP specification "Chunk": ``uncompressed_crc``), flushes and
  fsyncs the file: every chunk closed before a kill is whole on disk, with its CRC.
- :class:`CommittingSqlite3Writer` commits every ``COMMIT_BYTES`` of message data (and on
  :meth:`flush`): a kill loses at most the uncommitted tail.
- :class:`Rosbag2Writer` is rosbags' :class:`~rosbags.rosbag2.Writer` with these two storages.

Both writers have :meth:`flush` (close the open chunk / commit), which the recorder calls
periodically so that what a kill can lose is bounded in time as well.
"""

from __future__ import annotations

import os
import zlib
from typing import TYPE_CHECKING, BinaryIO, ClassVar

from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.storage_mcap import McapWriter
from rosbags.rosbag2.storage_sqlite3 import Sqlite3Writer

if TYPE_CHECKING:
    from collections.abc import Mapping
    from pathlib import Path

    from rosbags.interfaces import Connection
    from rosbags.rosbag2.enums import CompressionMode

__all__ = [
    "CHUNK_CRC_OFFSET",
    "COMMIT_BYTES",
    "CommittingSqlite3Writer",
    "CrcMcapWriter",
    "Rosbag2Writer",
    "fill_section_crcs",
]

#: Bytes from the start of a Chunk record to its ``uncompressed_crc`` field: opcode (1), record
#: length (8), message_start_time, message_end_time, uncompressed_size (3 x 8).
CHUNK_CRC_OFFSET = 1 + 8 + 24
#: Message bytes between two commits of the sqlite3 writer (the MCAP writer's chunk size).
COMMIT_BYTES = 2**20
#: Footer record (opcode, length, summary_start, summary_offset_start, summary_crc) + magic.
_FOOTER_BYTES = 1 + 8 + 8 + 8 + 4 + 8
#: DataEnd record: opcode, length, data_section_crc.
_DATA_END_BYTES = 1 + 8 + 4


class CrcMcapWriter(McapWriter):
    """rosbags' MCAP writer with a CRC-32 in every chunk and each chunk fsynced when closed."""

    def close_chunk(self) -> None:
        """Write the open chunk (rosbags), then its CRC; flush and fsync the file."""
        crc = zlib.crc32(self.chunk.bio.getbuffer())
        start = self.bio.tell()
        super().close_chunk()
        end = self.bio.tell()
        self.bio.seek(start + CHUNK_CRC_OFFSET)
        self.bio.write(crc.to_bytes(4, "little"))
        self.bio.seek(end)
        self.bio.flush()
        os.fsync(self.bio.fileno())

    def flush(self) -> None:
        """Close the open chunk if it holds a message (a no-op otherwise)."""
        if self.chunk.msgs:
            self.close_chunk()

    def close(self, version: int, metadata: str) -> None:
        """Finish the file (rosbags), then fill in the data section and summary CRCs."""
        super().close(version, metadata)
        fill_section_crcs(self.path)


def fill_section_crcs(file: Path) -> None:
    """Write the data section CRC (DataEnd) and the summary CRC (Footer) of a closed MCAP file.

    MCAP specification: ``data_section_crc`` is the CRC-32 of every byte from the file's start
    to the DataEnd record; ``summary_crc`` of every byte from the summary's start through the
    footer's ``summary_offset_start`` field. rosbags writes 0 (absent) for both.

    Args:
        file: A closed MCAP file written by rosbags (DataEnd just before the summary).

    Raises:
        ValueError: The file does not end with the layout rosbags writes.
    """
    with file.open("r+b") as stream:
        size = stream.seek(0, os.SEEK_END)
        stream.seek(size - _FOOTER_BYTES)
        footer = stream.read(_FOOTER_BYTES)
        if footer[:9] != b"\x02\x14" + bytes(7):
            raise ValueError(f"{file}: no MCAP footer")
        summary_start = int.from_bytes(footer[9:17], "little")
        data_end = summary_start - _DATA_END_BYTES
        stream.seek(data_end)
        if stream.read(9) != b"\x0f\x04" + bytes(7):
            raise ValueError(f"{file}: no DataEnd record before the summary")
        data_crc = _crc_of(stream, 0, data_end)
        stream.seek(data_end + 9)
        stream.write(data_crc.to_bytes(4, "little"))
        crc_at = size - _FOOTER_BYTES + 1 + 8 + 16  # the footer's summary_crc field
        summary_crc = _crc_of(stream, summary_start, crc_at)
        stream.seek(crc_at)
        stream.write(summary_crc.to_bytes(4, "little"))
        stream.flush()
        os.fsync(stream.fileno())


def _crc_of(stream: BinaryIO, start: int, end: int) -> int:
    """CRC-32 of ``stream``'s bytes ``[start, end)``, read in 1 MiB pieces."""
    stream.seek(start)
    crc, left = 0, end - start
    while left > 0:
        piece = stream.read(min(left, 2**20))
        if not piece:
            break
        crc = zlib.crc32(piece, crc)
        left -= len(piece)
    return crc


class CommittingSqlite3Writer(Sqlite3Writer):
    """rosbags' sqlite3 writer committing every :data:`COMMIT_BYTES` of message data."""

    def __init__(self, path: Path, compression: CompressionMode) -> None:
        """Create the database (rosbags); nothing pending yet."""
        super().__init__(path, compression)
        self._pending = 0

    def write(self, connection: Connection, timestamp: int, data: bytes | memoryview) -> None:
        """Insert one message; commit when :data:`COMMIT_BYTES` have accumulated."""
        super().write(connection, timestamp, data)
        self._pending += len(data)
        if self._pending >= COMMIT_BYTES:
            self.flush()

    def flush(self) -> None:
        """Commit the inserted messages."""
        self.conn.commit()
        self._pending = 0


class Rosbag2Writer(Writer):
    """rosbags' rosbag2 writer with :class:`CrcMcapWriter` and :class:`CommittingSqlite3Writer`."""

    STORAGE_PLUGINS: ClassVar[Mapping[StoragePlugin, type]] = {  # type: ignore[misc]
        StoragePlugin.SQLITE3: CommittingSqlite3Writer,
        StoragePlugin.MCAP: CrcMcapWriter,
    }

    def flush(self) -> None:
        """Put what was written so far on disk (close the MCAP chunk / commit sqlite3)."""
        storage = self.storage
        if isinstance(storage, (CrcMcapWriter, CommittingSqlite3Writer)):
            storage.flush()
