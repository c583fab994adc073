"""Read-only arrays: the results the library hands out cannot be changed by the caller.

The frozen result dataclasses hold numpy arrays; freezing the dataclass does not freeze the
arrays, so every result array is made read-only here (one helper instead of one per module).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = ["readonly_array"]


def readonly_array(
    values: npt.ArrayLike, dtype: npt.DTypeLike | None = np.float64, *, copy: bool = True
) -> npt.NDArray[Any]:
    """A read-only array of ``values``.

    Args:
        values: The data.
        dtype: Element type of the result; None keeps that of ``values``.
        copy: Copy first (the default), so that the caller's array stays writeable; False
            freezes ``values`` itself when it already is an array of ``dtype`` (for arrays the
            library has just made).

    Returns:
        The array, with ``flags.writeable`` False.
    """
    out: npt.NDArray[Any] = np.array(values, dtype=dtype) if copy else np.asarray(values, dtype)
    out.setflags(write=False)
    return out
