"""Curve negotiation of the locomotive with and without wheel OOR (seed 5.4.3, Table 5-2).

The seed runs the locomotive through a 300 m curve (80 m transitions, 200 m circular part,
125 mm cant, 70 km/h, FRA 5 irregularity) with round wheels and with a "severe" run-out of
0.2 mm (the depot limit) and compares, raw and after a 2 m sliding mean (UIC 518 / EN 14363):
the sum of guiding forces per wheelset, the derailment coefficient Y/Q of the outer wheel, the
load reduction dQ/Q of the inner wheel, the cab accelerations and the vertical force of the
outer wheel (Figures 5-17 to 5-21).

Choices here (the seed does not give them): the curve is right-handed (radius < 0), so that the
left wheels are the outer ones as in the seed's figures; the OOR is harmonic, the same on all
eight wheels, of order 8 (the P2 order at 70 km/h, the most severe order of the effects map,
:mod:`polywear_ros.programs.studies.effects`) with 0.2 mm run-out; the irregularity is FRA 5 on the
vertical
channels only by default (``vertical_only=False`` adds the lateral channels; with the flange
contact the start equilibrium is found on them too).

Index definitions (per sample, SI): Y sum of wheelset i = Y_iL + Y_iR with Y the lateral
wheel-rail force on the wheel (+y left); Y/Q of a wheel = the lateral force of the rail on the
wheel towards the track centre line (-Y for a left wheel, +Y for a right one) over its vertical
force (positive: the flange-climbing direction for the outer wheel; NaN while Q = 0);
dQ/Q = (Q0 - Q) / Q0 with Q0 the static wheel load on straight track. Y and Q include the
flange contact's forces (the locomotive's flange contact, docs/decisions.md): on the 300 m curve
the outer wheels of the leading wheelsets run in flange contact, which limits the wheelsets'
lateral shift to the flangeway and carries most of their guiding force.

Limits of the model (docs/decisions.md): a linear conicity on the tread and a flange of fixed
angle and clearance (no worn-profile contact geometry, no two-point contact jump), the flange
normal force from the rail's lateral flexibility only; rigid carbody and frames.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import finite_array, finite_float, positive_float
from polywear_ros.physics.dynamics.models.locomotive import Locomotive

__all__ = [
    "CurveCase",
    "CurvingIndices",
    "curve_negotiation",
    "curving_indices",
    "sliding_mean",
]

FloatArray = npt.NDArray[np.float64]


def sliding_mean(
    values: npt.ArrayLike, distance_m: npt.ArrayLike, window_m: float = 2.0
) -> FloatArray:
    """Centred sliding mean over a track length (UIC 518 / EN 14363: 2 m, seed 5.4.3).

    At every sample the mean of the samples within +-window/2 of track distance (fewer at the
    ends: the window is cut at the record's ends, so a constant stays that constant).

    Args:
        values: Samples (n,), finite.
        distance_m: Track distance of the samples (n,), increasing.
        window_m: Window length (m), > 0.

    Returns:
        The smoothed samples (n,).

    Raises:
        InputError: Shapes that differ, non-finite values, distances not increasing.
    """
    x = finite_array("distance_m", distance_m, ndim=1)
    y = finite_array("values", values, ndim=1)
    if y.shape != x.shape:
        raise InputError("values", f"shape {y.shape}", f"the shape of distance_m {x.shape}")
    if x.size > 1 and np.any(np.diff(x) <= 0):
        raise InputError("distance_m", "not increasing", "increasing distances")
    half = 0.5 * positive_float("window_m", window_m, "a window length > 0 m")
    csum = np.concatenate([[0.0], np.cumsum(y)])
    eps = 1e-9 * half  # samples exactly at +-window/2 count on both sides despite rounding
    lo = np.searchsorted(x, x - half - eps, side="left")
    hi = np.searchsorted(x, x + half + eps, side="right")
    return np.asarray((csum[hi] - csum[lo]) / (hi - lo), dtype=np.float64)


@dataclass(frozen=True)
class CurveCase:
    """The curve run (seed Table 5-2 by default; SI).

    Attributes:
        radius_m: Radius of the circular part (m); < 0 right-hand (left wheels outer).
        transition_m: Length of each transition (m).
        circular_m: Length of the circular part (m).
        cant_m: Cant (m).
        speed_mps: Speed (m/s).
        lead_m: Straight track before the entry transition (m, wheelset 1 starts there).
        tail_m: Straight track after the exit transition, run by wheelset 1 (m).
        spectrum: Track irregularity spectrum (``fra5``) or ``"none"``.
        irregularity_seed: Seed of the irregularity sample.
        vertical_only: Only the vertical irregularity channels.
        oor_order: Order of the harmonic OOR of the "with OOR" run.
        oor_runout_m: Its radius run-out (m); 0.2 mm (the depot limit, seed 5.4.3).
        sleeper_passing: Keep the model's sleeper passing stiffness variation.
    """

    radius_m: float = -300.0
    transition_m: float = 80.0
    circular_m: float = 200.0
    cant_m: float = 0.125
    speed_mps: float = 70 / 3.6
    lead_m: float = 30.0
    tail_m: float = 20.0
    spectrum: str = "fra5"
    irregularity_seed: int = 1
    vertical_only: bool = True
    oor_order: int = 8
    oor_runout_m: float = 0.2e-3
    sleeper_passing: bool = True

    def __post_init__(self) -> None:
        r = finite_float("radius_m", self.radius_m, "a finite non-zero radius (m)")
        if r == 0.0:
            raise InputError("radius_m", self.radius_m, "a finite non-zero radius (m)")
        for name in ("transition_m", "circular_m", "cant_m", "tail_m", "oor_runout_m"):
            finite_float(name, getattr(self, name), "a finite value >= 0", minimum=0.0)
        finite_float(
            "lead_m", self.lead_m, "a lead >= 15 m (the locomotive is 13.8 m long)", minimum=15.0
        )
        positive_float("speed_mps", self.speed_mps, "a speed > 0 m/s")
        if (
            isinstance(self.oor_order, bool)
            or not isinstance(self.oor_order, int)
            or self.oor_order < 1
        ):
            raise InputError("oor_order", self.oor_order, "an integer order >= 1")


@dataclass(frozen=True)
class CurvingIndices:
    """Curving indices of one run (seed 5.4.3), per sample at the output rate.

    Attributes:
        distance_m: Track position of wheelset 1's contact (n,).
        wheel_ids: Wheel order of the per-wheel arrays.
        y_sum_n: Sum of guiding forces per wheelset (4, n).
        y_over_q: Derailment coefficient per wheel (8, n) (NaN while Q = 0).
        load_reduction: dQ/Q per wheel (8, n).
        vertical_force_n: Q per wheel (8, n).
        cab_lateral_mps2: Lateral acceleration of the front cab (n,).
        cab_vertical_mps2: Vertical acceleration of the front cab (n,).
        static_force_n: Q0 (N).
        in_curve: Samples where all four wheelsets are on the circular part (n,).
        contact_lost: Any wheel without contact during the run.
        outer_side: ``"L"`` (right-hand curve) or ``"R"``: the outer wheels.
        flange_normal_force_n: Flange contact normal force per wheel (8, n) (N), or None for a
            model without flange contact.
        flange_penetration_m: Lateral flange penetration per wheel (8, n) (m, < 0: the flange
            is clear of the rail by that much), or None.
    """

    distance_m: FloatArray
    wheel_ids: tuple[str, ...]
    y_sum_n: FloatArray
    y_over_q: FloatArray
    load_reduction: FloatArray
    vertical_force_n: FloatArray
    cab_lateral_mps2: FloatArray
    cab_vertical_mps2: FloatArray
    static_force_n: float
    in_curve: npt.NDArray[np.bool_]
    contact_lost: bool
    outer_side: str = "L"
    flange_normal_force_n: FloatArray | None = None
    flange_penetration_m: FloatArray | None = None

    def smoothed(self, name: str, window_m: float = 2.0) -> FloatArray:
        """An index after the sliding mean over ``window_m`` of track (rows independently).

        NaN samples of Y/Q (no contact) are taken as 0 for the mean.
        """
        data = np.asarray(getattr(self, name), dtype=np.float64)
        data = np.where(np.isfinite(data), data, 0.0)
        if data.ndim == 1:
            return sliding_mean(data, self.distance_m, window_m)
        return np.stack([sliding_mean(row, self.distance_m, window_m) for row in data])

    def summary(self, window_m: float = 2.0) -> dict[str, float]:
        """Extremes over the circular part, raw and after the sliding mean.

        Keys: ``y_sum_max_n``, ``y_over_q_outer_max``, ``load_reduction_inner_max``,
        ``vertical_force_outer_max_n``, ``cab_lateral_max_mps2``, ``cab_vertical_max_mps2``,
        each also with a ``_2m`` suffix (sliding mean, except the force and accelerations, which
        the seed shows raw: their ``_2m`` values are given for comparison).
        """
        m = self.in_curve
        if not np.any(m):
            raise InputError("in_curve", "no sample", "a run through the circular part")
        outer = [i for i, w in enumerate(self.wheel_ids) if w.endswith(self.outer_side)]
        inner = [i for i, w in enumerate(self.wheel_ids) if not w.endswith(self.outer_side)]
        out: dict[str, float] = {}
        for suffix, get in (
            ("", lambda n: np.asarray(getattr(self, n))),
            ("_2m", lambda n: self.smoothed(n, window_m)),
        ):
            ys = get("y_sum_n")
            yq = get("y_over_q")
            dq = get("load_reduction")
            q = get("vertical_force_n")
            out[f"y_sum_max_n{suffix}"] = float(np.nanmax(np.abs(ys[:, m])))
            out[f"y_over_q_outer_max{suffix}"] = float(np.nanmax(yq[outer][:, m]))
            out[f"load_reduction_inner_max{suffix}"] = float(np.nanmax(dq[inner][:, m]))
            out[f"vertical_force_outer_max_n{suffix}"] = float(np.nanmax(q[outer][:, m]))
            out[f"cab_lateral_max_mps2{suffix}"] = float(np.max(np.abs(get("cab_lateral_mps2")[m])))
            out[f"cab_vertical_max_mps2{suffix}"] = float(
                np.max(np.abs(get("cab_vertical_mps2")[m]))
            )
        return out


def curving_indices(
    result: Any, static_force_n: float, in_curve: npt.ArrayLike | None = None, outer_side: str = "L"
) -> CurvingIndices:
    """Indices of seed 5.4.3 from a locomotive :class:`~.dynamics.SimulationResult`.

    Args:
        result: The simulation result (wheels 1L .. 4R, bodies with ``cab_front``).
        static_force_n: Q0 (N), > 0.
        in_curve: Samples to summarise (default all).
        outer_side: ``"L"`` (right-hand curve) or ``"R"`` (left-hand curve).

    Returns:
        :class:`CurvingIndices`.
    """
    q0 = positive_float("static_force_n", static_force_n, "a static wheel load > 0 N")
    if outer_side not in ("L", "R"):
        raise InputError("outer_side", outer_side, "'L' or 'R'")
    wheels = tuple(result.contact)
    q = np.stack([result.contact[w].force_vertical_n for w in wheels])
    y = np.stack([result.contact[w].force_lateral_n for w in wheels])
    towards_centre = np.array([-1.0 if w.endswith("L") else 1.0 for w in wheels])[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        yq = np.where(q > 0.0, towards_centre * y / q, np.nan)
    axles = sorted({w[:-1] for w in wheels})
    ysum = np.stack([y[wheels.index(a + "L")] + y[wheels.index(a + "R")] for a in axles])
    n = q.shape[1]
    mask = np.ones(n, dtype=bool) if in_curve is None else np.asarray(in_curve, dtype=bool)
    flange: dict[str, FloatArray] = {}
    if all(getattr(result.contact[w], "flange_normal_force_n", None) is not None for w in wheels):
        flange = {
            "flange_normal_force_n": np.stack(
                [result.contact[w].flange_normal_force_n for w in wheels]
            ),
            "flange_penetration_m": np.stack(
                [result.contact[w].flange_penetration_m for w in wheels]
            ),
        }
    return CurvingIndices(
        distance_m=np.asarray(result.distance_m, dtype=np.float64),
        wheel_ids=wheels,
        y_sum_n=ysum,
        y_over_q=yq,
        load_reduction=(q0 - q) / q0,
        vertical_force_n=q,
        cab_lateral_mps2=np.asarray(result.bodies["cab_front"].lateral_mps2),
        cab_vertical_mps2=np.asarray(result.bodies["cab_front"].vertical_mps2),
        static_force_n=q0,
        in_curve=mask,
        contact_lost=bool(result.contact_lost),
        outer_side=outer_side,
        **flange,
    )


def curve_negotiation(
    case: CurveCase | None = None,
    *,
    with_oor: bool,
    model: Locomotive | None = None,
    output_rate_hz: float = 2000.0,
) -> CurvingIndices:
    """Run the locomotive through the curve of ``case`` and return the indices (seed 5.4.3).

    Args:
        case: The :class:`CurveCase` (default: seed Table 5-2).
        with_oor: Put the harmonic OOR of the case on all eight wheels.
        model: The locomotive (None: config/locomotive.yaml).
        output_rate_hz: Output rate (Hz).

    Returns:
        :class:`CurvingIndices`, ``in_curve`` where all wheelsets are on the circular part.
    """
    from polywear_ros.physics.dynamics import ContactLossWarning, simulate  # noqa: PLC0415
    from polywear_ros.physics.dynamics.models.locomotive import CurveTrack  # noqa: PLC0415
    from polywear_ros.physics.excitation.track import (  # noqa: PLC0415
        TrackIrregularity,
        track_irregularity,
    )
    from polywear_ros.programs.studies.effects import (  # noqa: PLC0415
        harmonic_oor,
        locomotive_model,
    )

    c = case if case is not None else CurveCase()
    m = model if model is not None else locomotive_model(None, c.sleeper_passing)
    track_len = c.lead_m + 2 * c.transition_m + c.circular_m + c.tail_m
    curve = CurveTrack(
        c.radius_m, c.cant_m, transition_m=c.transition_m, circular_m=c.circular_m, start_m=c.lead_m
    )
    irregularity = None
    if c.spectrum != "none":
        irregularity = track_irregularity(
            c.spectrum, track_len + 10.0, 0.05, seed=c.irregularity_seed
        )
        if c.vertical_only:
            x = irregularity.distance_m
            irregularity = TrackIrregularity(
                x,
                irregularity.vertical_left_m,
                irregularity.vertical_right_m,
                0 * x,
                0 * x,
                spacing_m=float(x[1] - x[0]),
            )
    oor = None
    if with_oor and c.oor_runout_m > 0.0:
        oor = dict.fromkeys(m.wheel_ids, harmonic_oor(c.oor_order, c.oor_runout_m))
    # wheelset 1 starts at the last axle's distance into the lead, so all start on straight track
    start = max(m.layout.track_offset_m) + 1.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactLossWarning)  # reported as contact_lost
        result = simulate(
            m,
            c.speed_mps,
            track_len - start,
            irregularity=irregularity,
            oor=oor,
            curve=curve,
            output_rate_hz=output_rate_hz,
            start_distance_m=start,
        )
    last = max(m.layout.track_offset_m)
    s1 = c.lead_m + c.transition_m
    in_curve = (result.distance_m - last >= s1) & (result.distance_m <= s1 + c.circular_m)
    q0 = float(m.static_normal_force_n)
    return curving_indices(result, q0, in_curve, "L" if c.radius_m < 0 else "R")
