"""Hertz normal contact of two elastic bodies (both steel, the same E and nu).

The undeformed gap between the bodies is h = A x^2 + B y^2 (CONTACT's A1, B1 convention), x the
rolling direction, so A = 1/(2 R) for a radius R along x. The contact patch is an ellipse with
semi-axis ``a`` along x and ``b`` along y; ``a > b`` when A < B and ``a < b`` when A > B.

With the larger semi-axis a' along the direction of the smaller curvature A' = min(A, B),
B' = max(A, B), t = b'/a' (the ratio of the semi-axes, t <= 1), m = 1 - t^2 (scipy's parameter of
the complete elliptic integrals, m = e^2 with e the eccentricity) and E* = E / (2 (1 - nu^2))
(two identical bodies), the Hertz solution (Johnson, Contact Mechanics, 1985, Eq. 3.36-3.40) is

    A' = (p0 b' / (E* a'^2)) (K(m) - E(m)) / m
    B' = (p0 b' / (E* a'^2)) (E(m) / t^2 - K(m)) / m
    delta = p0 b' K(m) / E*,  p0 = 3 N / (2 pi a' b')

so that the semi-axis ratio t follows from B'/A' alone and the size from N. The two differences
(K - E)/m = R_D(0, 1 - m, 1)/3 and (E - (1 - m) K)/((1 - m) m) = R_D(0, 1, 1 - m)/3 are evaluated
in Carlson's symmetric form (``scipy.special.elliprd``), which has no cancellation at the circular
limit m -> 0; K(m) itself comes from ``scipy.special.ellipkm1(1 - m)`` (the same K as
``scipy.special.ellipk(m)``, accurate near m -> 1). The check is reference/hertz_m_n.csv (the
Timoshenko m, n and approach factor); the seed (chapter 4, Table 4-3) uses Hertz patches and
Eq. 6-1/6-2 for the non-linear normal force N = C_H delta^1.5 and its stiffness.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import special

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import finite_array

__all__ = [
    "HertzPatch",
    "contact_patch",
    "effective_modulus",
    "hertz_constant",
    "normal_stiffness",
    "semi_axis_ratio",
]

ArrayLike = npt.ArrayLike
FloatOrArray = float | npt.NDArray[np.float64]

# Bracket of ln(t) for the bisection of the eccentricity equation: t = b'/a' in [e^-40, 1]
# covers curvature ratios B'/A' up to about 1e33.
_LN_T_MIN = -40.0
_BISECTION_STEPS = 80


@dataclass(frozen=True)
class HertzPatch:
    """Hertz contact ellipse; every field has the broadcast shape of the inputs (or is a float).

    Attributes:
        a_m: Semi-axis along x, the rolling direction (m).
        b_m: Semi-axis along y, the lateral direction (m).
        p0_pa: Maximum contact pressure 3 N / (2 pi a b) (Pa).
        approach_m: Normal approach (penetration) delta of the two bodies (m).
        normal_force_n: The normal force the patch was computed for (N).
    """

    a_m: FloatOrArray
    b_m: FloatOrArray
    p0_pa: FloatOrArray
    approach_m: FloatOrArray
    normal_force_n: FloatOrArray


def _check_material(youngs_modulus_pa: float, poisson_ratio: float) -> tuple[float, float]:
    E = float(finite_array("youngs_modulus_pa", youngs_modulus_pa))
    nu = float(finite_array("poisson_ratio", poisson_ratio))
    if E <= 0.0:
        raise InputError("youngs_modulus_pa", youngs_modulus_pa, "a finite number > 0 (Pa)")
    if not 0.0 <= nu < 0.5:
        raise InputError("poisson_ratio", poisson_ratio, "a number in [0, 0.5)")
    return E, nu


def _check_curvatures(
    curvature_a_1pm: ArrayLike, curvature_b_1pm: ArrayLike
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    A = finite_array("curvature_a_1pm", curvature_a_1pm)
    B = finite_array("curvature_b_1pm", curvature_b_1pm)
    if np.any(A <= 0.0):
        raise InputError(
            "curvature_a_1pm", curvature_a_1pm, "gap curvature A > 0 (1/m; A = 1/(2 R_x))"
        )
    if np.any(B <= 0.0):
        raise InputError(
            "curvature_b_1pm", curvature_b_1pm, "gap curvature B > 0 (1/m; a convex gap)"
        )
    return A, B


def effective_modulus(youngs_modulus_pa: float, poisson_ratio: float) -> float:
    """Contact modulus E* of two bodies of the same material.

    Args:
        youngs_modulus_pa: Young's modulus E of both bodies (Pa).
        poisson_ratio: Poisson ratio nu of both bodies, in [0, 0.5).

    Returns:
        E* = E / (2 (1 - nu^2)) (Pa), from 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2.

    Raises:
        InputError: E not > 0 or nu outside [0, 0.5).
    """
    E, nu = _check_material(youngs_modulus_pa, poisson_ratio)
    return E / (2.0 * (1.0 - nu * nu))


def _ratio_function(t: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """B'/A' as a function of t = b'/a' (decreasing from +inf at t -> 0 to 1 at t = 1)."""
    t2 = t * t
    ratio: npt.NDArray[np.float64] = special.elliprd(0.0, 1.0, t2) / special.elliprd(0.0, t2, 1.0)
    return ratio


def semi_axis_ratio(curvature_a_1pm: ArrayLike, curvature_b_1pm: ArrayLike) -> FloatOrArray:
    """Ratio of the minor to the major semi-axis, t = b'/a' <= 1, from the gap curvatures.

    Solves the Hertz eccentricity equation B'/A' = R_D(0, 1, t^2) / R_D(0, t^2, 1)
    (equivalently (E/t^2 - K)/(K - E) with m = 1 - t^2) by bisection in ln t. It depends on the
    curvature ratio only, not on the load or the material.

    Args:
        curvature_a_1pm: Gap curvature A along x (1/m), > 0, scalar or array.
        curvature_b_1pm: Gap curvature B along y (1/m), > 0, broadcastable with A.

    Returns:
        t in (0, 1], with the broadcast shape of the inputs (a float for scalar inputs).

    Raises:
        InputError: A or B not finite and > 0.
    """
    A, B = _check_curvatures(curvature_a_1pm, curvature_b_1pm)
    t = _semi_axis_ratio(A, B)
    return float(t) if t.ndim == 0 else t


def _semi_axis_ratio(
    A: npt.NDArray[np.float64], B: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    A, B = np.broadcast_arrays(A, B)
    target = np.maximum(A, B) / np.minimum(A, B)
    lo = np.full(target.shape, _LN_T_MIN)  # ratio(lo) > target
    hi = np.zeros(target.shape)  # ratio(hi) = 1 <= target
    for _ in range(_BISECTION_STEPS):
        mid = 0.5 * (lo + hi)
        above = _ratio_function(np.exp(mid)) > target
        lo = np.where(above, mid, lo)
        hi = np.where(above, hi, mid)
    t = np.exp(0.5 * (lo + hi))
    return np.where(target == 1.0, 1.0, t)


def _unit_load_solution(
    A: npt.NDArray[np.float64],
    B: npt.NDArray[np.float64],
    e_star: float,
) -> tuple[
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
    npt.NDArray[np.float64],
]:
    """Semi-axes along x and y and the approach for N = 1 N (they scale as N^(1/3), N^(2/3))."""
    A, B = np.broadcast_arrays(A, B)
    t = _semi_axis_ratio(A, B)
    t2 = t * t
    small = np.minimum(A, B)
    d_fun = special.elliprd(0.0, t2, 1.0) / 3.0  # (K - E)/m
    k_int = special.ellipkm1(t2)  # K(m), m = 1 - t^2
    major = np.cbrt(3.0 * d_fun / (2.0 * np.pi * e_star * small))
    minor = t * major
    approach = 3.0 * k_int / (2.0 * np.pi * e_star * major)
    x_is_major = A <= B
    a1 = np.where(x_is_major, major, minor)
    b1 = np.where(x_is_major, minor, major)
    return a1, b1, approach


def contact_patch(
    normal_force_n: ArrayLike,
    curvature_a_1pm: ArrayLike,
    curvature_b_1pm: ArrayLike,
    youngs_modulus_pa: float,
    poisson_ratio: float,
) -> HertzPatch:
    """Hertz contact ellipse for a normal force (vectorized over loads and curvatures).

    Implements the elliptic-integral Hertz solution in the module docstring (Johnson 1985,
    Eq. 3.36-3.40; check: reference/hertz_m_n.csv): a'^3 = 3 N (K - E)/m / (2 pi E* A'),
    b' = t a', delta = 3 N K / (2 pi E* a'), p0 = 3 N / (2 pi a b), with a along x always.

    Args:
        normal_force_n: Normal force N (N), >= 0, scalar or array. N = 0 gives a zero patch.
        curvature_a_1pm: Gap curvature A along x (1/m), > 0 (A = 1/(2 R) for a radius R along
            x; e.g. 1/(2 r0) for the wheel on a straight rail). Broadcastable with N.
        curvature_b_1pm: Gap curvature B along y (1/m), > 0. Broadcastable with N.
        youngs_modulus_pa: Young's modulus E of both bodies (Pa).
        poisson_ratio: Poisson ratio nu of both bodies, in [0, 0.5).

    Returns:
        HertzPatch with a_m, b_m, p0_pa, approach_m (floats for scalar inputs, else arrays of the
        broadcast shape).

    Raises:
        InputError: Negative or non-finite force, curvature not > 0, E not > 0, nu outside
            [0, 0.5).
    """
    N = finite_array("normal_force_n", normal_force_n)
    if np.any(N < 0.0):
        raise InputError("normal_force_n", normal_force_n, "a normal force >= 0 (N)")
    A, B = _check_curvatures(curvature_a_1pm, curvature_b_1pm)
    e_star = effective_modulus(youngs_modulus_pa, poisson_ratio)
    a1, b1, d1 = _unit_load_solution(A, B, e_star)
    scale = np.cbrt(N)
    a = a1 * scale
    b = b1 * scale
    approach = d1 * scale * scale
    with np.errstate(divide="ignore", invalid="ignore"):
        p0 = np.where(N > 0.0, 3.0 * N / (2.0 * np.pi * a * b), 0.0)
    scalar = np.ndim(a) == 0

    def _out(v: npt.NDArray[np.float64]) -> FloatOrArray:
        return float(v) if scalar else np.asarray(v, dtype=np.float64)

    return HertzPatch(
        a_m=_out(a),
        b_m=_out(b),
        p0_pa=_out(p0),
        approach_m=_out(approach),
        normal_force_n=_out(np.broadcast_to(N, np.shape(a))),
    )


def hertz_constant(
    curvature_a_1pm: ArrayLike,
    curvature_b_1pm: ArrayLike,
    youngs_modulus_pa: float,
    poisson_ratio: float,
) -> FloatOrArray:
    """Hertz constant C_H of the non-linear normal force N = C_H delta^1.5 (seed Eq. 6-1).

    From the same solution as :func:`contact_patch`: delta(N) = delta_1 N^(2/3) with delta_1 the
    approach at 1 N, so C_H = delta_1^(-3/2).

    Args:
        curvature_a_1pm: Gap curvature A along x (1/m), > 0.
        curvature_b_1pm: Gap curvature B along y (1/m), > 0.
        youngs_modulus_pa: Young's modulus E of both bodies (Pa).
        poisson_ratio: Poisson ratio nu of both bodies, in [0, 0.5).

    Returns:
        C_H (N/m^1.5), a float for scalar curvatures, else an array of their broadcast shape.

    Raises:
        InputError: Curvature not > 0, E not > 0, nu outside [0, 0.5).
    """
    A, B = _check_curvatures(curvature_a_1pm, curvature_b_1pm)
    e_star = effective_modulus(youngs_modulus_pa, poisson_ratio)
    _, _, d1 = _unit_load_solution(A, B, e_star)
    c_h = d1**-1.5
    return float(c_h) if c_h.ndim == 0 else c_h


def normal_stiffness(
    normal_force_n: ArrayLike,
    curvature_a_1pm: ArrayLike,
    curvature_b_1pm: ArrayLike,
    youngs_modulus_pa: float,
    poisson_ratio: float,
) -> FloatOrArray:
    """Tangent normal contact stiffness dN/d(delta) at a load (seed Eq. 6-2, linearization).

    k = 1.5 C_H delta^0.5 = 1.5 C_H^(2/3) N^(1/3); zero at N = 0 (contact lost).

    Args:
        normal_force_n: Normal force N (N), >= 0, scalar or array.
        curvature_a_1pm: Gap curvature A along x (1/m), > 0.
        curvature_b_1pm: Gap curvature B along y (1/m), > 0.
        youngs_modulus_pa: Young's modulus E of both bodies (Pa).
        poisson_ratio: Poisson ratio nu of both bodies, in [0, 0.5).

    Returns:
        Stiffness (N/m), a float for scalar inputs, else an array of the broadcast shape.

    Raises:
        InputError: Negative or non-finite force, curvature not > 0, E not > 0, nu outside
            [0, 0.5).
    """
    N = finite_array("normal_force_n", normal_force_n)
    if np.any(N < 0.0):
        raise InputError("normal_force_n", normal_force_n, "a normal force >= 0 (N)")
    c_h = np.asarray(
        hertz_constant(curvature_a_1pm, curvature_b_1pm, youngs_modulus_pa, poisson_ratio)
    )
    k = 1.5 * c_h ** (2.0 / 3.0) * np.cbrt(N)
    return float(k) if k.ndim == 0 else k
