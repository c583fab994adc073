"""Excitation tables read inside the numba right-hand sides (track irregularity and OOR).

Track table ``irr``: shape (4, M) rows (vertical_left, vertical_right, lateral_left,
lateral_right) in m on the uniform grid x_m = x0 + m dx (x0, dx are passed in the model's
parameter vector); linear interpolation, the end values outside the grid (as
``TrackIrregularity.at``). OOR table ``oor``: shape (wheels, N), value k at
theta_k = 2 pi (k + 0.5)/N (:func:`polywear_ros.physics.oor.profile.theta_grid`), periodic linear
interpolation in theta (docs/conventions.md 5: the wheel's material angle under the contact).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numba
import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError

__all__ = ["oor_table", "periodic_interp", "track_interp", "track_table"]

FloatArray = npt.NDArray[np.float64]
TWO_PI = 2.0 * math.pi


@numba.njit(cache=True, inline="always")
def track_interp(
    table: FloatArray, row: int, x: float, x0: float, dx: float
) -> tuple[float, float]:
    """Value and slope d/dx of one track-table row at x (linear, clamped at the ends).

    Args:
        table: Track table (4, M).
        row: Row index.
        x: Position (m).
        x0: Position of the first grid point (m).
        dx: Grid spacing (m).

    Returns:
        (value in m, slope in m/m; 0 outside the grid).
    """
    m = table.shape[1]
    u = (x - x0) / dx
    if u <= 0.0:
        return table[row, 0], 0.0
    if u >= m - 1:
        return table[row, m - 1], 0.0
    k = int(u)
    f = u - k
    v0 = table[row, k]
    v1 = table[row, k + 1]
    return v0 + f * (v1 - v0), (v1 - v0) / dx


@numba.njit(cache=True, inline="always")
def periodic_interp(table: FloatArray, row: int, theta: float) -> float:
    """Periodic linear interpolation of an OOR row at the wheel angle theta (rad, any value).

    Args:
        table: OOR table (wheels, N), value k at 2 pi (k + 0.5) / N.
        row: Wheel index.
        theta: Wheel angle (rad); wrapped into [0, 2 pi).

    Returns:
        The radius deviation dr(theta) (m).
    """
    n = table.shape[1]
    u = (theta % TWO_PI) * (n / TWO_PI) - 0.5
    k = math.floor(u)
    f = u - k
    k0 = int(k) % n
    k1 = (k0 + 1) % n
    return table[row, k0] + f * (table[row, k1] - table[row, k0])


def track_table(irregularity: Any) -> tuple[FloatArray, float, float]:
    """Track table from a TrackIrregularity-like object (or a flat track for None).

    Args:
        irregularity: ``polywear_ros.physics.excitation.TrackIrregularity`` (uniform grid attributes
            distance_m, vertical_left_m, vertical_right_m, lateral_left_m, lateral_right_m) or
            None (a perfect track).

    Returns:
        (table (4, M), x0 in m, dx in m).

    Raises:
        InputError: Missing attributes, a non-uniform or too short grid, non-finite values.
    """
    if irregularity is None:
        return np.zeros((4, 2)), 0.0, 1.0
    names = ("vertical_left_m", "vertical_right_m", "lateral_left_m", "lateral_right_m")
    try:
        x = np.asarray(irregularity.distance_m, dtype=np.float64)
        rows = [np.asarray(getattr(irregularity, n), dtype=np.float64) for n in names]
    except (AttributeError, TypeError, ValueError) as exc:
        raise InputError(
            "irregularity",
            type(irregularity).__name__,
            "a polywear_ros.physics.excitation.TrackIrregularity "
            "(distance_m and four rail channels)",
        ) from exc
    if x.ndim != 1 or x.size < 2 or any(r.shape != x.shape for r in rows):
        raise InputError(
            "irregularity", f"grid of shape {x.shape}", "1-D channels of one length >= 2"
        )
    dx = float(x[1] - x[0])
    if (
        not np.all(np.isfinite(x))
        or dx <= 0
        or not np.allclose(np.diff(x), dx, rtol=1e-6, atol=1e-12)
    ):
        raise InputError("irregularity.distance_m", f"{x[:3]}...", "a uniform increasing grid")
    table = np.vstack(rows)
    if not np.all(np.isfinite(table)):
        raise InputError("irregularity", "non-finite samples", "finite rail positions (m)")
    return np.ascontiguousarray(table), float(x[0]), dx


def oor_table(oor: Mapping[str, npt.ArrayLike] | None, wheel_ids: Sequence[str]) -> FloatArray:
    """OOR table (wheels, N) from a mapping wheel id -> radius deviation over one revolution.

    Wheels not in the mapping are round. All given profiles are resampled (periodically) to the
    longest profile's point count so they fit one table.

    Args:
        oor: Mapping from wheel id to an array of N >= 2 radius deviations (m), value k at
            theta_k = 2 pi (k + 0.5)/N; or None (all wheels round).
        wheel_ids: The model's wheel ids in table-row order.

    Returns:
        Table of shape (len(wheel_ids), N) (N = 2 for all-round wheels).

    Raises:
        InputError: Unknown wheel id, a profile that is not 1-D with >= 2 points, or NaN/inf.
    """
    if oor is None:
        return np.zeros((len(wheel_ids), 2))
    if not isinstance(oor, Mapping):
        raise InputError("oor", type(oor).__name__, "a mapping wheel id -> radius deviation array")
    profiles: dict[int, FloatArray] = {}
    for wid, values in oor.items():
        if wid not in wheel_ids:
            raise InputError("oor", wid, f"a wheel id among {', '.join(wheel_ids)}")
        try:
            arr = np.asarray(values, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise InputError(f"oor[{wid!r}]", values, "an array of radius deviations (m)") from exc
        if arr.ndim != 1 or arr.size < 2:
            raise InputError(f"oor[{wid!r}]", f"shape {arr.shape}", "a 1-D array of >= 2 points")
        if not np.all(np.isfinite(arr)):
            raise InputError(f"oor[{wid!r}]", "NaN/inf samples", "finite radius deviations (m)")
        profiles[list(wheel_ids).index(wid)] = arr
    n = max((a.size for a in profiles.values()), default=2)
    table = np.zeros((len(wheel_ids), n))
    theta = TWO_PI * (np.arange(n) + 0.5) / n
    for row, arr in profiles.items():
        if arr.size == n:
            table[row] = arr
        else:
            src = TWO_PI * (np.arange(arr.size) + 0.5) / arr.size
            table[row] = np.interp(theta, src, arr, period=TWO_PI)
    return table
