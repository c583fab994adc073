"""Wheel out-of-roundness (OOR) profile processing.

Pure numpy/scipy, no ROS. Everything is SI inside: radius deviations in m, angles in rad, arc
lengths in m. Names carry the unit where it is not SI.

The angle grid (docs/conventions.md 5): a profile is a 1-D array ``dr`` of ``N`` radius deviations
(default ``N = 4096``) over the wheel angle ``theta`` in [0, 2 pi). Index ``k`` covers the cell
[2 pi k/N, 2 pi (k+1)/N) and its value is taken as the value at the **centre of the cell**,
``theta_k = 2 pi (k + 1/2) / N`` (see :func:`theta_grid`). This makes the average of anything
accumulated into cell ``k`` (wear added at ``theta = phi mod 2 pi``) unbiased in phase, and every
phase computed by :mod:`polywear_ros.physics.oor.spectrum` uses the same positions. ``dr > 0`` is a
bump.

Contents:

- :func:`theta_grid`, :func:`resample_periodic`, :func:`load_oor_csv`: the grid and measured OOR
  import (any sample count, angle in deg/rad or arc length, either angle direction).
- EN 15610:2019 processing as summarised in seed section 5.2: :func:`find_spikes` /
  :func:`remove_spikes`, :func:`curvature_processing` (Eq. 5-1), :func:`detrend_endpoints`.
- :func:`fourier_filter`: the seed's modified Fourier filter (section 5.2, Figure 5-3).
- :func:`runout`, and the order/wavelength/frequency relations of Eq. 5-4.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from types import MappingProxyType
from typing import Final, Literal

import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicSpline

from polywear_ros.core.errors import InputError
from polywear_ros.core.textfiles import check_delimiter, read_text_file
from polywear_ros.core.validation import finite_vector, integer, positive_array, positive_float

__all__ = [
    "GRID_SIZE",
    "SPIKE_CURVATURE_THRESHOLD_UM_PER_M2",
    "VALUE_UNIT_TO_M",
    "curvature_processing",
    "detrend_endpoints",
    "find_spikes",
    "fourier_filter",
    "frequency_to_order",
    "load_oor_csv",
    "order_limit",
    "order_to_frequency_hz",
    "order_to_wavelength_m",
    "read_two_columns",
    "remove_spikes",
    "resample_periodic",
    "runout",
    "theta_grid",
    "wavelength_to_order",
]

GRID_SIZE = 4096
"""Number of points of the circumferential grid (docs/conventions.md section 5)."""

SPIKE_CURVATURE_THRESHOLD_UM_PER_M2 = 1.0e7
"""EN 15610 spike criterion: |d2r/dx2| above 1e7 um/m^2 (= 10 1/m) (seed 5.2 (1))."""

_TWO_PI = 2.0 * math.pi
_DOMINANCE = 0.75  # spike/pit curvature against its neighbours' (see find_spikes)

FloatArray = npt.NDArray[np.float64]


def order_limit(max_order: int, n: int, name: str = "max_order") -> int:
    """The highest order kept: ``max_order``, at most the Nyquist order n // 2 of an n-point grid.

    Args:
        max_order: Highest order asked for (an integer >= 0).
        n: Points of the profile's grid.
        name: Input name used in the error.

    Returns:
        ``min(max_order, n // 2)``.

    Raises:
        InputError: ``max_order`` is not an integer >= 0.
    """
    return min(integer(name, max_order, minimum=0), n // 2)


# --------------------------------------------------------------------------------------------
# grid and resampling
# --------------------------------------------------------------------------------------------


def theta_grid(n: int = GRID_SIZE) -> FloatArray:
    """Wheel angles of the ``n`` grid points: the centres of the cells of docs/conventions.md 5.

    Args:
        n: Number of grid points (>= 1); 4096 by default.

    Returns:
        Array of shape ``(n,)``: ``theta_k = 2 pi (k + 1/2) / n`` in rad, k = 0..n-1. Cell ``k``
        covers [2 pi k/n, 2 pi (k+1)/n).

    Raises:
        InputError: If ``n`` is not a positive integer.
    """
    count = integer("n", n, minimum=1)
    return (np.arange(count, dtype=np.float64) + 0.5) * (_TWO_PI / count)


def resample_periodic(
    angle_rad: npt.ArrayLike,
    values: npt.ArrayLike,
    n: int = GRID_SIZE,
    method: Literal["cubic", "linear", "fourier"] = "cubic",
) -> FloatArray:
    """Resample one turn of a periodic function of the wheel angle onto the theta grid.

    The samples may be unevenly spaced, in any order and given with any angle origin: each
    angle is wrapped into [0, 2 pi) and the samples sorted. The function is treated as
    2 pi-periodic, so the gap between the last and the first sample is bridged across
    theta = 0.

    Args:
        angle_rad: Sample angles in rad, shape ``(m,)``, already in the theta convention
            (direction and origin of docs/conventions.md section 5; :func:`load_oor_csv` converts).
        values: Sample values, shape ``(m,)`` (any unit; returned in the same unit).
        n: Number of output grid points (see :func:`theta_grid`).
        method: ``"cubic"`` (periodic cubic spline, default), ``"linear"`` (periodic linear
            interpolation) or ``"fourier"`` (band-limited trigonometric interpolation; needs
            evenly spaced input and is exact for input containing only orders below m/2; when
            m > n the orders at and above n/2 are dropped, which is an ideal anti-alias filter).
            The spline and linear methods do not low-pass filter when the input is denser than
            the grid; apply :func:`fourier_filter` afterwards if the input holds content above
            order n/2.

    Returns:
        Array of shape ``(n,)``: the values at :func:`theta_grid` ``(n)``.

    Raises:
        InputError: On non-finite input, fewer than 4 samples, mismatched shapes, two samples
            at the same wrapped angle, an unknown method, or uneven spacing with ``"fourier"``.
    """
    a = finite_vector("angle_rad", angle_rad, min_size=4)
    v = finite_vector("values", values, min_size=4)
    if a.shape != v.shape:
        raise InputError("values", f"shape {v.shape}", f"the shape of angle_rad {a.shape}")
    grid = theta_grid(n)
    wrapped = np.mod(a, _TWO_PI)
    order = np.argsort(wrapped, kind="stable")
    ws, vs = wrapped[order], v[order]
    steps = np.diff(np.append(ws, ws[0] + _TWO_PI))
    if np.any(steps <= 1e-12):
        k = int(np.flatnonzero(steps <= 1e-12)[0])
        raise InputError(
            "angle_rad",
            f"two samples at the same angle {ws[k]!r} rad (mod 2 pi)",
            "distinct angles",
        )
    if method == "linear":
        return np.interp(grid, ws, vs, period=_TWO_PI)
    if method == "cubic":
        x = np.append(ws, ws[0] + _TWO_PI)
        y = np.append(vs, vs[0])
        spline = CubicSpline(x, y, bc_type="periodic")
        # evaluate on [ws[0], ws[0] + 2 pi)
        g = np.where(grid < ws[0], grid + _TWO_PI, grid)
        return np.asarray(spline(g), dtype=np.float64)
    if method == "fourier":
        m = ws.size
        h = _TWO_PI / m
        if np.max(np.abs(steps - h)) > 1e-6 * h:
            raise InputError("angle_rad", "unevenly spaced angles", "even spacing for 'fourier'")
        spec = np.fft.rfft(vs)
        orders = np.arange(spec.size)
        # spec refers to the origin ws[0]; shift to theta = 0
        spec = spec * np.exp(-1j * orders * ws[0])
        if m % 2 == 0:
            spec[-1] *= 0.5  # the input's Nyquist line becomes a +-m/2 pair (or is dropped)
        out_size = n // 2 + 1
        full = np.zeros(out_size, dtype=np.complex128)
        keep = min(out_size, spec.size)
        if n % 2 == 0 and keep == out_size:
            keep -= 1  # never place content on the output's own Nyquist line
        full[:keep] = spec[:keep]
        # irfft evaluates at 2 pi k/n; the grid is at 2 pi (k + 1/2)/n
        full *= np.exp(1j * np.arange(out_size) * (math.pi / n))
        return np.fft.irfft(full, n) * (n / m)
    raise InputError("method", method, "'cubic', 'linear' or 'fourier'")


_ANGLE_UNITS = ("deg", "rad", "m")
_VALUE_SCALE = {"m": 1.0, "mm": 1e-3, "um": 1e-6}
VALUE_UNIT_TO_M: Final = MappingProxyType(_VALUE_SCALE)
"""Length units accepted by the CSV imports (``"m"``, ``"mm"``, ``"um"``) -> factor to m."""
_DIRECTIONS = ("with_rolling", "against_rolling")


def _read_two_columns(
    path: Path, angle_column: int | str, value_column: int | str, delimiter: str
) -> tuple[FloatArray, FloatArray]:
    check_delimiter("delimiter", delimiter)
    text = read_text_file(path, what="CSV file", name="path")
    reader = csv.reader(text.splitlines(), delimiter=delimiter)
    try:
        rows = [
            (lineno, row)
            for lineno, row in enumerate(reader, start=1)
            if row and row[0].strip() and not row[0].lstrip().startswith("#")
        ]
    except csv.Error as exc:  # a NUL byte, a field over the csv module's size limit
        raise InputError(f"{path}:{reader.line_num}", str(exc), "CSV rows of numbers") from exc
    if not rows:
        raise InputError("path", str(path), "a CSV file with data rows")
    header: list[str] | None = None
    try:
        [float(c) for c in rows[0][1]]
    except ValueError:
        header = [c.strip() for c in rows[0][1]]
        rows = rows[1:]

    def column_index(col: int | str, name: str) -> int:
        if isinstance(col, str):
            if header is None or col not in header:
                raise InputError(name, col, f"a column of the header {header!r} of {path}")
            return header.index(col)
        return int(col)

    ia = column_index(angle_column, "angle_column")
    iv = column_index(value_column, "value_column")
    angles = np.empty(len(rows))
    vals = np.empty(len(rows))
    for i, (lineno, row) in enumerate(rows):
        try:
            angles[i] = float(row[ia])
            vals[i] = float(row[iv])
        except (IndexError, ValueError) as exc:
            raise InputError(
                f"{path}:{lineno}", delimiter.join(row), "two numeric columns"
            ) from exc
        if not (math.isfinite(angles[i]) and math.isfinite(vals[i])):
            raise InputError(f"{path}:{lineno}", delimiter.join(row), "finite numbers (no NaN/inf)")
    return angles, vals


def read_two_columns(
    path: str | Path, x_column: int | str, value_column: int | str, delimiter: str = ","
) -> tuple[FloatArray, FloatArray]:
    """Two numeric columns of a CSV file, with the checks of :func:`load_oor_csv`.

    Comment lines (``#``) are skipped; a first line that is not numeric is the header, and
    columns are chosen by index or header name. Also used by the rail roughness import
    (:mod:`polywear_ros.physics.excitation.roughness`).

    Args:
        path: CSV file.
        x_column: Index or header name of the first column (angle, distance, wavelength).
        value_column: Index or header name of the second column.
        delimiter: Field delimiter.

    Returns:
        ``(x, value)`` as read (no unit conversion), one entry per data row.

    Raises:
        InputError: Unreadable file, no data rows, an unknown column, a non-numeric, missing,
            NaN or inf cell (the message names the file and line).
    """
    return _read_two_columns(Path(path), x_column, value_column, delimiter)


def load_oor_csv(
    path: str | Path,
    *,
    angle_unit: Literal["deg", "rad", "m"] = "deg",
    value_unit: Literal["m", "mm", "um"] = "um",
    angle_direction: Literal["with_rolling", "against_rolling"] = "with_rolling",
    angle_origin_rad: float = 0.0,
    circumference_m: float | None = None,
    angle_column: int | str = 0,
    value_column: int | str = 1,
    delimiter: str = ",",
    n: int = GRID_SIZE,
    method: Literal["cubic", "linear", "fourier"] = "cubic",
    detrend: bool = True,
    spikes: Literal["keep", "remove", "remove_with_pits"] = "keep",
    subtract_mean: bool = True,
    min_points: int = 16,
    plausible_runout_m: tuple[float, float] = (1e-9, 5e-3),
) -> FloatArray:
    """Import a measured OOR profile (one wheel turn) from CSV onto the theta grid.

    The file has an angle column and a radius-deviation column (comment lines starting with
    ``#`` and one header line are skipped; columns are chosen by index or header name). What is
    done, in order:

    1. The angle is converted to rad: degrees, rad, or arc length in m (``angle_unit="m"``,
       angle = 2 pi x / ``circumference_m``). Values are converted to m.
    2. The angle must be strictly monotonic (increasing or decreasing) and cover one full turn:
       either the last sample closes the turn (span = 2 pi within 5 % of the median step) or the
       span falls short of 2 pi by at most 1.5 median steps (no closing sample).
    3. If the record closes the turn and ``detrend`` is set, EN 15610 endpoint detrending
       (:func:`detrend_endpoints`) makes the closing sample meet the first one; the closing
       sample is then dropped (it is the same material point as the first).
       With ``spikes="remove"`` (or ``"remove_with_pits"``) :func:`remove_spikes` then runs on
       the record itself (before resampling, dx = C / number of records; needs
       ``circumference_m`` and a record that is about evenly spaced).
    4. The angle is converted to theta (docs/conventions.md 5):
       ``theta = angle_origin_rad + s * angle`` with s = +1 for ``"with_rolling"`` (the record's
       angle increases in the order in which the material points touch the rail when the wheel rolls
       forward) and s = -1 for ``"against_rolling"``.
    5. :func:`resample_periodic` onto ``n`` grid points; optionally the mean is subtracted (the
       nominal radius is kept elsewhere, seed 3.2.1).

    Args:
        path: CSV file.
        angle_unit: ``"deg"``, ``"rad"`` or ``"m"`` (arc length along the tread).
        value_unit: Unit of the radius deviation column: ``"m"``, ``"mm"`` or ``"um"``.
        angle_direction: Which way the record's angle runs (see step 4).
        angle_origin_rad: theta of the record's angle zero, in rad.
        circumference_m: Wheel circumference in m; required for ``angle_unit="m"``.
        angle_column: Column index or header name of the angle.
        value_column: Column index or header name of the radius deviation.
        delimiter: Field delimiter.
        n: Number of grid points of the result.
        method: Resampling method, see :func:`resample_periodic`.
        detrend: Apply endpoint detrending when the record closes the turn.
        spikes: ``"keep"`` (default), ``"remove"`` (EN 15610 spikes) or ``"remove_with_pits"``.
        subtract_mean: Subtract the mean of the resampled profile.
        min_points: Fewest samples accepted.
        plausible_runout_m: (low, high) run-out in m outside which the value unit is reported
            as probably wrong; a constant profile (run-out 0) is accepted.

    Returns:
        Array of shape ``(n,)``: radius deviation in m at :func:`theta_grid` ``(n)``.

    Raises:
        InputError: Unreadable file, non-numeric or NaN/inf cells (the message names the line),
            too few points, non-monotonic or repeated angles, a coverage that is not one full
            turn (with a hint when the angle unit looks wrong), a run-out outside
            ``plausible_runout_m`` (value unit looks wrong), bad options.
    """
    p = Path(path)
    if angle_unit not in _ANGLE_UNITS:
        raise InputError("angle_unit", angle_unit, "'deg', 'rad' or 'm'")
    if value_unit not in _VALUE_SCALE:
        raise InputError("value_unit", value_unit, "'m', 'mm' or 'um'")
    if angle_direction not in _DIRECTIONS:
        raise InputError("angle_direction", angle_direction, "'with_rolling' or 'against_rolling'")
    if not math.isfinite(float(angle_origin_rad)):
        raise InputError("angle_origin_rad", angle_origin_rad, "a finite angle in rad")
    if spikes not in ("keep", "remove", "remove_with_pits"):
        raise InputError("spikes", spikes, "'keep', 'remove' or 'remove_with_pits'")
    if angle_unit == "m" or spikes != "keep":
        if circumference_m is None:
            raise InputError(
                "circumference_m", None, "the wheel circumference (angle_unit='m' or spikes)"
            )
        circ = positive_float("circumference_m", circumference_m)
    raw_angle, raw_value = _read_two_columns(p, angle_column, value_column, delimiter)
    where = str(p)
    if raw_angle.size < min_points:
        raise InputError(where, f"{raw_angle.size} data rows", f"at least {min_points} samples")

    if angle_unit == "deg":
        angle = np.deg2rad(raw_angle)
    elif angle_unit == "rad":
        angle = raw_angle.copy()
    else:
        angle = raw_angle * (_TWO_PI / circ)
    value = raw_value * _VALUE_SCALE[value_unit]

    steps = np.diff(angle)
    if np.all(steps < 0):
        angle, value, steps = angle[::-1], value[::-1], -steps[::-1]
    if not np.all(steps > 0):
        k = int(np.flatnonzero(steps <= 0)[0]) if np.any(steps > 0) else 0
        raise InputError(
            f"{where} angle column",
            f"{raw_angle[k]!r} followed by {raw_angle[k + 1]!r} (row {k + 1} of the data)",
            "strictly increasing (or strictly decreasing) angles",
        )
    h = float(np.median(steps))
    span = float(angle[-1] - angle[0])
    gap = _TWO_PI - span
    closes = abs(gap) <= 0.05 * h
    if not closes and not (0.0 < gap <= 1.5 * h):
        hint = ""
        if angle_unit == "rad" and 300.0 < span < 400.0:
            hint = "; the angle looks like degrees (angle_unit='deg')"
        elif angle_unit == "deg" and 5.0 < np.ptp(raw_angle) < 7.0:
            hint = "; the angle looks like rad (angle_unit='rad')"
        elif angle_unit == "m":
            hint = f"; circumference_m={circ!r}, check the arc-length unit"
        raise InputError(
            f"{where} angle coverage",
            f"{math.degrees(span):.6g} deg (first {raw_angle[0]!r}, last {raw_angle[-1]!r} "
            f"{angle_unit}){hint}",
            "one full wheel turn (360 deg, with or without the closing sample)",
        )
    if closes:
        if detrend:
            value = detrend_endpoints(value, angle)
        angle, value = angle[:-1], value[:-1]
        if angle.size < min_points:
            raise InputError(where, f"{angle.size} distinct points", f">= {min_points}")

    if spikes != "keep":
        value = remove_spikes(value, circ, remove_pits=spikes == "remove_with_pits")

    ro = float(np.ptp(value))
    lo, hi = plausible_runout_m
    if ro > hi or 0.0 < ro < lo:
        raise InputError(
            f"{where} radius deviation",
            f"run-out {ro:.3g} m with value_unit={value_unit!r}",
            f"a run-out between {lo:g} m and {hi:g} m; check value_unit (m, mm or um)",
        )

    sign = 1.0 if angle_direction == "with_rolling" else -1.0
    theta = float(angle_origin_rad) + sign * angle
    out = resample_periodic(theta, value, n=n, method=method)
    if subtract_mean:
        out = out - out.mean()
    return out


# --------------------------------------------------------------------------------------------
# EN 15610 processing
# --------------------------------------------------------------------------------------------


def _spike_candidates(
    r: FloatArray, dx: float, thr: float
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_], FloatArray]:
    """(spike tips, pit bottoms, d2r/dx2) of a periodic profile; see :func:`find_spikes`."""
    back = r - np.roll(r, 1)
    fwd = np.roll(r, -1) - r
    curv = (fwd - back) / dx**2
    neighbour_max = np.maximum(np.roll(curv, 1), np.roll(curv, -1))
    neighbour_min = np.minimum(np.roll(curv, 1), np.roll(curv, -1))
    spikes = (curv < -thr) & (back >= 0.0) & (fwd <= 0.0) & (-curv > _DOMINANCE * neighbour_max)
    pits = (curv > thr) & (back <= 0.0) & (fwd >= 0.0) & (curv > -_DOMINANCE * neighbour_min)
    return spikes, pits, curv


def _check_spike_args(
    radius_deviation_m: npt.ArrayLike, circumference_m: float, threshold_um_per_m2: float
) -> tuple[FloatArray, float, float]:
    r = finite_vector("radius_deviation_m", radius_deviation_m, min_size=3)
    dx = positive_float("circumference_m", circumference_m) / r.size
    thr = positive_float("threshold_um_per_m2", threshold_um_per_m2) * 1e-6  # um/m^2 -> 1/m
    return r, dx, thr


def find_spikes(
    radius_deviation_m: npt.ArrayLike,
    circumference_m: float,
    remove_pits: bool = False,
    threshold_um_per_m2: float = SPIKE_CURVATURE_THRESHOLD_UM_PER_M2,
) -> npt.NDArray[np.bool_]:
    """Mark the samples that meet the EN 15610 spike (and optionally pit) criterion.

    Seed section 5.2 (1), with the sign as docs/conventions.md 6 gives it: with x the distance
    around the circumference (sample spacing dx = C/N, the profile periodic) and

    - d2r/dx2 at sample i: ``(r[i+1] - 2 r[i] + r[i-1]) / dx**2``,
    - the slope changing sign at i: backward difference ``r[i] - r[i-1] >= 0`` and forward
      difference ``r[i+1] - r[i] <= 0`` (a local maximum; one of them may be zero, so that a
      flat-topped spike is caught),

    a sample is a **spike** (tip) when d2r/dx2 < -threshold together with the slope sign
    change. A **pit** is the mirror image (d2r/dx2 > +threshold at a local minimum) and is
    marked only when ``remove_pits`` is set (the seed's |d2r/dx2| > 1e7 um/m^2 variant).

    One addition to the literal criterion: the sample beside a one-sample pit is itself a local
    maximum with d2r/dx2 of about half the pit's, opposite sign, so the literal rule would call
    the pit's shoulder a spike and, by interpolating it, eat into a pit that must be kept. A
    candidate therefore also has to be the sharpest feature around: a spike needs
    ``-d2r/dx2 > 0.75 * max(d2r/dx2 at i-1, i+1)`` (a pit the mirror condition). A real
    one-sample spike has ratio 2 to its neighbours, a flat-topped one 1, a pit's shoulder 0.5.

    The threshold acts through finite differences, so it depends on the sample spacing: with
    4096 points on a 3.925 m wheel (dx ~ 0.96 mm) a one-sample spike must stand about 4.6 um
    above its neighbours (2 h / dx^2 > 1e7 um/m^2).

    Args:
        radius_deviation_m: Profile, shape ``(N,)``, in m, one full turn (periodic).
        circumference_m: Wheel circumference C in m.
        remove_pits: Also mark pits.
        threshold_um_per_m2: Curvature threshold in um/m^2 (EN 15610: 1e7).

    Returns:
        Boolean array of shape ``(N,)``, True at marked tips (and pit bottoms).

    Raises:
        InputError: On a non-finite or too short profile, C <= 0 or threshold <= 0.
    """
    r, dx, thr = _check_spike_args(radius_deviation_m, circumference_m, threshold_um_per_m2)
    spikes, pits, _ = _spike_candidates(r, dx, thr)
    return spikes | pits if remove_pits else spikes


def remove_spikes(
    radius_deviation_m: npt.ArrayLike,
    circumference_m: float,
    remove_pits: bool = False,
    *,
    threshold_um_per_m2: float = SPIKE_CURVATURE_THRESHOLD_UM_PER_M2,
    max_half_width: int = 8,
    max_passes: int = 20,
) -> FloatArray:
    """EN 15610 spike removal (seed section 5.2 (1)); pits only if asked.

    What is done, in each pass:

    1. the tips of :func:`find_spikes` are marked (pit bottoms too with ``remove_pits``);
    2. each marked region grows to the spike's feet: a neighbour of the region is added while
       it is still on the spike's cap or flank, i.e. its d2r/dx2 < +threshold/2 (for a pit:
       > -threshold/2), by at most ``max_half_width`` samples per side. The feet of a spike
       that meets the tip criterion have d2r/dx2 of at least about +threshold/2 and stay;
    3. the marked samples are replaced by linear interpolation in x (periodic) between the
       nearest unmarked samples on either side.

    Passes repeat until no sample meets the criterion (or ``max_passes``). Samples that are not
    part of a marked spike are never changed; pits (and their shoulders) are kept unless
    ``remove_pits`` is set.

    Args:
        radius_deviation_m: Profile, shape ``(N,)``, in m, one full turn (periodic), evenly
            spaced.
        circumference_m: Wheel circumference C in m (dx = C/N).
        remove_pits: Also remove pits (criterion |d2r/dx2| > threshold).
        threshold_um_per_m2: Curvature threshold in um/m^2 (EN 15610: 1e7).
        max_half_width: Most samples a region grows on each side of a tip (>= 0).
        max_passes: Most passes (>= 1).

    Returns:
        The cleaned profile, shape ``(N,)``, in m (a new array).

    Raises:
        InputError: As :func:`find_spikes`; on bad ``max_half_width`` / ``max_passes``; if every
            sample is marked.
    """
    r, dx, thr = _check_spike_args(radius_deviation_m, circumference_m, threshold_um_per_m2)
    r = r.copy()
    for name, val, low in (("max_passes", max_passes, 1), ("max_half_width", max_half_width, 0)):
        if isinstance(val, bool) or not isinstance(val, int) or val < low:
            raise InputError(name, val, f"an integer >= {low}")
    n = r.size
    x = np.arange(n, dtype=np.float64)
    for _ in range(max_passes):
        spikes, pits, curv = _spike_candidates(r, dx, thr)
        if not remove_pits:
            pits = np.zeros_like(pits)
        if not (spikes.any() or pits.any()):
            break
        for region, on_feature in ((spikes, curv < 0.5 * thr), (pits, curv > -0.5 * thr)):
            for _w in range(max_half_width if region.any() else 0):
                grow = (np.roll(region, 1) | np.roll(region, -1)) & ~region & on_feature
                if not grow.any():
                    break
                region[grow] = True  # in place: spikes / pits grow
        marked = spikes | pits
        good = np.flatnonzero(~marked)
        if good.size == 0:
            raise InputError("radius_deviation_m", "every sample marked as a spike", "a profile")
        r[marked] = np.interp(x[marked], x[good], r[good], period=n)
    return r


def curvature_processing(
    radius_deviation_m: npt.ArrayLike,
    circumference_m: float,
    radius_m: float | None = None,
) -> FloatArray:
    """EN 15610 curvature processing, seed Eq. (5-1).

    ``r'(x_i) = max_x [ (R + r(x)) cos((x - x_i)/R) ] - R``: the profile a flat surface
    touching the wheel of radius R at the angle x_i/R would see. The point i itself gives
    ``r(x_i)``, so ``r' >= r``; narrow valleys narrower than the contact with the neighbouring
    crests are bridged. Evaluated over the periodic profile with x = i C/N; only the shifts
    that can win are searched (|x - x_i| <= R arccos((R + min r)/(R + max r))). The form
    ``r cos(a) - 2 R sin(a/2)**2`` is used to keep precision at R >> r.

    Args:
        radius_deviation_m: Profile, shape ``(N,)``, in m, one full turn.
        circumference_m: Wheel circumference C in m (sets dx = C/N).
        radius_m: Radius R of the circle in m; the wheel radius C/(2 pi) by default.

    Returns:
        The processed profile, shape ``(N,)``, in m.

    Raises:
        InputError: On a non-finite profile or non-positive C or R.
    """
    r = finite_vector("radius_deviation_m", radius_deviation_m, min_size=3)
    circ = positive_float("circumference_m", circumference_m)
    R = circ / _TWO_PI if radius_m is None else positive_float("radius_m", radius_m)
    n = r.size
    dx = circ / n
    rmin, rmax = float(r.min()), float(r.max())
    if rmax - rmin <= 0.0:
        return r.copy()
    ratio = (R + rmin) / (R + rmax)
    reach = R * math.acos(max(-1.0, min(1.0, ratio)))
    max_shift = min(n // 2, math.ceil(reach / dx) + 1)
    out = r.copy()
    for s in range(1, max_shift + 1):
        a = s * dx / R
        c, drop = math.cos(a), 2.0 * R * math.sin(0.5 * a) ** 2
        np.maximum(out, np.roll(r, s) * c - drop, out=out)
        np.maximum(out, np.roll(r, -s) * c - drop, out=out)
    return out


def detrend_endpoints(values: npt.ArrayLike, position: npt.ArrayLike | None = None) -> FloatArray:
    """EN 15610 endpoint detrending (seed section 5.2 (3)).

    Subtracts the straight line through the first and the last record, so that both become 0
    and a record whose start and end are the same material point meets itself. Use it on a
    measured record that includes the closing sample (the turn's end at the start's place);
    on a periodic grid without a closing sample it would put a saw-tooth into the profile.

    Args:
        values: Record, shape ``(m,)``, any unit.
        position: Positions of the records (angle or arc length), shape ``(m,)``, strictly
            increasing; evenly spaced indices when omitted.

    Returns:
        The detrended record, shape ``(m,)``, same unit.

    Raises:
        InputError: On non-finite input, fewer than 2 records, mismatched shapes or equal end
            positions.
    """
    v = finite_vector("values", values, min_size=2)
    x = (
        np.arange(v.size, dtype=np.float64)
        if position is None
        else finite_vector("position", position, min_size=2)
    )
    if x.shape != v.shape:
        raise InputError("position", f"shape {x.shape}", f"the shape of values {v.shape}")
    if x[-1] == x[0]:
        raise InputError("position", "first == last", "distinct end positions")
    line = v[0] + (v[-1] - v[0]) * (x - x[0]) / (x[-1] - x[0])
    return v - line


# --------------------------------------------------------------------------------------------
# modified Fourier filter, run-out
# --------------------------------------------------------------------------------------------


def fourier_filter(radius_deviation_m: npt.ArrayLike, max_order: int) -> FloatArray:
    """The seed's modified Fourier filter (section 5.2, steps 1-5, Figure 5-3).

    1. replicate the profile three times along the angle (length 3N),
    2. FFT the whole curve,
    3. zero every line above ``max_order`` (line 3 O of the 3N transform is order O),
    4. inverse FFT,
    5. keep the middle third.

    The result is a trigonometric polynomial of order <= ``max_order``: periodic and infinitely
    differentiable across the ends, the mean and orders 1..max_order unchanged. (For samples
    that already form one period the threefold replication gives exactly the same result as a
    single-period FFT filter; it is kept to follow the seed.)

    Args:
        radius_deviation_m: Profile, shape ``(N,)``, in m, one full turn.
        max_order: Highest order kept (>= 0; values >= N/2 keep everything below the Nyquist
            line, and the Nyquist line too when max_order >= N/2).

    Returns:
        Filtered profile, shape ``(N,)``, in m.

    Raises:
        InputError: On a non-finite profile or a negative / non-integer ``max_order``.
    """
    r = finite_vector("radius_deviation_m", radius_deviation_m, min_size=2)
    n = r.size
    m = order_limit(max_order, n)
    tripled = np.tile(r, 3)
    spec = np.fft.rfft(tripled)
    spec[3 * m + 1 :] = 0.0
    return np.fft.irfft(spec, 3 * n)[n : 2 * n].copy()


def runout(radius_deviation_m: npt.ArrayLike) -> float:
    """Radius run-out: max - min of the radius deviation (seed 5.4.4; 2A for A sin(O theta)).

    Args:
        radius_deviation_m: Profile, shape ``(N,)``, in m.

    Returns:
        Run-out in m.

    Raises:
        InputError: On an empty or non-finite profile.
    """
    r = finite_vector("radius_deviation_m", radius_deviation_m, min_size=1)
    return float(r.max() - r.min())


# --------------------------------------------------------------------------------------------
# Eq. 5-4: order, wavelength, frequency
# --------------------------------------------------------------------------------------------


def order_to_wavelength_m(order: npt.ArrayLike, circumference_m: float) -> FloatArray:
    """OOR wavelength of an order, Eq. (5-4): lambda = C / O.

    Args:
        order: Order(s) O > 0 (array-like, any shape; non-integer values allowed).
        circumference_m: Wheel circumference C in m.

    Returns:
        Wavelength(s) in m, the shape of ``order``.

    Raises:
        InputError: If an order or C is not a finite number > 0.
    """
    return positive_float("circumference_m", circumference_m) / positive_array("order", order)


def wavelength_to_order(wavelength_m: npt.ArrayLike, circumference_m: float) -> FloatArray:
    """Order of a wavelength, Eq. (5-4): O = C / lambda (not rounded).

    Args:
        wavelength_m: Wavelength(s) in m, > 0.
        circumference_m: Wheel circumference C in m.

    Returns:
        Order(s), the shape of ``wavelength_m``.

    Raises:
        InputError: If a wavelength or C is not a finite number > 0.
    """
    return positive_float("circumference_m", circumference_m) / positive_array(
        "wavelength_m", wavelength_m
    )


def order_to_frequency_hz(
    order: npt.ArrayLike, speed_mps: float, circumference_m: float
) -> FloatArray:
    """Excitation frequency of an order, Eq. (5-4): f = V O / C.

    Args:
        order: Order(s) O > 0.
        speed_mps: Running speed V in m/s, > 0.
        circumference_m: Wheel circumference C in m.

    Returns:
        Frequency in Hz, the shape of ``order``.

    Raises:
        InputError: If an order, V or C is not a finite number > 0.
    """
    v = positive_float("speed_mps", speed_mps)
    return v * positive_array("order", order) / positive_float("circumference_m", circumference_m)


def frequency_to_order(
    frequency_hz: npt.ArrayLike, speed_mps: float, circumference_m: float
) -> FloatArray:
    """Order excited at a frequency, Eq. (5-4) inverted: O = f C / V (not rounded).

    Args:
        frequency_hz: Frequency (or frequencies) in Hz, > 0.
        speed_mps: Running speed V in m/s, > 0.
        circumference_m: Wheel circumference C in m.

    Returns:
        Order(s), the shape of ``frequency_hz``.

    Raises:
        InputError: If a frequency, V or C is not a finite number > 0.
    """
    v = positive_float("speed_mps", speed_mps)
    c = positive_float("circumference_m", circumference_m)
    return positive_array("frequency_hz", frequency_hz) * c / v
