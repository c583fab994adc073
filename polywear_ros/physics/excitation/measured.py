"""Measured track irregularity from CSV, resampled to a uniform grid.

File format: UTF-8 text, comma separated, lines starting with ``#`` are comments, the first other
line is a header naming the columns. One column is the distance along the track in m (strictly
increasing), the others are irregularity values (by default in m; give ``value_scale`` for other
units, e.g. 1e-3 for mm). Example::

    # left rail vertical irregularity, survey 2024-05
    distance_m,vertical_left_m,vertical_right_m
    0.00,0.00012,-0.00003
    0.25,0.00015,-0.00001

Every value is checked: a missing or non-numeric cell, NaN or inf, a distance that does not
increase, or a value larger than ``max_abs_value_m`` (0.1 m by default: a rail irregularity of
more than 10 cm is a unit mistake, usually mm read as m) raise :class:`InputError` naming the
file, the column and the line.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError

__all__ = ["MeasuredIrregularity", "load_irregularity_csv"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class MeasuredIrregularity:
    """Measured irregularity channels resampled to a uniform grid.

    Attributes:
        distance_m: Uniform grid x0 + m * spacing_m in m (x0 the first distance of the file),
            read-only.
        values_m: Column name -> values on ``distance_m`` in m (read-only arrays, read-only map).
        spacing_m: Grid spacing in m.
        path: The file read.
    """

    distance_m: FloatArray
    values_m: Mapping[str, FloatArray]
    spacing_m: float
    path: str


def _parse_float(text: str, where: str, column: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"{where} column {column!r}", text, "a number") from None
    if not math.isfinite(v):
        raise InputError(f"{where} column {column!r}", text, "a finite number (no NaN or inf)")
    return v


def load_irregularity_csv(
    path: str | Path,
    distance_column: str = "distance_m",
    value_columns: Sequence[str] | None = None,
    *,
    spacing_m: float | None = None,
    value_scale: float = 1.0,
    distance_scale: float = 1.0,
    max_abs_value_m: float = 0.1,
) -> MeasuredIrregularity:
    """Read measured irregularity from CSV and resample it linearly to a uniform spacing.

    Args:
        path: CSV file (format in the module docstring).
        distance_column: Name of the distance column.
        value_columns: Names of the value columns to read (default: every other column).
        spacing_m: Spacing of the output grid in m (default: the median spacing of the file).
        value_scale: Factor from the file's value unit to m (1e-3 for mm).
        distance_scale: Factor from the file's distance unit to m (1e3 for km).
        max_abs_value_m: Largest plausible |value| in m after scaling; larger values are
            rejected as a unit mistake.

    Returns:
        The channels on a uniform grid from the first distance of the file, spacing
        ``spacing_m``, up to the last distance of the file.

    Raises:
        InputError: Missing or unreadable file, no header, missing columns (the message lists
            the columns present), fewer than 2 rows, a missing, non-numeric, NaN or inf cell,
            a distance that does not strictly increase, a value above ``max_abs_value_m``, or a
            bad scale or spacing.
    """
    p = Path(path)
    for name, val in (("value_scale", value_scale), ("distance_scale", distance_scale)):
        if not (math.isfinite(val) and val > 0):
            raise InputError(name, val, "a finite factor > 0 to m")
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError("path", str(p), f"a readable CSV file ({exc.strerror})") from None
    numbered = [
        (i + 1, row)
        for i, row in enumerate(csv.reader(text.splitlines()))
        if row and not row[0].lstrip().startswith("#") and any(c.strip() for c in row)
    ]
    if not numbered:
        raise InputError("path", str(p), "a CSV file with a header line")
    header = [h.strip() for h in numbered[0][1]]
    wanted = (
        [c for c in header if c != distance_column]
        if value_columns is None
        else list(value_columns)
    )
    missing = [c for c in [distance_column, *wanted] if c not in header]
    if missing:
        raise InputError(f"{p}: columns", missing, f"columns present in the header {header}")
    if not wanted:
        raise InputError(f"{p}: columns", header, "at least one value column besides the distance")
    rows = numbered[1:]
    if len(rows) < 2:
        raise InputError(f"{p}: rows", len(rows), "at least 2 data rows")
    index = {c: header.index(c) for c in [distance_column, *wanted]}
    data = np.empty((len(rows), len(index)))
    for r, (line, row) in enumerate(rows):
        for j, (col, k) in enumerate(index.items()):
            if k >= len(row) or not row[k].strip():
                raise InputError(f"{p}: line {line} column {col!r}", "", "a value (cell is empty)")
            data[r, j] = _parse_float(row[k].strip(), f"{p}: line {line}", col)
    x = data[:, 0] * distance_scale
    steps = np.diff(x)
    if np.any(steps <= 0):
        bad = int(np.argmax(steps <= 0)) + 1
        raise InputError(
            f"{p}: line {rows[bad][0]} column {distance_column!r}",
            float(data[bad, 0]),
            f"a distance > {data[bad - 1, 0]!r} of the line before (strictly increasing)",
        )
    values = data[:, 1:] * value_scale
    big = np.abs(values) > max_abs_value_m
    if np.any(big):
        r, j = np.argwhere(big)[0]
        raise InputError(
            f"{p}: line {rows[r][0]} column {wanted[j]!r}",
            float(data[r, j + 1]),
            f"|value| <= {max_abs_value_m} m after value_scale={value_scale}: this looks like "
            "the wrong unit (mm read as m? pass value_scale=1e-3)",
        )
    dx = float(np.median(steps)) if spacing_m is None else float(spacing_m)
    if not (math.isfinite(dx) and dx > 0):
        raise InputError("spacing_m", spacing_m, "a finite spacing > 0 in m")
    n = math.floor((x[-1] - x[0]) / dx + 1e-9) + 1
    grid = x[0] + dx * np.arange(n)
    out: dict[str, FloatArray] = {}
    for j, col in enumerate(wanted):
        v = np.interp(grid, x, values[:, j])
        v.setflags(write=False)
        out[col] = v
    grid.setflags(write=False)
    return MeasuredIrregularity(
        distance_m=grid, values_m=MappingProxyType(out), spacing_m=dx, path=str(p)
    )
