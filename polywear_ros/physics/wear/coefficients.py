"""Equivalent wear coefficients K* (global) and K# (local) of seed Table 4-2.

With them every model takes the uniform form H = K* T gamma (global, Eq. 4-7, 4-21, 4-31) or
h(x, y) = K# tau(x, y) xi(x, y) (local, Eq. 4-15, 4-22, 4-32), so the ratio of two models' wear
depths is the ratio of their coefficients (seed Table 4-3, 4-4).
"""

from __future__ import annotations

import math

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import positive_float
from polywear_ros.physics.wear.models import check_model
from polywear_ros.physics.wear.parameters import WearParameters

__all__ = ["equivalent_coefficient", "mild_coefficient"]


def mild_coefficient(model: str, parameters: WearParameters | None = None) -> float:
    """The original mild-regime wear coefficient of a model (seed Table 4-1 / 4-3).

    Args:
        model: ``"brr"`` [m^2/N], ``"kth"`` [-], ``"usfd"`` or ``"zobory"`` [kg/(N m)].
        parameters: Model constants (defaults: seed Table 4-1).

    Returns:
        K_BRR, K_KTH, K_USFD or K_Zobory in the unit given above.

    Raises:
        InputError: For an unknown model.
    """
    p = parameters or WearParameters()
    table = {
        "brr": p.brr_k_mild_m2pn,
        "kth": p.kth_k_mild,
        "usfd": p.usfd_k_mild_kgpnm,
        "zobory": p.zobory_k_mild_kgpnm,
    }
    if not isinstance(model, str) or model.lower() not in table:
        raise InputError("model", model, f"one of {list(table)}")
    return table[model.lower()]


def equivalent_coefficient(  # noqa: PLR0917
    model: str,
    method: str,
    a_m: float,
    b_m: float,
    elements: int,
    friction: float,
    hardness_pa: float,
    density_kgpm3: float,
    *,
    parameters: WearParameters | None = None,
    wear_coefficient: float | None = None,
) -> float:
    """Equivalent wear coefficient of seed Table 4-2.

    Global [m/N]: K*_BRR = pi K_BRR / (2 b) (Eq. 4-6), K*_USFD = 2 K_USFD / (pi b rho)
    (Eq. 4-18), K*_Zobory = 2 K_Zobory / (pi b rho) (Eq. 4-28).
    Local [m^3/N]: K#_KTH = 2 a K_KTH / (m mu H) (Eq. 4-14), K#_USFD = 2 a K_USFD / (m rho)
    (Eq. 4-20), K#_Zobory = 2 a K_Zobory / (m rho) (Eq. 4-30).

    Args:
        model: ``"brr"``, ``"kth"``, ``"usfd"`` or ``"zobory"``.
        method: ``"global"`` or ``"local"``.
        a_m: Longitudinal semi-axis a of the contact ellipse [m], > 0.
        b_m: Lateral semi-axis b [m], > 0.
        elements: Number of longitudinal elements m (local method) [-], >= 1.
        friction: Friction coefficient mu [-], > 0 (KTH local).
        hardness_pa: Material hardness H [Pa], > 0 (KTH local).
        density_kgpm3: Wheel material density rho [kg/m^3], > 0 (USFD, Zobory).
        parameters: Model constants; their mild coefficient is used (Table 4-3).
        wear_coefficient: Original coefficient to use instead of the mild one (e.g. a severe
            KTH or Zobory coefficient), in the model's unit of Table 4-1.

    Returns:
        K* [m/N] for ``"global"``, K# [m^3/N] for ``"local"``.

    Raises:
        InputError: For an unknown model or method (the message lists the allowed ones), a
            combination the seed does not define (BRR local, KTH global) or a bad number.
    """
    name = check_model(model, method)
    kind = method.lower()
    a = positive_float("a_m", a_m)
    b = positive_float("b_m", b_m)
    if isinstance(elements, bool) or not isinstance(elements, int) or elements < 1:
        raise InputError("elements", elements, "an integer >= 1")
    mu = positive_float("friction", friction)
    hardness = positive_float("hardness_pa", hardness_pa)
    rho = positive_float("density_kgpm3", density_kgpm3)
    if wear_coefficient is None:
        k = mild_coefficient(name, parameters)
    else:
        k = positive_float("wear_coefficient", wear_coefficient)
    if kind == "global":
        if name == "brr":
            return math.pi * k / (2.0 * b)
        return 2.0 * k / (math.pi * b * rho)
    if name == "kth":
        return 2.0 * a * k / (elements * mu * hardness)
    return 2.0 * a * k / (elements * rho)
