"""Kalker's creepage coefficients C11, C22, C23 of the linear rolling-contact theory.

Table: Kalker, Three-dimensional elastic bodies in rolling contact (1990), Table E.3, shipped as
``polywear_ros/physics/contact/data/kalker_coefficients.csv`` (a copy of the design reference
reference/kalker_coefficients.csv). Interpolation (docs/conventions.md section 8):

- g = min(a/b, b/a); rows with a <= b ("a/b" side) and a > b ("b/a" side) form two halves joined
  at the a = b row; C is interpolated linearly in g within a half, for each tabulated Poisson
  ratio nu = 0, 0.25, 0.5;
- 1/C is interpolated quadratically in nu through nu = 0, 0.25, 0.5 (Lagrange);
- below g = 0.1 the asymptotic formulas of docs/conventions.md 8 are used instead of the table
  (a < b: C11 = pi^2/(4(1-nu)), C22 = pi^2/4, C23 = pi sqrt(g)/(3(1-nu)) (1 + nu(ln(16/g) - 5));
  a > b, L = ln(16/g^2): C11 = 2 pi/((L - 2 nu) g) (1 + (3 - ln 4)/(L - 2 nu)),
  C22 = 2 pi/g (1 + (1-nu)(3 - ln 4)/((1-nu)L + 2 nu)) / ((1-nu)L + 2 nu),
  C23 = 2 pi/(3 g^1.5 ((1-nu)L - 2 + 4 nu))).

The patch shape a/b of a Hertz contact does not depend on the load, so the coefficients of one
wheel-rail pair are constant while the load varies.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import positive_array

__all__ = ["G_ASYMPTOTE", "KalkerTable", "creepage_coefficients", "kalker_table"]

G_ASYMPTOTE = 0.1
"""Below this g = min(a/b, b/a) the asymptotic formulas replace the table."""

_NU_NODES = (0.0, 0.25, 0.5)
_COEFFS = ("C11", "C22", "C23")
_NU_SUFFIX = ("nu0", "nu025", "nu05")

FloatOrArray = float | npt.NDArray[np.float64]


@dataclass(frozen=True)
class KalkerTable:
    """The published table, split into its two halves, both with g ascending to the a = b row.

    Attributes:
        g_ab: g = a/b of the a <= b half, ascending, ending at 1.0; shape (n_ab,).
        values_ab: C for that half; shape (3, 3, n_ab): [coefficient C11/C22/C23, nu index, row].
        g_ba: g = b/a of the a > b half, ascending, ending at 1.0 (the shared a = b row); shape
            (n_ba,).
        values_ba: C for that half; shape (3, 3, n_ba).
    """

    g_ab: npt.NDArray[np.float64]
    values_ab: npt.NDArray[np.float64]
    g_ba: npt.NDArray[np.float64]
    values_ba: npt.NDArray[np.float64]


@lru_cache(maxsize=1)
def kalker_table() -> KalkerTable:
    """Read the shipped Kalker table (cached).

    Returns:
        The table as a :class:`KalkerTable` (read-only arrays).
    """
    text = (
        resources.files("polywear_ros.physics.contact")
        .joinpath("data/kalker_coefficients.csv")
        .read_text(encoding="utf-8")
    )
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    rows = list(csv.DictReader(io.StringIO("\n".join(lines))))
    halves: dict[str, list[tuple[float, list[list[float]]]]] = {"a/b": [], "b/a": []}
    for row in rows:
        vals = [[float(row[f"{c}_{s}"]) for s in _NU_SUFFIX] for c in _COEFFS]
        halves[row["side"]].append((float(row["g"]), vals))
    ab = sorted(halves["a/b"])
    ba = sorted(halves["b/a"])
    if ab[-1][0] != 1.0:
        raise RuntimeError("kalker_coefficients.csv: the a/b half must end at g = 1")
    ba.append(ab[-1])  # the a = b row closes both halves

    def _arrays(
        half: list[tuple[float, list[list[float]]]],
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        g = np.array([r[0] for r in half])
        v = np.moveaxis(np.array([r[1] for r in half]), 0, -1)
        g.flags.writeable = False
        v.flags.writeable = False
        return g, v

    g_ab, v_ab = _arrays(ab)
    g_ba, v_ba = _arrays(ba)
    return KalkerTable(g_ab=g_ab, values_ab=v_ab, g_ba=g_ba, values_ba=v_ba)


def _lagrange_weights(nu: npt.NDArray[np.float64]) -> tuple[npt.NDArray[np.float64], ...]:
    n0, n1, n2 = _NU_NODES
    w0 = (nu - n1) * (nu - n2) / ((n0 - n1) * (n0 - n2))
    w1 = (nu - n0) * (nu - n2) / ((n1 - n0) * (n1 - n2))
    w2 = (nu - n0) * (nu - n1) / ((n2 - n0) * (n2 - n1))
    return w0, w1, w2


def _table_values(
    g: npt.NDArray[np.float64], a_le_b: npt.NDArray[np.bool_], nu: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], ...]:
    table = kalker_table()
    gc = np.clip(g, G_ASYMPTOTE, 1.0)
    weights = _lagrange_weights(nu)
    out = []
    for ic in range(3):
        inv = np.zeros_like(gc)
        for inu in range(3):
            c_ab = np.interp(gc, table.g_ab, table.values_ab[ic, inu])
            c_ba = np.interp(gc, table.g_ba, table.values_ba[ic, inu])
            inv = inv + weights[inu] / np.where(a_le_b, c_ab, c_ba)
        out.append(1.0 / inv)
    return tuple(out)


def _asymptotes(
    g: npt.NDArray[np.float64], a_le_b: npt.NDArray[np.bool_], nu: npt.NDArray[np.float64]
) -> tuple[npt.NDArray[np.float64], ...]:
    g = np.clip(g, 1e-300, G_ASYMPTOTE)
    pi = np.pi
    ln4 = np.log(4.0)
    # a < b (thin patch across the rolling direction), g = a/b -> 0
    c11_ab = pi**2 / (4.0 * (1.0 - nu))
    c22_ab = np.full_like(g, pi**2 / 4.0)
    c23_ab = pi * np.sqrt(g) / (3.0 * (1.0 - nu)) * (1.0 + nu * (np.log(16.0 / g) - 5.0))
    # a > b (long patch along the rolling direction), g = b/a -> 0
    L = np.log(16.0 / g**2)
    c11_ba = 2.0 * pi / ((L - 2.0 * nu) * g) * (1.0 + (3.0 - ln4) / (L - 2.0 * nu))
    d22 = (1.0 - nu) * L + 2.0 * nu
    c22_ba = 2.0 * pi / g * (1.0 + (1.0 - nu) * (3.0 - ln4) / d22) / d22
    c23_ba = 2.0 * pi / (3.0 * g**1.5 * ((1.0 - nu) * L - 2.0 + 4.0 * nu))
    return (
        np.where(a_le_b, c11_ab, c11_ba),
        np.where(a_le_b, c22_ab, c22_ba),
        np.where(a_le_b, c23_ab, c23_ba),
    )


def creepage_coefficients(
    a_m: npt.ArrayLike, b_m: npt.ArrayLike, poisson_ratio: npt.ArrayLike
) -> tuple[FloatOrArray, FloatOrArray, FloatOrArray]:
    """Kalker's creepage coefficients for an elliptic patch (vectorized).

    Kalker 1990, Table E.3, interpolated as the module docstring says (linear in g, 1/C
    quadratic in nu, asymptotes below g = 0.1). In the linear theory the force on the wheel is
    Fx = -G a b C11 xi_x, Fy = -G a b (C22 xi_y + sqrt(a b) C23 phi).

    Args:
        a_m: Semi-axis along the rolling direction (m), > 0; scalar or array.
        b_m: Lateral semi-axis (m), > 0; broadcastable with a_m.
        poisson_ratio: Poisson ratio nu in [0, 0.5]; scalar or broadcastable array.

    Returns:
        (c11, c22, c23), dimensionless; floats for scalar inputs, else arrays of the broadcast
        shape.

    Raises:
        InputError: A semi-axis not finite and > 0, or nu outside [0, 0.5].
    """
    a = positive_array("a_m", a_m, "finite semi-axis lengths > 0 (m)")
    b = positive_array("b_m", b_m, "finite semi-axis lengths > 0 (m)")
    try:
        nu = np.asarray(poisson_ratio, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError("poisson_ratio", poisson_ratio, "a number in [0, 0.5]") from exc
    if not np.all(np.isfinite(nu)) or np.any(nu < 0.0) or np.any(nu > 0.5):
        raise InputError("poisson_ratio", poisson_ratio, "a number in [0, 0.5]")
    a, b, nu = np.broadcast_arrays(a, b, nu)
    a_le_b = a <= b
    g = np.where(a_le_b, a / b, b / a)
    in_table = g >= G_ASYMPTOTE
    tab = _table_values(g, a_le_b, nu)
    asy = _asymptotes(g, a_le_b, nu)
    result = tuple(np.where(in_table, t, s) for t, s in zip(tab, asy, strict=True))
    if result[0].ndim == 0:
        return float(result[0]), float(result[1]), float(result[2])
    return result[0], result[1], result[2]
