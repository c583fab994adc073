"""Global wear: wear depth of one contact passage, H = K* T gamma (seed Eq. 4-1, Table 4-2).

The depth comes from the global contact parameters (Eq. 4-6, 4-18, 4-28). The regimes of
Table 4-1 are selected by each model's own indicator: T gamma for BRR, T gamma / A for USFD and
E_dot = V T gamma / A for Zobory (A = pi a b). In the mild regime the result is exactly
K* T gamma with K* of :func:`polywear_ros.physics.wear.coefficients.equivalent_coefficient`. KTH is
not
defined globally in the seed (4.2.3.2: the global sliding distance cannot hold the spin), so it
is refused.
"""

from __future__ import annotations

import math

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import finite_float
from polywear_ros.physics.wear.models import (
    brr_area_rate_kernel,
    check_model,
    usfd_rate_kernel,
    zobory_coefficient_kernel,
)
from polywear_ros.physics.wear.parameters import DEFAULT_DENSITY_KGPM3, WearParameters

__all__ = ["global_wear_depth", "global_wear_index"]


def global_wear_index(  # noqa: PLR0917
    fx_n: float,
    fy_n: float,
    mz_nm: float,
    creepage_x: float,
    creepage_y: float,
    spin_1pm: float,
) -> float:
    """Global wear index T gamma = |Tx gx| + |Ty gy| + |M phi| (seed Eq. 4-1).

    Args:
        fx_n: Longitudinal tangential force T_x [N].
        fy_n: Lateral tangential force T_y [N].
        mz_nm: Spin moment M [N m].
        creepage_x: Longitudinal creepage gamma_x [-].
        creepage_y: Lateral creepage gamma_y [-].
        spin_1pm: Spin creepage phi [1/m].

    Returns:
        T gamma [N] (frictional power over speed), >= 0.

    Raises:
        InputError: For a non-finite argument.
    """
    return (
        abs(finite_float("fx_n", fx_n) * finite_float("creepage_x", creepage_x))
        + abs(finite_float("fy_n", fy_n) * finite_float("creepage_y", creepage_y))
        + abs(finite_float("mz_nm", mz_nm) * finite_float("spin_1pm", spin_1pm))
    )


def global_wear_depth(  # noqa: PLR0917
    model: str,
    fx_n: float,
    fy_n: float,
    mz_nm: float,
    creepage_x: float,
    creepage_y: float,
    spin_1pm: float,
    a_m: float,
    b_m: float,
    speed_mps: float,
    density_kgpm3: float = DEFAULT_DENSITY_KGPM3,
    *,
    parameters: WearParameters | None = None,
    regimes: bool = True,
) -> float:
    """Instantaneous wear depth of one contact passage by a global method (seed Table 4-2).

    BRR: H = W_BRR pi D / (2 b) with W_BRR D from Table 4-1 (Eq. 4-6).
    USFD: H = W_USFD(T gamma / A) 2 a / rho (Eq. 4-18).
    Zobory: H = K_Zobory(E_dot) (T gamma / A) 2 a / rho with E_dot = V T gamma / A (Eq. 4-28).

    Args:
        model: ``"brr"``, ``"usfd"`` or ``"zobory"``.
        fx_n: Longitudinal creep force [N] (sign irrelevant, Eq. 4-1 uses magnitudes).
        fy_n: Lateral creep force [N].
        mz_nm: Spin moment [N m].
        creepage_x: Longitudinal creepage [-].
        creepage_y: Lateral creepage [-].
        spin_1pm: Spin creepage [1/m].
        a_m: Longitudinal semi-axis of the contact ellipse [m], > 0 (any value if T gamma = 0).
        b_m: Lateral semi-axis [m], > 0 (any value if T gamma = 0).
        speed_mps: Rolling speed V [m/s], > 0 (selects the Zobory regime through E_dot).
        density_kgpm3: Wheel material density [kg/m^3], > 0.
        parameters: Model constants (defaults: seed Table 4-1 with the unit notes).
        regimes: Apply the regimes of Table 4-1 (False: mild coefficient, exactly K* T gamma).

    Returns:
        Wear depth H [m], >= 0.

    Raises:
        InputError: For an unknown model, KTH (not global in the seed), or bad numbers.
    """
    name = check_model(model, "global")
    t_gamma = global_wear_index(fx_n, fy_n, mz_nm, creepage_x, creepage_y, spin_1pm)
    speed = finite_float("speed_mps", speed_mps)
    if speed <= 0:
        raise InputError("speed_mps", speed_mps, "a finite speed > 0 m/s")
    rho = finite_float("density_kgpm3", density_kgpm3)
    if rho <= 0:
        raise InputError("density_kgpm3", density_kgpm3, "a finite number > 0")
    a = finite_float("a_m", a_m)
    b = finite_float("b_m", b_m)
    if t_gamma == 0.0:
        return 0.0
    if a <= 0:
        raise InputError("a_m", a_m, "a semi-axis > 0 m where the contact transmits force")
    if b <= 0:
        raise InputError("b_m", b_m, "a semi-axis > 0 m where the contact transmits force")
    p = (parameters or WearParameters()).to_array()
    if name == "brr":
        return math.pi * float(brr_area_rate_kernel(t_gamma, p, regimes)) / (2.0 * b)
    index = t_gamma / (math.pi * a * b)
    if name == "usfd":
        return float(usfd_rate_kernel(index, p, regimes)) * 2.0 * a / rho
    k = float(zobory_coefficient_kernel(speed * index, p, regimes))
    return k * index * 2.0 * a / rho
