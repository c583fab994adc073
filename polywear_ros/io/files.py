"""Small file helpers with explicit modes and clean failure (docs/decisions.md D42).

Every file the monitoring writes is created with :data:`FILE_MODE` (0640) whatever the process
umask: ``os.open`` with the mode, then ``os.fchmod`` (the umask can only remove bits from the
``os.open`` mode, and a umask of 000 would otherwise leave it as given; ``fchmod`` makes the
result exact). A write that fails half way (a full disk: ENOSPC, or EFBIG past RLIMIT_FSIZE)
is undone (the file is cut back to its size before the write), and a failed atomic replace
removes its temporary file.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

__all__ = [
    "FILE_MODE",
    "append_exact",
    "open_append",
    "remove_quietly",
    "replace_atomically",
]

FILE_MODE = 0o640
"""Mode of every file created: owner read/write, group read, others nothing."""


def open_append(path: str | Path, mode: int = FILE_MODE) -> int:
    """Open a file for appending, created with ``mode`` whatever the umask.

    Args:
        path: The file (its folder must exist).
        mode: Permission bits of a new file (an existing file keeps its own).

    Returns:
        The file descriptor (``O_WRONLY | O_APPEND``; the caller closes it).

    Raises:
        OSError: The file cannot be opened or created.
    """
    p = Path(path)
    created = not p.exists()
    fd = os.open(p, os.O_WRONLY | os.O_APPEND | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), mode)
    if created:
        try:
            os.fchmod(fd, mode)
        except OSError:
            os.close(fd)
            raise
    return fd


def append_exact(fd: int, data: bytes, *, sync: bool = True) -> None:
    """Append all of ``data`` or nothing: a failed write is cut back off the file.

    Args:
        fd: A descriptor from :func:`open_append`.
        data: The bytes.
        sync: ``fsync`` before returning.

    Raises:
        OSError: The write or the fsync failed (ENOSPC, EFBIG, EIO...); the file was truncated
            back to its size before the call where possible.
    """
    size = os.fstat(fd).st_size
    view = memoryview(data)
    try:
        while view:
            n = os.write(fd, view)
            view = view[n:]
        if sync:
            os.fsync(fd)
    except OSError:
        with contextlib.suppress(OSError):
            os.ftruncate(fd, size)  # frees what was written: no partial line is left
        raise


def remove_quietly(path: str | Path) -> None:
    """Delete a file if it is there (a temporary file after a failure).

    Args:
        path: The file.
    """
    with contextlib.suppress(OSError):
        Path(path).unlink()


def replace_atomically(
    path: str | Path, write: Callable[[BinaryIO], object], mode: int = FILE_MODE
) -> None:
    """Write a file through a temporary file beside it, then rename it over the target.

    The temporary file is ``<name>.<pid>.tmp`` in the target's folder, created with ``mode``
    whatever the umask; on any failure it is removed and the target is unchanged.

    Args:
        path: The target file.
        write: Called with the open binary file; writes the content.
        mode: Permission bits of the result.

    Raises:
        OSError: The file could not be written or renamed (no temporary file is left).
    """
    target = Path(path)
    tmp = target.with_name(f"{target.name}.{os.getpid()}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | getattr(os, "O_CLOEXEC", 0), mode)
    try:
        os.fchmod(fd, mode)
        with os.fdopen(fd, "wb") as fh:
            fd = -1
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        tmp.replace(target)
    except BaseException:
        if fd >= 0:
            os.close(fd)
        remove_quietly(tmp)
        raise
