"""Text inputs shared by the CSV imports: reading a file as UTF-8, and a checked delimiter.

The measured-acceleration CSV of ``polywear bag convert`` (:mod:`polywear_ros.io.convert`), the
OOR CSV and the rail roughness CSVs (:func:`polywear_ros.physics.oor.profile.read_two_columns`)
read their files and check their delimiter here, so a file that is not UTF-8 text, a directory,
or a delimiter that cannot separate numbers (a newline, a digit, a sign, a quote) gives the same
one-line :class:`~polywear_ros.core.errors.InputError` everywhere (docs/decisions.md D49).
"""

from __future__ import annotations

from pathlib import Path

from polywear_ros.core.errors import InputError

__all__ = ["DELIMITER_EXPECTED", "check_delimiter", "read_text_file"]

#: Characters that are part of a number, a comment or a quoted field (never a delimiter).
_NOT_DELIMITERS = frozenset("0123456789.+-_eE#'\"\r\n\x0b\x0c")

DELIMITER_EXPECTED = (
    "one character that cannot be part of a number: ',', ';', '|', ':', a tab or a space "
    "(not a newline, digit, letter, sign, '.', '_', '#' or quote)"
)
"""What a CSV delimiter must be, in words (the error message)."""


def check_delimiter(name: str, delimiter: object) -> str:
    """A CSV field delimiter that can separate numbers.

    Args:
        name: Input name used in the error (``delimiter``, ``<config>: parameter 'delimiter'``).
        delimiter: The delimiter.

    Returns:
        The delimiter.

    Raises:
        InputError: Not a one-character string, or a character listed in
            :data:`DELIMITER_EXPECTED` as not allowed.
    """
    if (
        not isinstance(delimiter, str)
        or len(delimiter) != 1
        or delimiter in _NOT_DELIMITERS
        or delimiter.isalnum()
        or not (delimiter.isprintable() or delimiter == "\t")
    ):
        raise InputError(name, delimiter, DELIMITER_EXPECTED)
    return delimiter


def read_text_file(path: str | Path, *, what: str = "CSV file", name: str | None = None) -> str:
    """The text of a UTF-8 file (a leading byte-order mark is dropped).

    Args:
        path: The file.
        what: What the file should be, in words (the error message).
        name: The input's name in the error (e.g. ``"path"``: the value is then the path);
            None: the path itself is the name and the OS error the value.

    Returns:
        The text.

    Raises:
        InputError: The file cannot be read (missing, a directory, no permission), or it is not
            UTF-8 text (the message names the first undecodable byte and its line).
    """
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        value = str(p) if name is not None else type(exc).__name__
        expected = f"a readable {what} ({exc.strerror})"
        raise InputError(name or str(p), value, expected) from exc
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise InputError(
            str(p),
            f"byte 0x{data[exc.start]:02x} at line {line} (byte {exc.start})",
            f"a UTF-8 text {what}",
        ) from exc
