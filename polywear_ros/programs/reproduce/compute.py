"""Computations behind the reproduce entries (pure functions calling the library).

Each function computes one seed result from the project's models; the entries of
:mod:`polywear_ros.programs.reproduce.entries` call them with their short (CI) or full settings.
The sensitivity runs of the disagreements (docs/decisions.md D53-D56) are in
:mod:`polywear_ros.programs.reproduce.sensitivity`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.core.paths import REPO_ROOT
from polywear_ros.physics.dynamics.registry import DynamicsModel

if TYPE_CHECKING:
    from polywear_ros.programs.prediction.operating import OperatingProfile

__all__ = [
    "CURVE_MAX_CANT_M",
    "CURVE_TRACTION_TORQUE_NM",
    "WEAR_COMBINATIONS",
    "DynamicWear",
    "config_model",
    "curve_operating_profile",
    "dynamic_wear",
    "frf_peak_hz",
    "linear_runout_thresholds",
    "order_growth_db_per_1000km",
    "order_wear_frf",
    "p2_two_dof_hz",
]

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]
V70 = 70.0 / 3.6

#: (wear model, method) of seed Table 4-4, in its column order (Zobory local is the reference).
WEAR_COMBINATIONS = (
    ("brr", "global"),
    ("usfd", "global"),
    ("zobory", "global"),
    ("kth", "local"),
    ("usfd", "local"),
    ("zobory", "local"),
)


@functools.lru_cache(maxsize=16)
def config_model(name: str) -> DynamicsModel:
    """The dynamics model of ``config/<name>`` (cached per process; models are immutable).

    Args:
        name: File name in config/ (e.g. ``"wheelset_table3_1.yaml"``).

    Returns:
        The model.
    """
    from polywear_ros.physics.dynamics import load_model  # noqa: PLC0415 - numba on demand

    return load_model(REPO_ROOT / "config" / name)


def frf_peak_hz(
    model: DynamicsModel,
    speed_mps: float,
    frequencies_hz: npt.ArrayLike,
    excitation: str = "rail_vertical",
    wheel: int = 0,
) -> tuple[float, FloatArray, FloatArray]:
    """Frequency of the largest |normal force / excitation| (the P2 or P1 peak).

    Args:
        model: Dynamics model.
        speed_mps: V (m/s).
        frequencies_hz: Frequencies (Hz), increasing.
        excitation: ``"rail_vertical"`` or ``"oor"``.
        wheel: Wheel index.

    Returns:
        (peak Hz, frequencies Hz, |N / input| N/m).
    """
    from polywear_ros.physics.dynamics import frequency_response  # noqa: PLC0415

    f = np.asarray(frequencies_hz, dtype=np.float64)
    h = frequency_response(model, speed_mps, f, excitation, ["normal_force"])["normal_force"]
    amp = np.abs(h[wheel])
    return float(f[int(np.argmax(amp))]), f, amp


def p2_two_dof_hz(model: DynamicsModel, hertz_factor: float = 1.0) -> float:
    """P2 of the wheelset/sleeper 2-DOF system with the Hertz springs scaled (plain numpy).

    The lower eigenfrequency of wheelset mass on (2 primary springs) and (2 Hertz springs in
    series with the sleeper on the ballast); ``hertz_factor`` = inf gives seed Eq. 3-4's rigid
    contact, sqrt(k_b / (m_w + m_s)) / (2 pi) when the primary springs are negligible.

    Args:
        model: A ``wheelset_cosleeper`` model (``wheelset.mass_kg``, ``sleeper.mass_kg``,
            ``primary.kz_npm``, ``ballast.kz_npm``, the contact curvatures).
        hertz_factor: Factor on the linearized Hertz stiffness (> 0; inf: rigid contact).

    Returns:
        The frequency (Hz).

    Raises:
        InputError: ``hertz_factor`` is not > 0.
    """
    from polywear_ros.physics.contact.hertz import normal_stiffness  # noqa: PLC0415

    if not hertz_factor > 0:
        raise InputError("hertz_factor", hertz_factor, "a factor > 0 (inf: rigid contact)")
    q = model.parameters
    m_w, m_s = q["wheelset.mass_kg"], q["sleeper.mass_kg"]
    k_p, k_b = 2 * q["primary.kz_npm"], q["ballast.kz_npm"]
    if math.isinf(hertz_factor):  # one body on the primary springs and the ballast
        return float(math.sqrt((k_p + k_b) / (m_w + m_s)) / (2 * math.pi))
    n0 = m_w * 9.81 / 2 + q["primary.preload_n"]
    curv_a = 1 / (2 * q["wheelset.radius_m"])
    curv_b = 0.5 * (
        1 / q["contact.rail_crown_radius_m"] + 1 / q["contact.wheel_transverse_radius_m"]
    )
    e, nu = q["contact.youngs_modulus_pa"], q["contact.poisson_ratio"]
    k_h = hertz_factor * 2 * normal_stiffness(n0, curv_a, curv_b, e, nu)
    k = np.array([[k_p + k_h, -k_h], [-k_h, k_h + k_b]])
    w2 = np.linalg.eigvals(np.linalg.solve(np.diag([m_w, m_s]), k)).real
    return float(math.sqrt(w2.min()) / (2 * math.pi))


def _wear_one(  # noqa: PLR0917 - private, positional like the state it evaluates
    model: DynamicsModel,
    combination: tuple[str, str],
    speed_mps: float,
    point: FloatArray,
    nx: int,
    regimes: bool = True,
) -> float:
    """Wear depth per passage (m) of one contact state (N, xi_x, xi_y, spin), FASTSIM + model."""
    from polywear_ros.physics.contact import fastsim  # noqa: PLC0415
    from polywear_ros.physics.wear.global_ import global_wear_depth  # noqa: PLC0415
    from polywear_ros.physics.wear.local import local_wear_depth  # noqa: PLC0415

    q = model.parameters
    e, nu = q["contact.youngs_modulus_pa"], q["contact.poisson_ratio"]
    g = e / (2 * (1 + nu))
    mu = q["contact.friction"]
    n, gx, gy, phi = (float(v) for v in point)
    a, b = model.contact.patch(n)
    patch = fastsim.solve(a, b, n, gx, gy, phi, mu, g, nu, nx=nx, ny=nx)
    name, method = combination
    if method == "global":
        return global_wear_depth(
            name,
            patch.fx_n,
            patch.fy_n,
            patch.mz_nm,
            gx,
            gy,
            phi,
            a,
            b,
            speed_mps,
            regimes=regimes,
        )
    return local_wear_depth(patch, name, speed_mps, regimes=regimes)


@dataclass(frozen=True)
class DynamicWear:
    """Mean and fluctuation of the instantaneous wear of one wheel (linearized, seed 4.3.1.1).

    Attributes:
        combination: (wear model, method).
        mean_m: Wear per passage at the static equilibrium (m), the mean of a small-amplitude run.
        frf: Wear FRF per order or frequency (m of wear per m of excitation), complex.
    """

    combination: tuple[str, str]
    mean_m: float
    frf: ComplexArray


def dynamic_wear(
    model: DynamicsModel,
    speed_mps: float,
    frequencies_hz: npt.ArrayLike,
    excitation: str = "rail_vertical",
    *,
    wheel: str = "1L",
    combinations: Sequence[tuple[str, str]] = WEAR_COMBINATIONS,
    nx: int = 50,
    regimes: bool = True,
) -> list[DynamicWear]:
    """Linearized instantaneous wear of the six seed wear models in a dynamic run (Table 4-4).

    As :func:`polywear_ros.programs.prediction.studies.local_wear_frf` (the dynamics' FRFs of
    N and the creepages times the wear gradient at the static equilibrium, central differences
    N +- 0.1 %, creepages +- 1e-6, spin +- 1e-4 1/m) for the global methods too: each state is
    solved by FASTSIM (G = E / 2 (1 + nu), nx = ny elements) and its wear is
    :func:`polywear_ros.physics.wear.global_.global_wear_depth` or
    :func:`polywear_ros.physics.wear.local.local_wear_depth` (regimes on).

    Args:
        model: Dynamics model.
        speed_mps: V (m/s).
        frequencies_hz: Frequencies (Hz).
        excitation: ``"rail_vertical"`` or ``"oor"``.
        wheel: Wheel id (seed chapter 4: the locomotive's 1L).
        combinations: (model, method) pairs.
        nx: FASTSIM elements per direction.
        regimes: Apply the wear regimes of seed Table 4-1 (off: the mild coefficients).

    Returns:
        One :class:`DynamicWear` per combination.
    """
    from polywear_ros.physics.dynamics import frequency_response  # noqa: PLC0415
    from polywear_ros.physics.dynamics.linearize import evaluate, static_equilibrium  # noqa: PLC0415
    from polywear_ros.physics.dynamics.wheel_rail import (  # noqa: PLC0415
        D_N,
        D_SPIN,
        D_XI_X,
        D_XI_Y,
        WHEEL_DIAG,
    )

    f = np.asarray(frequencies_hz, dtype=np.float64)
    w = tuple(model.wheel_ids).index(wheel)
    p = model.linearization_vector(model.parameter_vector(speed_mps, 0.0, None))
    _, diag = evaluate(model, p, static_equilibrium(model, p), None, None)
    k = w * WHEEL_DIAG
    x0 = np.array([diag[k + D_N], diag[k + D_XI_X], diag[k + D_XI_Y], diag[k + D_SPIN]])
    steps = np.array([1e-3 * max(x0[0], 1.0), 1e-6, 1e-6, 1e-4])
    names = ["normal_force", "creepage_longitudinal", "creepage_lateral", "spin"]
    r = frequency_response(model, speed_mps, f, excitation, names)
    out = []
    for combo in combinations:
        mean = _wear_one(model, combo, speed_mps, x0, nx, regimes)
        grad = np.empty(4)
        for i in range(4):
            up, down = x0.copy(), x0.copy()
            up[i] += steps[i]
            down[i] -= steps[i]
            diff = _wear_one(model, combo, speed_mps, up, nx, regimes) - _wear_one(
                model, combo, speed_mps, down, nx, regimes
            )
            grad[i] = diff / (2 * steps[i])
        h = sum(grad[i] * r[n][w] for i, n in enumerate(names))
        out.append(DynamicWear(combo, float(mean), np.asarray(h, dtype=np.complex128)))
    return out


def order_wear_frf(
    model: DynamicsModel,
    speed_mps: float,
    max_order: int,
    excitation: str = "oor",
    *,
    wheel: str | None = None,
    wear_model: str = "kth",
) -> ComplexArray:
    """The local-wear FRF per order 1..max_order (the library's ``order_frf``, cached model).

    Args:
        model: Dynamics model.
        speed_mps: V (m/s).
        max_order: Highest order.
        excitation: ``"oor"`` or ``"rail_vertical"``.
        wheel: Wheel id (None: the first).
        wear_model: Local wear model (``kth``, ``usfd``, ``zobory``).

    Returns:
        H_O, complex, ``(max_order,)``.
    """
    from polywear_ros.programs.prediction.studies import order_frf  # noqa: PLC0415
    from polywear_ros.programs.prediction.wear_run import WearSettings  # noqa: PLC0415

    return order_frf(
        model, speed_mps, max_order, excitation, wheel=wheel, wear=WearSettings(model=wear_model)
    )


def order_growth_db_per_1000km(h_per_passage: complex, circumference_m: float) -> float:
    """Level change of one OOR order per 1000 km from its wear FRF per passage (dB).

    One passage changes the order's coefficient c to (1 - H) c (the predictor's update with
    k = 1, Eq. 3-3); over 1e6 m / C passages the level changes by
    20 log10 |1 - H| x 1e6 / C.

    Args:
        h_per_passage: H_O (m of wear per passage per m of OOR), complex.
        circumference_m: C (m).

    Returns:
        dB per 1000 km (> 0: grows).
    """
    h = complex(h_per_passage)
    per_pass = 0.5 * math.log1p(-2.0 * h.real + abs(h) ** 2) * 20.0 / math.log(10.0)
    return per_pass * 1e6 / circumference_m


def linear_runout_thresholds(
    model: DynamicsModel,
    speed_mps: float,
    orders: Sequence[int],
    *,
    static_force_n: float | None = None,
    max_force_n: float = 200e3,
    min_force_n: float = 49e3,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Run-outs at which the linearized wheel force of a harmonic OOR reaches the force limits.

    With the OOR dr = (r / 2) sin(O theta) on every wheel (the effects map's input) the force of
    each wheel is N0 + |H_N(f_O)| r / 2 sin(...), H_N the normal-force FRF to the OOR at
    f_O = V O / C (linearization about the round wheel, no sleeper passing); the worst wheel
    reaches ``max_force_n`` at r = 2 (F_max - N0) / |H| and ``min_force_n`` at
    r = 2 (N0 - F_min) / |H|.

    Args:
        model: Dynamics model (the locomotive).
        speed_mps: V (m/s).
        orders: OOR orders.
        static_force_n: N0 (default: the model's static wheel load).
        max_force_n: Upper limit (N, seed 5.4.4: 200 kN).
        min_force_n: Lower limit (N, 49 kN).

    Returns:
        (run-out at the upper limit m, at the lower limit m, max |H| N/m), per order.
    """
    from polywear_ros.physics.dynamics import frequency_response  # noqa: PLC0415

    o = np.asarray(orders, dtype=np.float64)
    circ = 2 * math.pi * float(model.parameters["wheelset.radius_m"])
    h = frequency_response(model, speed_mps, speed_mps * o / circ, "oor", ["normal_force"])
    amp = np.abs(h["normal_force"]).max(axis=0)
    n0 = float(model.static_normal_force_n) if static_force_n is None else float(static_force_n)
    return 2 * (max_force_n - n0) / amp, 2 * (n0 - min_force_n) / amp, amp


CURVE_TRACTION_TORQUE_NM = 822.0
"""Extra traction torque per axle of the chapter 6 curve cases (N m): r0 mu (N_L - N_R), the
torque that balances the curve's load transfer (docs/decisions.md D11; the seed's "powered
wheelset with high traction torque", 6.4.2)."""

CURVE_MAX_CANT_M = 0.150
"""Largest cant of the Figure 6-12 curves (m). The seed gives no cant; the curves take the
equilibrium cant 2 b0 V^2 / (g R) at 70 km/h up to 150 mm, the usual maximum of a ballasted
mixed-traffic line (assumption: EN 13803 allows 160 mm; 150 mm is the common design limit)."""


def curve_operating_profile(
    model: DynamicsModel, radius_m: float | None, length_m: float, *, speed_mps: float = V70
) -> OperatingProfile:
    """The operating profile of one Figure 6-12 scenario: a curve and the 822 N m torque.

    One section of radius R from the run start (the single wheelset has no transition,
    D52), cant min(2 b0 V^2 / (g R), :data:`CURVE_MAX_CANT_M`) (zero unbalanced lateral
    acceleration up to the cap) and :data:`CURVE_TRACTION_TORQUE_NM` on the axle. ``radius_m``
    None is the straight track with the same torque.

    Args:
        model: The dynamics model (its ``wheelset.contact_half_spacing_m`` b0 and gravity).
        radius_m: R (m), > 0 left-hand; None for straight track.
        length_m: Section length (m): at least the iteration's run.
        speed_mps: V (m/s) of the equilibrium cant.

    Returns:
        The :class:`~polywear_ros.programs.prediction.operating.OperatingProfile`.

    Raises:
        InputError: A zero radius or a non-positive length.
    """
    from polywear_ros.programs.prediction.operating import (  # noqa: PLC0415
        OperatingProfile,
        RouteSection,
    )

    if radius_m is None:
        return OperatingProfile(traction_torque_nm=CURVE_TRACTION_TORQUE_NM)
    b0 = float(model.parameters["wheelset.contact_half_spacing_m"])
    g = float(model.parameters.get("gravity_mps2", 9.81))
    cant = min(2.0 * b0 * speed_mps**2 / (g * abs(float(radius_m))), CURVE_MAX_CANT_M)
    section = RouteSection(length_m=length_m, radius_m=float(radius_m), cant_m=cant)
    return OperatingProfile(route=(section,), traction_torque_nm=CURVE_TRACTION_TORQUE_NM)
