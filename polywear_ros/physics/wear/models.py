"""The four wear models of seed Table 4-1 (BRR, KTH, USFD, Zobory) and their regimes.

Each model selects its regime by its own wear indicator, as Table 4-1 defines it:

- BRR: T gamma [N] (Eq. 4-1); wear rate in m^2 per m rolled, times the wheel diameter D.
- KTH: local contact pressure p_z [Pa] against 0.8 H and sliding velocity s [m/s].
- USFD: T gamma / A [N/m^2] (globally) or tau xi [N/m^2] (locally, Eq. 4-17).
- Zobory: energy flow density E_dot [W/m^2] = V T gamma / A (Eq. 4-25/4-26) or V tau xi
  (Eq. 4-27).

The scalar kernels (``brr_area_rate_kernel`` ...) are numba functions shared by the global and local
wear code; the public wrappers validate their input. With ``regimes=False`` every model uses its
mild coefficient everywhere, which is the uniform expression of seed Table 4-2.

Regime boundaries of Table 4-1, with the convention at equality taken from the table's signs
(``<`` for the lower regime, ``<=``/``>`` as printed):
BRR mild Tgamma < 100 N, plateau 100 <= Tgamma <= 200 N, severe above; USFD mild I < 10.4e6,
severe 10.4e6 <= I <= 77.2e6, catastrophic above; Zobory mild E_dot < 4e6 W/m^2, severe otherwise;
KTH catastrophic p_z >= 0.8 H, else severe for 0.2 <= s <= 0.7 m/s, else mild.
"""

from __future__ import annotations

import numba
import numpy as np

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import nonnegative_float
from polywear_ros.physics.wear.parameters import (
    P_BRR_K,
    P_BRR_OFFSET,
    P_BRR_PLATEAU,
    P_BRR_SLOPE,
    P_BRR_T1,
    P_BRR_T2,
    P_KTH_K1,
    P_KTH_K2,
    P_KTH_K3,
    P_KTH_P_RATIO,
    P_KTH_S_HI,
    P_KTH_S_LO,
    P_USFD_I1,
    P_USFD_I2,
    P_USFD_K,
    P_USFD_OFFSET,
    P_USFD_SEVERE,
    P_USFD_SLOPE,
    P_ZOB_E,
    P_ZOB_K1,
    P_ZOB_K2,
    WearParameters,
)

__all__ = [
    "GLOBAL_MODELS",
    "LOCAL_MODELS",
    "METHODS",
    "MODELS",
    "brr_area_rate_kernel",
    "brr_regime",
    "brr_wear_rate",
    "check_model",
    "kth_coefficient_kernel",
    "kth_regime",
    "kth_wear_coefficient",
    "model_code",
    "usfd_rate_kernel",
    "usfd_regime",
    "usfd_wear_rate",
    "zobory_coefficient_kernel",
    "zobory_regime",
    "zobory_wear_coefficient",
    "zobory_wear_rate",
]

#: Model names accepted everywhere.
MODELS = ("brr", "kth", "usfd", "zobory")
#: Application methods of seed section 4.2.3.
METHODS = ("global", "local")
#: Models the seed defines globally (Table 4-2; KTH global is excluded in 4.2.3.2).
GLOBAL_MODELS = ("brr", "usfd", "zobory")
#: Models the seed defines locally (Table 4-2; BRR "can only be used globally", 4.2.3.1).
LOCAL_MODELS = ("kth", "usfd", "zobory")

MODEL_BRR = 0
MODEL_KTH = 1
MODEL_USFD = 2
MODEL_ZOBORY = 3

_DEFAULT = WearParameters()


def check_model(model: str, method: str) -> str:
    """Validate a (model, method) pair against seed Table 4-2.

    Args:
        model: One of ``MODELS`` (case-insensitive).
        method: ``"global"`` or ``"local"``.

    Returns:
        The lower-case model name.

    Raises:
        InputError: For an unknown model or method, or a combination the seed does not define
            (BRR local, KTH global); the message lists the allowed values.
    """
    if not isinstance(method, str) or method.lower() not in METHODS:
        raise InputError("method", method, f"one of {list(METHODS)}")
    if not isinstance(model, str) or model.lower() not in MODELS:
        raise InputError("model", model, f"one of {list(MODELS)}")
    name, kind = model.lower(), method.lower()
    allowed = GLOBAL_MODELS if kind == "global" else LOCAL_MODELS
    if name not in allowed:
        raise InputError(
            "model",
            model,
            f"one of {list(allowed)} for the {kind} method (seed Table 4-2: BRR is global only, "
            "KTH local only)",
        )
    return name


def model_code(model: str, method: str) -> int:
    """Integer code of a model for the numba kernels (after :func:`check_model`).

    Args:
        model: Model name.
        method: ``"global"`` or ``"local"``.

    Returns:
        0 BRR, 1 KTH, 2 USFD, 3 Zobory.
    """
    return MODELS.index(check_model(model, method))


def _params(parameters: WearParameters | None) -> np.ndarray:
    return (parameters or _DEFAULT).to_array()


# --------------------------------------------------------------------------------- kernels
# The *_kernel functions are the numba scalar kernels of Table 4-1: no validation (they run per
# contact element inside the wear kernels of local.py and global_.py); the validated public
# functions below call them.


@numba.njit(cache=True)
def brr_area_rate_kernel(t_gamma: float, p: np.ndarray, regimes: bool) -> float:
    """BRR wear rate times the wheel diameter, W_BRR * D [m^2], Table 4-1 (>= 0)."""
    if not regimes or t_gamma < p[P_BRR_T1]:
        return float(p[P_BRR_K] * t_gamma)
    if t_gamma <= p[P_BRR_T2]:
        return float(p[P_BRR_PLATEAU])
    return float(max(0.0, p[P_BRR_SLOPE] * t_gamma + p[P_BRR_OFFSET]))


@numba.njit(cache=True)
def usfd_rate_kernel(index: float, p: np.ndarray, regimes: bool) -> float:
    """USFD wear rate [kg/(m m^2)] at wear index T gamma/A or tau xi [N/m^2], Table 4-1."""
    if not regimes or index < p[P_USFD_I1]:
        return float(p[P_USFD_K] * index)
    if index <= p[P_USFD_I2]:
        return float(p[P_USFD_SEVERE])
    return float(max(0.0, p[P_USFD_SLOPE] * index + p[P_USFD_OFFSET]))


@numba.njit(cache=True)
def zobory_coefficient_kernel(e_dot: float, p: np.ndarray, regimes: bool) -> float:
    """Zobory wear coefficient [kg/(N m)] at energy flow density E_dot [W/m^2], Table 4-1."""
    if not regimes or e_dot < p[P_ZOB_E]:
        return float(p[P_ZOB_K1])
    return float(p[P_ZOB_K2])


@numba.njit(cache=True)
def kth_coefficient_kernel(
    pressure: float, sliding_velocity: float, hardness: float, p: np.ndarray, regimes: bool
) -> float:
    """KTH wear coefficient [-] at contact pressure [Pa] and sliding velocity [m/s], Table 4-1."""
    if not regimes:
        return float(p[P_KTH_K1])
    if pressure >= p[P_KTH_P_RATIO] * hardness:
        return float(p[P_KTH_K3])
    if p[P_KTH_S_LO] <= sliding_velocity <= p[P_KTH_S_HI]:
        return float(p[P_KTH_K2])
    return float(p[P_KTH_K1])


# --------------------------------------------------------------------------- public wrappers


def brr_wear_rate(
    t_gamma_n: float,
    wheel_diameter_m: float,
    parameters: WearParameters | None = None,
    *,
    regimes: bool = True,
) -> float:
    """BRR wear rate, area lost per distance rolled (seed Table 4-1, Eq. 4-3).

    Args:
        t_gamma_n: Wear index T gamma = |Tx gx| + |Ty gy| + |M phi| [N] (Eq. 4-1), >= 0.
        wheel_diameter_m: Wheel diameter D [m], > 0.
        parameters: Model constants (defaults: seed Table 4-1).
        regimes: Apply the three regimes of Table 4-1 (False: mild line everywhere).

    Returns:
        Wear rate [m^2/m], >= 0.

    Raises:
        InputError: For a negative or non-finite index or a diameter <= 0.
    """
    tg = nonnegative_float("t_gamma_n", t_gamma_n)
    d = nonnegative_float("wheel_diameter_m", wheel_diameter_m)
    if d <= 0:
        raise InputError("wheel_diameter_m", wheel_diameter_m, "a finite number > 0")
    return float(brr_area_rate_kernel(tg, _params(parameters), regimes)) / d


def brr_regime(t_gamma_n: float, parameters: WearParameters | None = None) -> str:
    """BRR regime at T gamma (seed Table 4-1).

    Args:
        t_gamma_n: T gamma [N], >= 0.
        parameters: Model constants.

    Returns:
        ``"mild"`` (< 100 N), ``"severe"`` (100..200 N, constant) or ``"catastrophic"``.
    """
    p = parameters or _DEFAULT
    tg = nonnegative_float("t_gamma_n", t_gamma_n)
    if tg < p.brr_t1_n:
        return "mild"
    return "severe" if tg <= p.brr_t2_n else "catastrophic"


def usfd_wear_rate(
    wear_index_pa: float, parameters: WearParameters | None = None, *, regimes: bool = True
) -> float:
    """USFD wear rate, mass lost per distance rolled per contact area (Table 4-1, Eq. 4-4).

    The severe constant is 55.0e-3 kg/(m m^2) (the seed prints 55.0e-9) and the catastrophic
    line is the published 61.9 I - 4778.7 ug/(m mm^2) (I in N/mm^2) in SI units, clamped at 0.

    Args:
        wear_index_pa: T gamma / A (global) or tau xi (local) [N/m^2], >= 0.
        parameters: Model constants.
        regimes: Apply the three regimes (False: mild line everywhere).

    Returns:
        Wear rate [kg/(m m^2)], >= 0.
    """
    return float(
        usfd_rate_kernel(
            nonnegative_float("wear_index_pa", wear_index_pa), _params(parameters), regimes
        )
    )


def usfd_regime(wear_index_pa: float, parameters: WearParameters | None = None) -> str:
    """USFD regime at the wear index T gamma / A [N/m^2] (seed Table 4-1).

    Args:
        wear_index_pa: T gamma / A [N/m^2], >= 0.
        parameters: Model constants.

    Returns:
        ``"mild"``, ``"severe"`` or ``"catastrophic"``.
    """
    p = parameters or _DEFAULT
    x = nonnegative_float("wear_index_pa", wear_index_pa)
    if x < p.usfd_i1_pa:
        return "mild"
    return "severe" if x <= p.usfd_i2_pa else "catastrophic"


def zobory_wear_coefficient(
    energy_flow_wpm2: float, parameters: WearParameters | None = None, *, regimes: bool = True
) -> float:
    """Zobory wear coefficient K_Zobory at an energy flow density (seed Table 4-1).

    Args:
        energy_flow_wpm2: E_dot [W/m^2 = N m/(s m^2)], >= 0.
        parameters: Model constants.
        regimes: Apply the two regimes (False: mild coefficient).

    Returns:
        K_Zobory [kg/(N m)].
    """
    e = nonnegative_float("energy_flow_wpm2", energy_flow_wpm2)
    return float(zobory_coefficient_kernel(e, _params(parameters), regimes))


def zobory_wear_rate(
    energy_flow_wpm2: float, parameters: WearParameters | None = None, *, regimes: bool = True
) -> float:
    """Zobory wear rate K_Zobory * E_dot (seed Table 4-1, Eq. 4-5).

    Args:
        energy_flow_wpm2: E_dot [W/m^2], >= 0.
        parameters: Model constants.
        regimes: Apply the two regimes.

    Returns:
        Wear rate [kg/(s m^2)].
    """
    e = nonnegative_float("energy_flow_wpm2", energy_flow_wpm2)
    return e * float(zobory_coefficient_kernel(e, _params(parameters), regimes))


def zobory_regime(energy_flow_wpm2: float, parameters: WearParameters | None = None) -> str:
    """Zobory regime at an energy flow density (seed Table 4-1, boundary read as 4e6 W/m^2).

    Args:
        energy_flow_wpm2: E_dot [W/m^2], >= 0.
        parameters: Model constants.

    Returns:
        ``"mild"`` or ``"severe"``.
    """
    p = parameters or _DEFAULT
    e = nonnegative_float("energy_flow_wpm2", energy_flow_wpm2)
    return "mild" if e < p.zobory_e_boundary_wpm2 else "severe"


def kth_wear_coefficient(
    pressure_pa: float,
    sliding_velocity_mps: float,
    hardness_pa: float,
    parameters: WearParameters | None = None,
    *,
    regimes: bool = True,
) -> float:
    """KTH (Archard) wear coefficient from the wear map of seed Table 4-1.

    Args:
        pressure_pa: Contact pressure p_z [Pa], >= 0.
        sliding_velocity_mps: Sliding velocity s [m/s], >= 0.
        hardness_pa: Material hardness H [Pa], > 0.
        parameters: Model constants.
        regimes: Apply the wear map (False: mild coefficient).

    Returns:
        K_KTH [-].
    """
    pz = nonnegative_float("pressure_pa", pressure_pa)
    s = nonnegative_float("sliding_velocity_mps", sliding_velocity_mps)
    h = nonnegative_float("hardness_pa", hardness_pa)
    if h <= 0:
        raise InputError("hardness_pa", hardness_pa, "a finite number > 0")
    return float(kth_coefficient_kernel(pz, s, h, _params(parameters), regimes))


def kth_regime(
    pressure_pa: float,
    sliding_velocity_mps: float,
    hardness_pa: float,
    parameters: WearParameters | None = None,
) -> str:
    """KTH regime (seed Table 4-1).

    Args:
        pressure_pa: Contact pressure p_z [Pa].
        sliding_velocity_mps: Sliding velocity s [m/s].
        hardness_pa: Hardness H [Pa].
        parameters: Model constants.

    Returns:
        ``"mild"``, ``"severe"`` (0.2 <= s <= 0.7 m/s) or ``"catastrophic"`` (p_z >= 0.8 H).
    """
    p = parameters or _DEFAULT
    kth_wear_coefficient(pressure_pa, sliding_velocity_mps, hardness_pa, p)  # validates
    if float(pressure_pa) >= p.kth_pressure_ratio * float(hardness_pa):
        return "catastrophic"
    if p.kth_sliding_low_mps <= float(sliding_velocity_mps) <= p.kth_sliding_high_mps:
        return "severe"
    return "mild"
