"""Fast creep-force law for the time integration: Kalker linear theory + Shen-Hedrick-Elkins.

Shen, Hedrick and Elkins, A comparison of alternative creep force models for rail vehicle
dynamic analysis, Proc. 8th IAVSD Symposium (1983). The linear Kalker forces on the wheel

    Fx_lin = -G a b C11 xi_x,   Fy_lin = -G a b (C22 xi_y + sqrt(a b) C23 phi)

(the same C11, C22, C23 as FASTSIM, from :mod:`polywear_ros.physics.contact.kalker`, so the two
agree in
the linear limit) are scaled by eps = F'/F with F = |F_lin|, beta = F/(mu N) and

    F' = mu N (beta - beta^2/3 + beta^3/27)  for beta < 3,   F' = mu N  for beta >= 3,

which keeps the direction of the linear force, is tangent to it at beta = 0 and saturates
smoothly at mu N (the cubic is the simplified theory's pure-creepage curve for a strip with a
parabolic traction bound). N <= 0 (contact lost) gives zero force. No spin moment is modelled.

Two forms: :func:`creep_forces` (vectorized numpy, computes the Kalker coefficients) and
:func:`creep_force_kernel` (numba ``njit(cache=True)`` scalar, for the dynamics' numba
right-hand side; the caller passes C11, C22, C23, which are constant for a wheel-rail pair
because the Hertz a/b does not depend on the load).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import finite_array
from polywear_ros.physics.contact.kalker import creepage_coefficients

__all__ = ["CreepForces", "creep_force_kernel", "creep_forces", "she_saturation"]

FloatOrArray = float | npt.NDArray[np.float64]


@dataclass(frozen=True)
class CreepForces:
    """Creep forces on the wheel (floats for scalar inputs, else arrays of the broadcast shape).

    Attributes:
        fx_n: Longitudinal force on the wheel (N).
        fy_n: Lateral force on the wheel (N).
    """

    fx_n: FloatOrArray
    fy_n: FloatOrArray


def she_saturation(beta: npt.ArrayLike) -> FloatOrArray:
    """Shen-Hedrick-Elkins saturation F'/(mu N) as a function of beta = |F_lin|/(mu N).

    Args:
        beta: Linear force over the friction limit (-), >= 0; scalar or array.

    Returns:
        beta - beta^2/3 + beta^3/27 for beta < 3, else 1 (same shape as beta).
    """
    b = np.minimum(np.asarray(beta, dtype=np.float64), 3.0)  # 1 - (1 - b/3)^3 is 1 at b = 3
    s = np.where(b < 3.0, b - b * b / 3.0 + b**3 / 27.0, 1.0)
    return float(s) if s.ndim == 0 else s


@numba.njit(cache=True, nogil=True)
def creep_force_kernel(  # noqa: PLR0917 - stable positional signature for numba code
    a_m: float,
    b_m: float,
    normal_force_n: float,
    creepage_x: float,
    creepage_y: float,
    spin_1pm: float,
    friction: float,
    shear_modulus_pa: float,
    c11: float,
    c22: float,
    c23: float,
) -> tuple[float, float]:
    """Scalar Shen-Hedrick-Elkins creep force (numba ``njit(cache=True)``), for numba RHS code.

    STABLE SIGNATURE. No validation: the caller passes a, b >= 0, G > 0, mu >= 0 and Kalker's
    C11, C22, C23. N <= 0 or a, b <= 0 gives (0, 0).

    Args:
        a_m: Semi-axis along x, the rolling direction (m).
        b_m: Semi-axis along y (m).
        normal_force_n: Normal force N (N).
        creepage_x: Longitudinal creepage xi_x (-).
        creepage_y: Lateral creepage xi_y (-).
        spin_1pm: Spin creepage phi (1/m).
        friction: Friction coefficient mu (-).
        shear_modulus_pa: Shear modulus G (Pa).
        c11: Kalker coefficient C11 (-).
        c22: Kalker coefficient C22 (-).
        c23: Kalker coefficient C23 (-).

    Returns:
        (fx, fy): forces on the wheel (N), Kalker's sign (Fx = -G a b C11 xi_x when linear).
    """
    if normal_force_n <= 0.0 or a_m <= 0.0 or b_m <= 0.0:
        return 0.0, 0.0
    gab = shear_modulus_pa * a_m * b_m
    fx = -gab * c11 * creepage_x
    fy = -gab * (c22 * creepage_y + math.sqrt(a_m * b_m) * c23 * spin_1pm)
    f = math.sqrt(fx * fx + fy * fy)
    limit = friction * normal_force_n
    if f <= 0.0:
        return 0.0, 0.0
    if limit <= 0.0:
        return 0.0, 0.0
    beta = f / limit
    sat = beta - beta * beta / 3.0 + beta * beta * beta / 27.0 if beta < 3.0 else 1.0
    eps = sat * limit / f  # F'/F (beta may be +inf for a vanishing limit)
    return fx * eps, fy * eps


def creep_forces(  # noqa: PLR0917 - the documented positional signature
    a_m: npt.ArrayLike,
    b_m: npt.ArrayLike,
    normal_force_n: npt.ArrayLike,
    creepage_x: npt.ArrayLike,
    creepage_y: npt.ArrayLike,
    spin_1pm: npt.ArrayLike,
    friction: float,
    shear_modulus_pa: float,
    poisson_ratio: float,
) -> CreepForces:
    """Shen-Hedrick-Elkins creep forces on the wheel (vectorized numpy; module docstring).

    Args:
        a_m: Semi-axis along x (m), >= 0 (> 0 where N > 0); all array arguments broadcast.
        b_m: Semi-axis along y (m), >= 0 (> 0 where N > 0).
        normal_force_n: Normal force N (N); <= 0 gives zero force (contact lost).
        creepage_x: Longitudinal creepage xi_x (-).
        creepage_y: Lateral creepage xi_y (-).
        spin_1pm: Spin creepage phi (1/m).
        friction: Friction coefficient mu (-), >= 0.
        shear_modulus_pa: Shear modulus G (Pa), > 0.
        poisson_ratio: Poisson ratio nu in [0, 0.5] (for the Kalker coefficients).

    Returns:
        CreepForces (fx_n, fy_n), |F| <= mu N.

    Raises:
        InputError: Non-finite input, negative semi-axis (or zero under load), negative friction,
            G not > 0, nu outside [0, 0.5].
    """
    a = finite_array("a_m", a_m, "finite semi-axes >= 0 (m)")
    b = finite_array("b_m", b_m, "finite semi-axes >= 0 (m)")
    N = finite_array("normal_force_n", normal_force_n, "finite normal forces (N)")
    cx = finite_array("creepage_x", creepage_x, "finite creepages (-)")
    cy = finite_array("creepage_y", creepage_y, "finite creepages (-)")
    phi = finite_array("spin_1pm", spin_1pm, "finite spin creepages (1/m)")
    mu = float(finite_array("friction", friction, "a finite friction coefficient >= 0"))
    if mu < 0.0:
        raise InputError("friction", friction, "a finite friction coefficient >= 0")
    G = float(finite_array("shear_modulus_pa", shear_modulus_pa, "a finite shear modulus > 0 (Pa)"))
    if G <= 0.0:
        raise InputError("shear_modulus_pa", shear_modulus_pa, "a finite shear modulus > 0 (Pa)")
    nu = float(finite_array("poisson_ratio", poisson_ratio, "a number in [0, 0.5]"))
    if not 0.0 <= nu <= 0.5:
        raise InputError("poisson_ratio", poisson_ratio, "a number in [0, 0.5]")
    a, b, N, cx, cy, phi = np.broadcast_arrays(a, b, N, cx, cy, phi)
    for name, v in (("a_m", a), ("b_m", b)):
        if np.any((v < 0.0) | ((v == 0.0) & (N > 0.0))):
            raise InputError(name, v, "semi-axes > 0 (m) under load, >= 0 where N <= 0")
    loaded = (N > 0.0) & (a > 0.0) & (b > 0.0)
    a_s = np.where(loaded, a, 1.0)
    b_s = np.where(loaded, b, 1.0)
    c11, c22, c23 = creepage_coefficients(a_s, b_s, nu)
    gab = G * a_s * b_s
    fx = -gab * c11 * cx
    fy = -gab * (c22 * cy + np.sqrt(a_s * b_s) * c23 * phi)
    f = np.hypot(fx, fy)
    limit = mu * np.where(loaded, N, 0.0)
    active = (f > 0.0) & (limit > 0.0)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        beta = np.where(active, f / np.where(active, limit, 1.0), 0.0)  # may be +inf
        sat = np.asarray(she_saturation(beta))  # F'/(mu N), 1 for beta >= 3 (and inf)
        eps = np.where(active, sat * limit / np.where(active, f, 1.0), 0.0)  # F'/F
    fx = np.where(loaded, fx * eps, 0.0)
    fy = np.where(loaded, fy * eps, 0.0)
    if fx.ndim == 0:
        return CreepForces(fx_n=float(fx), fy_n=float(fy))
    return CreepForces(fx_n=fx, fy_n=fy)
