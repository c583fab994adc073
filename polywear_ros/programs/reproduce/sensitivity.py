"""Sensitivity runs behind the documented disagreements with the seed (docs/decisions.md D53-D56).

None of them changes a model: each varies one parameter or mechanism about the configured
model to show which one moves our number towards or away from the seed's.

- :func:`p2_hertz_sensitivity` (D55): P2 of the Table 3-1 wheelset against a factor on the
  Hertz stiffness (2-DOF hand model): the seed's 59 Hz is the rigid-contact limit.
- :func:`effects_sensitivity` (D53, D54): the linearized run-out thresholds of the effects map
  per order for variants of the locomotive's track damping, P2 frequency and static load.
- :func:`track_level_sensitivity` (D56): the Figure 3-13/3-14 levels for variants of the
  Table 3-1 track.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from polywear_ros.physics.dynamics.registry import DynamicsModel
from polywear_ros.programs.reproduce import compute as cp

__all__ = [
    "EFFECTS_VARIANTS",
    "TRACK_VARIANTS",
    "EffectsVariant",
    "P2HertzStudy",
    "TrackLevels",
    "effects_sensitivity",
    "p2_hertz_sensitivity",
    "sleeper_passing_thresholds",
    "track_level_sensitivity",
]

FloatArray = npt.NDArray[np.float64]
V70 = 70.0 / 3.6


@dataclass(frozen=True)
class P2HertzStudy:
    """P2 against the Hertz stiffness factor.

    Attributes:
        factors: Factors on the linearized Hertz stiffness (inf: rigid).
        p2_hz: P2 per factor (Hz).
        rigid_hz: The rigid-contact limit (seed Eq. 3-4 with the primary springs) (Hz).
    """

    factors: tuple[float, ...]
    p2_hz: tuple[float, ...]
    rigid_hz: float


def p2_hertz_sensitivity(
    model: DynamicsModel, factors: Sequence[float] = (1.0, 2.0, 5.0, 10.0, 100.0, math.inf)
) -> P2HertzStudy:
    """P2 of a wheelset_cosleeper model against a factor on the Hertz stiffness (D55).

    Args:
        model: A ``wheelset_cosleeper`` model.
        factors: Factors (> 0; inf: rigid contact).

    Returns:
        The :class:`P2HertzStudy`.
    """
    values = tuple(cp.p2_two_dof_hz(model, f) for f in factors)
    return P2HertzStudy(tuple(float(f) for f in factors), values, cp.p2_two_dof_hz(model, math.inf))


@dataclass(frozen=True)
class EffectsVariant:
    """Linearized effects-map thresholds of one variant of the locomotive.

    Attributes:
        label: What was changed.
        p2_hz: P2 frequency of the variant (Hz).
        p2_damping: P2 damping ratio.
        orders: OOR orders.
        max_force_m: Run-out reaching 200 kN per order (m).
        min_force_m: Run-out reaching 49 kN per order (m).
    """

    label: str
    p2_hz: float
    p2_damping: float
    orders: tuple[int, ...]
    max_force_m: FloatArray
    min_force_m: FloatArray

    def crossing_orders(self, runout_m: float = 0.6e-3) -> tuple[int, ...]:
        """Orders whose force crosses a limit at a run-out <= ``runout_m``."""
        worst = np.minimum(self.max_force_m, self.min_force_m)
        return tuple(int(o) for o, r in zip(self.orders, worst, strict=True) if r <= runout_m)


#: The variants of :func:`effects_sensitivity`: label -> (parameter changes, static load N).
EFFECTS_VARIANTS: Mapping[str, tuple[Mapping[str, float], float | None]] = {
    "configured (track cz 1.5e5 N s/m, 122 kN)": ({}, None),
    "track damping x0.5": ({"track__cz_nspm": 0.75e5}, None),
    "track damping x2": ({"track__cz_nspm": 3.0e5}, None),
    "track damping x0.25": ({"track__cz_nspm": 0.375e5}, None),
    "track stiffness x0.8 (P2 lower)": ({"track__kz_npm": 2.4e8}, None),
    "static load 112.8 kN (the seed's 23 t axle load)": ({}, 112.8e3),
}


def effects_sensitivity(
    orders: Sequence[int] = tuple(range(3, 11)),
    speed_mps: float = V70,
    variants: Mapping[str, tuple[Mapping[str, float], float | None]] | None = None,
) -> list[EffectsVariant]:
    """Linearized run-out thresholds of the effects map for variants of the locomotive (D53/54).

    Args:
        orders: OOR orders.
        speed_mps: V (m/s).
        variants: label -> (``with_parameters`` changes, static load N or None);
            default :data:`EFFECTS_VARIANTS`.

    Returns:
        One :class:`EffectsVariant` per variant.
    """
    from polywear_ros.programs.studies.effects import locomotive_model, p2_mode  # noqa: PLC0415

    base = locomotive_model(sleeper_passing=False)
    out = []
    for label, (changes, load) in (variants or EFFECTS_VARIANTS).items():
        model = base.with_parameters(**changes) if changes else base
        hi, lo, _ = cp.linear_runout_thresholds(model, speed_mps, orders, static_force_n=load)
        mode = p2_mode(model, speed_mps)
        out.append(
            EffectsVariant(label, mode.frequency_hz, mode.damping_ratio, tuple(orders), hi, lo)
        )
    return out


def sleeper_passing_thresholds(
    order: int = 8,
    runouts_m: Sequence[float] = (0.15e-3, 0.2e-3, 0.25e-3),
    speed_mps: float = V70,
) -> dict[bool, tuple[float, float]]:
    """Time-domain run-out thresholds of one order with and without the sleeper passing (D54).

    Runs :func:`polywear_ros.programs.studies.effects.effects_task` (default settings: 1 s
    lead-in, 1 s measured) at each run-out and interpolates linearly where the worst wheel's
    force crosses 200 kN and 49 kN (NaN outside the run-outs).

    Args:
        order: OOR order.
        runouts_m: Run-outs (m), increasing.
        speed_mps: V (m/s).

    Returns:
        ``{sleeper_passing: (run-out at 200 kN m, run-out at 49 kN m)}``.
    """
    from polywear_ros.programs.studies.effects import effects_task  # noqa: PLC0415

    r = np.asarray(runouts_m, dtype=np.float64)
    out = {}
    for passing in (True, False):
        f = np.array(
            [
                effects_task(
                    {
                        "order": order,
                        "runout_m": float(x),
                        "speed_mps": speed_mps,
                        "sleeper_passing": passing,
                    },
                    0,
                )[:2]
                for x in r
            ]
        )
        hi = float(np.interp(200e3, f[:, 0], r, left=math.nan, right=math.nan))
        lo = float(np.interp(-49e3, -f[:, 1], r, left=math.nan, right=math.nan))
        out[passing] = (hi, lo)
    return out


@dataclass(frozen=True)
class TrackLevels:
    """Figure 3-13/3-14 levels of one variant (dB re 1 um after 10 iterations).

    Attributes:
        label: What was changed.
        p2_hz: |N/z| peak of the variant (Hz).
        o13_track_alone_db: Order 13, the rail alone (no OOR feedback).
        o13_final_db: Order 13 with the feedback.
        o11_track_alone_db: Order 11, the rail alone.
        o11_final_db: Order 11 with the feedback.
    """

    label: str
    p2_hz: float
    o13_track_alone_db: float
    o13_final_db: float
    o11_track_alone_db: float
    o11_final_db: float


#: Variants of :func:`track_level_sensitivity`: label -> ``with_parameters`` changes.
TRACK_VARIANTS: Mapping[str, Mapping[str, float]] = {
    "configured (Table 3-1)": {},
    "ballast kz x1.2 (P2 up)": {"ballast__kz_npm": 6.48e8},
    "ballast kz x0.8 (P2 down)": {"ballast__kz_npm": 4.32e8},
    "ballast cz x0.5": {"ballast__cz_nspm": 0.75e5},
    "ballast cz x2": {"ballast__cz_nspm": 3.0e5},
    "E x8 (Hertz stiffness x4)": {"contact__youngs_modulus_pa": 1.68e12},
}


def track_level_sensitivity(
    model: DynamicsModel,
    variants: Mapping[str, Mapping[str, float]] | None = None,
    *,
    amplitude_m: float = 10e-6,
    amplification: float = 1e6,
    iterations: int = 10,
) -> list[TrackLevels]:
    """The Figure 3-13/3-14 predictor levels for variants of the Table 3-1 model (D56).

    Rail C/13 and C/11 of ``amplitude_m`` on both rails, k = ``amplification``, the
    frequency-domain predictor with the track contribution (predictor_with_track).

    Args:
        model: The Table 3-1 wheelset.
        variants: label -> parameter changes (default :data:`TRACK_VARIANTS`).
        amplitude_m: Rail amplitude (m) (seed: 10 um).
        amplification: k (seed: 1e6).
        iterations: Iterations (seed: 10).

    Returns:
        One :class:`TrackLevels` per variant.
    """
    from polywear_ros.programs.prediction.studies import predictor_with_track  # noqa: PLC0415

    out = []
    for label, changes in (variants or TRACK_VARIANTS).items():
        m = model.with_parameters(**changes) if changes else model
        h_oor = cp.order_wear_frf(m, V70, 40, "oor")
        h_rail = cp.order_wear_frf(m, V70, 40, "rail_vertical")
        levels = []
        for order in (13, 11):
            e = np.zeros(40, dtype=complex)
            e[order - 1] = h_rail[order - 1] * amplitude_m
            res = predictor_with_track(np.zeros(4096), h_oor, e, amplification, iterations)
            levels += [
                float(res.track_only_level_db[-1, order - 1]),
                float(res.order_level_db[-1, order - 1]),
            ]
        peak, _, _ = cp.frf_peak_hz(m, 120 / 3.6, np.arange(40.0, 80.0, 0.1))
        out.append(TrackLevels(label, peak, *levels))
    return out
