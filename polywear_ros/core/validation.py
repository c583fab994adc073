"""Input checks shared by the library's public functions.

Each check converts a value and raises :class:`~polywear_ros.core.errors.InputError` naming the
input, the value (arrays summarised) and what was expected, so every module reports bad input
the same way. Numba kernels do no checking: the public function in front of them does.

Every check takes the arguments in one order: ``(name, value, expected, *, options)`` (the
input's name, the value, what was expected in words, then keyword-only bounds or shape), and
returns the converted value. ``expected`` has a default that states the check.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError

__all__ = [
    "choice",
    "finite_array",
    "finite_float",
    "finite_vector",
    "integer",
    "nonnegative_float",
    "positive_array",
    "positive_float",
    "summarize",
]


def summarize(values: npt.ArrayLike) -> str:
    """A short description of an array for error messages (shape, range, NaN count)."""
    arr = np.asarray(values)
    if arr.ndim == 0:
        return repr(arr.item())
    if arr.dtype.kind not in "fiu":
        return f"array of shape {arr.shape}"
    finite = arr[np.isfinite(arr)]
    bad = arr.size - finite.size
    if finite.size == 0:
        return f"array of shape {arr.shape} with no finite value"
    text = f"array of shape {arr.shape} in [{finite.min():.6g}, {finite.max():.6g}]"
    return text + (f" with {bad} NaN/inf" if bad else "")


def finite_float(
    name: str,
    value: Any,
    expected: str = "a finite number",
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    strict_minimum: bool = False,
) -> float:
    """A finite float, optionally bounded.

    Args:
        name: Input name used in the error.
        value: The value to convert.
        expected: What was expected, in words.
        minimum: Smallest allowed value (inclusive unless ``strict_minimum``), or None.
        maximum: Largest allowed value (inclusive), or None.
        strict_minimum: Require ``value > minimum``.

    Returns:
        The value as a float.

    Raises:
        InputError: Not a number (a bool is not), not finite, or out of the bounds.
    """
    if isinstance(value, bool | np.bool_):
        raise InputError(name, value, expected)
    try:
        number = float(value)
    except (TypeError, ValueError) as exc:
        raise InputError(name, value, expected) from exc
    if not math.isfinite(number):
        raise InputError(name, value, expected)
    if minimum is not None and (number <= minimum if strict_minimum else number < minimum):
        raise InputError(name, value, expected)
    if maximum is not None and number > maximum:
        raise InputError(name, value, expected)
    return number


def positive_float(name: str, value: Any, expected: str = "a finite number > 0") -> float:
    """A finite float > 0 (see :func:`finite_float`)."""
    return finite_float(name, value, expected, minimum=0.0, strict_minimum=True)


def nonnegative_float(name: str, value: Any, expected: str = "a finite number >= 0") -> float:
    """A finite float >= 0 (see :func:`finite_float`)."""
    return finite_float(name, value, expected, minimum=0.0)


def integer(
    name: str,
    value: Any,
    expected: str | None = None,
    *,
    minimum: int | None = None,
    maximum: int | None = None,
) -> int:
    """An integer (Python or numpy; not a bool, not a float), optionally bounded.

    Args:
        name: Input name used in the error.
        value: The value.
        expected: What was expected, in words; None states the bounds (``an integer >= 1``).
        minimum: Smallest allowed value (inclusive), or None.
        maximum: Largest allowed value (inclusive), or None.

    Returns:
        The value as an int.

    Raises:
        InputError: Not an integer, or out of the bounds.
    """
    if expected is None:
        bounds = [f">= {minimum}"] if minimum is not None else []
        bounds += [f"<= {maximum}"] if maximum is not None else []
        expected = " ".join(["an integer", " and ".join(bounds)]).strip()
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise InputError(name, value, expected)
    number = int(value)
    if (minimum is not None and number < minimum) or (maximum is not None and number > maximum):
        raise InputError(name, value, expected)
    return number


def finite_vector(
    name: str,
    value: npt.ArrayLike,
    expected: str = "finite numbers",
    *,
    min_size: int = 1,
) -> npt.NDArray[np.float64]:
    """A 1-D float64 array of finite values with at least ``min_size`` samples.

    Unlike :func:`finite_array` the error names the first non-finite sample and its index (a
    signal or profile is read sample by sample).

    Args:
        name: Input name used in the error.
        value: Array-like input.
        expected: What was expected for the values, in words.
        min_size: Fewest samples allowed.

    Returns:
        The float64 array (not copied when already float64).

    Raises:
        InputError: Not numeric, not 1-D, too short, or a NaN/inf sample.
    """
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(name, value, "a 1-D array of real numbers") from exc
    if arr.ndim != 1:
        raise InputError(name, f"array of shape {arr.shape}", "a 1-D array")
    if arr.size < min_size:
        raise InputError(name, f"{arr.size} samples", f"at least {min_size} samples")
    bad = ~np.isfinite(arr)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise InputError(name, f"non-finite value {float(arr[k])!r} at index {k}", expected)
    return arr


def positive_array(
    name: str, value: npt.ArrayLike, expected: str = "finite numbers > 0"
) -> npt.NDArray[np.float64]:
    """A float64 array (any shape, a scalar too) of finite values > 0.

    Args:
        name: Input name used in the error.
        value: Array-like input.
        expected: What was expected, in words.

    Returns:
        The float64 array.

    Raises:
        InputError: Not numeric, or a value that is not finite or not > 0 (the message shows
            the first such values).
    """
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(name, value, expected) from exc
    good = np.isfinite(arr) & (arr > 0.0)
    if not np.all(good):
        raise InputError(name, arr[~good].ravel()[:3].tolist(), expected)
    return arr


def finite_array(
    name: str,
    value: npt.ArrayLike,
    expected: str = "finite numbers (no NaN or inf)",
    *,
    ndim: int | None = None,
    length: int | None = None,
    contiguous: bool = False,
) -> npt.NDArray[np.float64]:
    """A float64 array of finite values, optionally of a given rank and length.

    Args:
        name: Input name used in the error.
        value: Array-like input.
        expected: What was expected for the values, in words.
        ndim: Required number of dimensions, or None for any.
        length: Required length of the first axis (with ``ndim`` 1), or None.
        contiguous: Return a C-contiguous copy if needed (for numba kernels).

    Returns:
        The float64 array.

    Raises:
        InputError: Not numeric, a wrong shape, or a NaN/inf value.
    """
    try:
        arr = (np.ascontiguousarray if contiguous else np.asarray)(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(name, value, expected) from exc
    if ndim is not None and arr.ndim != ndim:
        raise InputError(name, f"array of shape {arr.shape}", f"an array with {ndim} dimension(s)")
    if length is not None and arr.shape[0] != length:
        raise InputError(name, f"array of shape {arr.shape}", f"an array of length {length}")
    if not np.all(np.isfinite(arr)):
        raise InputError(name, summarize(arr), expected)
    return arr


def choice(name: str, value: Any, allowed: tuple[Any, ...]) -> Any:
    """One of the allowed values (strings compared in lower case).

    Raises:
        InputError: Not one of ``allowed`` (the message lists them).
    """
    key = value.lower() if isinstance(value, str) else value
    if isinstance(key, bool) or key not in allowed:
        raise InputError(name, value, f"one of {list(allowed)}")
    return key
