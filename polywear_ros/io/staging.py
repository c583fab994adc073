"""Write a bag (or any output folder) beside its target and move it in place only when complete.

``polywear bag convert``, the sample bag and the demo bag are written into a temporary folder
next to the target (``.<name>.partial-XXXX`` in the same parent, so the final rename stays on
one file system and is atomic) and renamed to the target only when the writer finished without
an error. A failure at any point (a bad value found late, a full disk, Ctrl-C) removes the
temporary folder: the target is either the complete bag or absent (docs/decisions.md D49).
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from polywear_ros.core.errors import BagError

__all__ = ["staged_directory"]


@contextmanager
def staged_directory(target: str | Path, *, replace: bool = False) -> Iterator[Path]:
    """A path to write a folder at, renamed to ``target`` when the ``with`` block succeeds.

    The yielded path does not exist yet (a bag writer creates it); its name is the target's,
    so the files a writer names after its folder (``<name>.mcap``) keep their names.

    Args:
        target: The folder to create.
        replace: Replace an existing ``target`` (only once the new folder is complete; the old
            one is kept if anything fails); else an existing target is an error.

    Yields:
        The staging path (``<parent>/.<name>.partial-XXXX/<name>``).

    Raises:
        BagError: The target exists (and not ``replace``), or the staging folder cannot be
            created or renamed (the message names the path and the OS error).
    """
    target = Path(target)
    if not replace and (target.exists() or target.is_symlink()):
        raise BagError(f"{target}: cannot write bag (the path exists already)")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(prefix=f".{target.name}.partial-", dir=target.parent))
    except OSError as exc:
        raise BagError(f"{target}: cannot create the folder beside it ({exc.strerror})") from exc
    try:
        yield stage / target.name
        old = stage / ".replaced"
        try:
            if replace and (target.exists() or target.is_symlink()):
                target.rename(old)
            (stage / target.name).rename(target)
        except OSError as exc:
            if old.exists() and not target.exists():
                old.rename(target)  # the previous folder back in place
            message = f"{target}: cannot move the written bag in place ({exc.strerror})"
            raise BagError(message) from exc
    finally:
        shutil.rmtree(stage, ignore_errors=True)
