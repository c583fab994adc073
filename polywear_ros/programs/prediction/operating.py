"""Operating profiles of the prediction loop (issue 16 item 1, docs/decisions.md D52).

Pure numpy, no ROS. An :class:`OperatingProfile` adds to an iteration of the prediction loop of
seed Figures 3-1/3-12:

- a **speed profile** V(x) along the track (knots of position and speed, constant acceleration
  between two knots: a = (V_(k+1)^2 - V_k^2) / (2 (x_(k+1) - x_k)), so V is piecewise linear in
  time, the dynamics' :class:`~polywear_ros.physics.dynamics.profile.SpeedProfile`);
- the **drive torque** that follows from it, per axle
  T = r (M a + F_res(V)) + I a / r: the dynamics add the inertial part r M a + I a / r
  (:func:`polywear_ros.physics.dynamics.acceleration_torque_nm`, docs/decisions.md D23) and this
  module the running resistance r F_res as ``traction_torque_nm``, with the Davis form
  F_res = M g (A + B v + C v^2) / 1000 (:class:`RunningResistance`, v in km/h, A, B, C in N/kN);
  the torque goes into the creepages through the wheel's spin equation (traction: xi_x < 0);
- a **route** of straight and curved sections with radius and cant (:class:`RouteSection`): the
  models' steady-state curve terms, the locomotive's transitions and flange contact
  (:class:`~polywear_ros.physics.dynamics.models.locomotive.CurveTrack`, the same curve input as
  the curving study :mod:`polywear_ros.programs.studies.curving`);
- a **circumferential hardness variation** H(theta) = H0 (1 + sum_n a_n cos(n theta + phi_n))
  (seed 8.3 item 7, :class:`HardnessVariation`): the local wear depth is Archard-like, inversely
  proportional to the hardness (seed Eq. 4-2, the KTH model's k / H), so every passage's depth is
  multiplied by H0 / H(theta) at the material angle theta = phi mod 2 pi of the contact;
- the **radius reduction** (``radius_reduction``): the wheel radius of the dynamics at iteration
  i is r_i = r0 - sum_(j < i) k_j mean_wheels(mean_theta W^j) (the accumulated mean radial wear;
  the OOR update removes the mean from the profile, the radius takes it).

Positions (the speed knots and the route) are track positions x of wheelset 1's contact from
the iteration's run start (the coordinate of the track irregularity, lead-in included).
:func:`simulate_operating_wear` runs an iteration with a profile: consecutive
:func:`~polywear_ros.physics.dynamics.simulate` calls ("pieces") of constant acceleration,
curve and resistance torque, each continuing from the previous piece's last state.
"""

from __future__ import annotations

import itertools
import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.core.validation import finite_float, positive_float
from polywear_ros.physics.dynamics.models.locomotive import CurveTrack, Locomotive
from polywear_ros.physics.dynamics.profile import SpeedProfile
from polywear_ros.physics.dynamics.registry import Curve, DynamicsModel
from polywear_ros.programs.prediction.wear_run import WearRun, WearSettings, contact_wear

__all__ = [
    "GRAVITY_MPS2",
    "HardnessVariation",
    "OperatingProfile",
    "RouteSection",
    "RunningResistance",
    "operating_from_mapping",
    "resistance_torque_nm",
    "simulate_operating_wear",
]

FloatArray = npt.NDArray[np.float64]

GRAVITY_MPS2 = 9.80665
"""Standard gravity (m/s^2), for the weight in the specific running resistance."""

_MAX_PIECE_SPEED_CHANGE_MPS = 0.5
"""Largest speed change within one piece of an acceleration (m/s): the running resistance is
evaluated at the piece's mid speed, so its error is below B dV / 2 + C dV^2 / 4 there."""


@dataclass(frozen=True)
class RunningResistance:
    """Specific basic running resistance w0 = A + B v + C v^2 (N per kN of weight; Davis form).

    The Davis (1926) form with the coefficients per unit weight and v in km/h, as the train
    resistance formulas of railway traction calculation give them (config/
    operating_profile_example.yaml says which values and why). The force per axle is
    F_res = M g w0 / 1000 with M the vehicle mass per axle of the dynamics model.

    Attributes:
        a_npkn: A (N/kN), >= 0.
        b_npkn_kmh: B (N/kN per km/h), >= 0.
        c_npkn_kmh2: C (N/kN per (km/h)^2), >= 0.
    """

    a_npkn: float = 0.0
    b_npkn_kmh: float = 0.0
    c_npkn_kmh2: float = 0.0

    def __post_init__(self) -> None:
        for name in ("a_npkn", "b_npkn_kmh", "c_npkn_kmh2"):
            finite_float(
                f"operating.resistance.{name}",
                getattr(self, name),
                "a finite value >= 0",
                minimum=0.0,
            )

    def force_n(self, mass_kg: float, speed_mps: float) -> float:
        """F_res = M g (A + B v + C v^2) / 1000 (N), v = 3.6 V km/h.

        Args:
            mass_kg: The mass it acts on (kg), e.g. the vehicle mass per axle.
            speed_mps: V (m/s).

        Returns:
            The resistance force (N), >= 0.
        """
        v = 3.6 * speed_mps
        return (
            mass_kg
            * GRAVITY_MPS2
            * (self.a_npkn + self.b_npkn_kmh * v + self.c_npkn_kmh2 * v * v)
            / 1000.0
        )


@dataclass(frozen=True)
class RouteSection:
    """A section of the route: straight (``radius_m`` None) or a curve with its transitions.

    A curve section of length L has an entry transition, a circular part of L - 2 transition_m
    and an exit transition (curvature and cant linear in the transitions, the locomotive's
    :class:`CurveTrack`); models without transition curves (the single wheelsets) take only
    ``transition_m = 0`` and run the steady curve while their contact is in the section.

    Attributes:
        length_m: Section length (m), > 0.
        radius_m: Radius of the circular part (m), > 0 left-hand, < 0 right-hand; None straight.
        cant_m: Cant of the circular part (m), >= 0.
        transition_m: Length of each transition (m), >= 0, 2 transition_m <= length_m.
    """

    length_m: float
    radius_m: float | None = None
    cant_m: float = 0.0
    transition_m: float = 0.0

    def __post_init__(self) -> None:
        length = positive_float("operating.route.length_m", self.length_m, "a length > 0 m")
        if self.radius_m is not None:
            r = finite_float("operating.route.radius_m", self.radius_m, "a finite radius (m)")
            if r == 0.0:
                raise InputError("operating.route.radius_m", r, "a non-zero radius (m) or null")
        finite_float("operating.route.cant_m", self.cant_m, "a cant >= 0 m", minimum=0.0)
        t = finite_float(
            "operating.route.transition_m", self.transition_m, "a length >= 0 m", minimum=0.0
        )
        if 2.0 * t > length:
            raise InputError(
                "operating.route.transition_m", t, f"two transitions within the {length:g} m"
            )
        if self.radius_m is None and (self.cant_m != 0.0 or t != 0.0):
            raise InputError(
                "operating.route.radius_m", None, "a radius for a section with cant or transitions"
            )


@dataclass(frozen=True)
class HardnessVariation:
    """H(theta) = H0 (1 + sum_n a_n cos(n theta + phi_n)) around the circumference (seed 8.3).

    Attributes:
        orders: Orders n >= 1.
        amplitudes: Relative amplitudes a_n (-), sum |a_n| < 1 (H stays > 0).
        phases_rad: Phases phi_n (rad); zeros if empty.
    """

    orders: tuple[int, ...]
    amplitudes: tuple[float, ...]
    phases_rad: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        if not self.orders:
            raise InputError("operating.hardness.orders", self.orders, "at least one order")
        for n in self.orders:
            if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
                raise InputError("operating.hardness.orders", n, "integer orders >= 1")
        if len(self.amplitudes) != len(self.orders):
            raise InputError(
                "operating.hardness.amplitudes",
                list(self.amplitudes),
                f"one amplitude per order ({len(self.orders)})",
            )
        if self.phases_rad and len(self.phases_rad) != len(self.orders):
            raise InputError(
                "operating.hardness.phases_rad",
                list(self.phases_rad),
                f"one phase per order ({len(self.orders)}) or none",
            )
        total = 0.0
        for a in self.amplitudes:
            total += abs(finite_float("operating.hardness.amplitudes", a, "finite amplitudes"))
        for p in self.phases_rad:
            finite_float("operating.hardness.phases_rad", p, "finite phases (rad)")
        if total >= 1.0:
            raise InputError(
                "operating.hardness.amplitudes", list(self.amplitudes), "sum of |a_n| < 1"
            )

    def wear_factor(self, angle_rad: npt.ArrayLike) -> FloatArray:
        """H0 / H(theta) at the material angles theta = angle mod 2 pi (-).

        Args:
            angle_rad: Rolling angles (rad), any shape.

        Returns:
            The factor on the wear depth, same shape.
        """
        theta = np.mod(np.asarray(angle_rad, dtype=np.float64), 2.0 * math.pi)
        phases = self.phases_rad or (0.0,) * len(self.orders)
        rel = np.ones_like(theta)
        for n, a, p in zip(self.orders, self.amplitudes, phases, strict=True):
            rel += float(a) * np.cos(int(n) * theta + float(p))
        return np.asarray(1.0 / rel, dtype=np.float64)


@dataclass(frozen=True)
class OperatingProfile:
    """The operating inputs of the prediction loop (module docstring; D52).

    Attributes:
        speed_profile: Per iteration (one for all, or one per iteration): a tuple of
            (track position x in m, V in m/s) knots, x strictly increasing from >= 0; the first
            speed holds before the first knot, the last after the last; empty: the iteration's
            constant ``speed_mps``.
        resistance: Davis running resistance, or None (no resistance torque).
        route: Sections from x = 0; straight after the last.
        radius_reduction: Reduce the dynamics' wheel radius by the accumulated mean wear.
        hardness: Circumferential hardness variation, or None.
        traction_torque_nm: Constant extra torque on each axle (N m), > 0 tractive (the
            chapter 6 curve cases' 822 N m), added to the profile's and the resistance's.
    """

    speed_profile: tuple[tuple[tuple[float, float], ...], ...] = ()
    resistance: RunningResistance | None = None
    route: tuple[RouteSection, ...] = ()
    radius_reduction: bool = False
    hardness: HardnessVariation | None = None
    traction_torque_nm: float = 0.0

    def __post_init__(self) -> None:
        finite_float(
            "operating.traction_torque_nm", self.traction_torque_nm, "a finite torque (N m)"
        )
        for i, knots in enumerate(self.speed_profile):
            name = f"operating.speed_profile[{i}]"
            if not knots:
                raise InputError(name, knots, "at least one (distance_m, speed_mps) knot")
            prev = -math.inf
            for x, v in knots:
                xf = finite_float(f"{name}.distance_m", x, "positions >= 0 m", minimum=0.0)
                if xf <= prev:
                    raise InputError(f"{name}.distance_m", xf, "strictly increasing positions")
                prev = xf
                positive_float(f"{name}.speed_mps", v, "speeds > 0 m/s")

    def knots(self, iteration: int) -> tuple[tuple[float, float], ...]:
        """The speed knots of iteration ``iteration`` (0-based); empty for constant speed."""
        if not self.speed_profile:
            return ()
        return self.speed_profile[min(iteration, len(self.speed_profile) - 1)]

    def start_speed_mps(self, iteration: int, default: float) -> float:
        """V at the run start of an iteration: the first knot's speed, or ``default``."""
        k = self.knots(iteration)
        return float(k[0][1]) if k else float(default)

    @property
    def is_flat(self) -> bool:
        """True when the profile adds nothing to a constant-speed straight-track iteration."""
        constant = all(len({float(v) for _, v in k}) == 1 for k in self.speed_profile)
        return (
            constant
            and self.resistance is None
            and all(s.radius_m is None for s in self.route)
            and not self.radius_reduction
            and self.hardness is None
            and self.traction_torque_nm == 0.0
        )

    def key(self) -> dict[str, Any]:
        """A JSON-able description (the run fingerprint of a resumable run)."""
        return {
            "speed_profile": [[list(map(float, kv)) for kv in k] for k in self.speed_profile],
            "resistance": None if self.resistance is None else vars(self.resistance),
            "route": [vars(s) for s in self.route],
            "radius_reduction": self.radius_reduction,
            **({"traction_torque_nm": self.traction_torque_nm} if self.traction_torque_nm else {}),
            "hardness": None
            if self.hardness is None
            else {
                "orders": list(map(int, self.hardness.orders)),
                "amplitudes": list(map(float, self.hardness.amplitudes)),
                "phases_rad": list(map(float, self.hardness.phases_rad)),
            },
        }


def _section(schema: Sequence[Any], value: Any, name: str, source: str) -> dict[str, Any]:
    """A sub-mapping validated against its io/schemas.py schema (ConfigError names the key)."""
    from polywear_ros.io.config import validate_parameters  # noqa: PLC0415

    if not isinstance(value, Mapping):
        raise ConfigError(source, name, value, "a mapping")
    try:
        checked = validate_parameters(schema, dict(value), source)
    except ConfigError as exc:
        raise ConfigError(source, f"{name}.{exc.parameter}", exc.value, exc.expected) from exc
    return checked


def operating_from_mapping(
    value: Any, name: str = "operating", source: str = "<dict>"
) -> OperatingProfile:
    """An :class:`OperatingProfile` from a scenario file's ``operating`` mapping.

    Every sub-mapping is validated with its schema in :mod:`polywear_ros.io.schemas`
    (``OPERATING_TOP``: ``radius_reduction``, ``traction_torque_nm``;
    ``OPERATING_SPEED_PROFILE``, ``OPERATING_RESISTANCE``, ``OPERATING_ROUTE_SECTION``,
    ``OPERATING_HARDNESS``); config/operating_profile_example.yaml shows every key.

    Args:
        value: The mapping (keys ``speed_profile``, ``resistance``, ``route``,
            ``radius_reduction``, ``hardness``, ``traction_torque_nm``).
        name: Input name of errors.
        source: The scenario file, named in errors.

    Returns:
        The profile.

    Raises:
        ConfigError: An unknown key or a bad value (named ``operating.<key>``).
        InputError: A value the schema accepts that the profile does not (unsorted knots, a
            transition longer than its section, hardness amplitudes summing to 1 or more).
    """
    from polywear_ros.io.schemas import (  # noqa: PLC0415
        OPERATING_HARDNESS,
        OPERATING_RESISTANCE,
        OPERATING_ROUTE_SECTION,
        OPERATING_SPEED_PROFILE,
        OPERATING_TOP,
    )

    if not isinstance(value, Mapping):
        raise ConfigError(source, name, value, "a mapping")
    subs = ("speed_profile", "resistance", "route", "hardness")
    top = _section(OPERATING_TOP, {k: v for k, v in value.items() if k not in subs}, name, source)
    profiles: list[tuple[tuple[float, float], ...]] = []
    sp = value.get("speed_profile")
    items = [] if sp is None else (sp if isinstance(sp, list) else [sp])
    for i, item in enumerate(items):
        label = f"{name}.speed_profile" + (f"[{i}]" if isinstance(sp, list) else "")
        knots = _section(OPERATING_SPEED_PROFILE, item, label, source)
        xs, vs = knots["distance_m"], knots["speed_mps"]
        if len(xs) != len(vs) or not xs:
            raise ConfigError(
                source,
                f"{label}.speed_mps",
                f"{len(vs)} speeds",
                f"one speed per distance_m value ({len(xs)}), at least one",
            )
        profiles.append(tuple(zip(xs, vs, strict=True)))
    resistance = None
    if value.get("resistance") is not None:
        r = _section(OPERATING_RESISTANCE, value["resistance"], f"{name}.resistance", source)
        resistance = RunningResistance(**r)
    raw_route = value.get("route") or []
    if not isinstance(raw_route, list):
        raise ConfigError(source, f"{name}.route", raw_route, "a list of sections")
    route = []
    for i, sec in enumerate(raw_route):
        label = f"{name}.route[{i}]"
        if isinstance(sec, Mapping) and "length_m" not in sec:
            raise ConfigError(source, f"{label}.length_m", None, "a section length (m)")
        given = sec
        if isinstance(sec, Mapping) and sec.get("radius_m", 0.0) is None:
            given = {k: v for k, v in sec.items() if k != "radius_m"}
        c = _section(OPERATING_ROUTE_SECTION, given, label, source)
        route.append(
            RouteSection(
                length_m=c["length_m"],
                radius_m=None if c["radius_m"] == 0.0 else c["radius_m"],
                cant_m=c["cant_m"],
                transition_m=c["transition_m"],
            )
        )
    hardness = None
    if value.get("hardness") is not None:
        h = _section(OPERATING_HARDNESS, value["hardness"], f"{name}.hardness", source)
        orders = []
        for n in h["orders"]:
            if n != int(n):
                raise ConfigError(source, f"{name}.hardness.orders", n, "integer orders >= 1")
            orders.append(int(n))
        hardness = HardnessVariation(
            orders=tuple(orders),
            amplitudes=tuple(h["amplitudes"]),
            phases_rad=tuple(h["phases_rad"]),
        )
    return OperatingProfile(
        speed_profile=tuple(profiles),
        resistance=resistance,
        route=tuple(route),
        radius_reduction=bool(top["radius_reduction"]),
        hardness=hardness,
        traction_torque_nm=float(top["traction_torque_nm"]),
    )


def resistance_torque_nm(
    model: DynamicsModel, resistance: RunningResistance | None, speed_mps: float
) -> float:
    """Torque per axle that overcomes the running resistance, T_res = r F_res(V) (N m).

    Args:
        model: The dynamics model (``wheelset.radius_m``, ``vehicle_mass_per_axle_kg``).
        resistance: The resistance (None: 0.0 exactly).
        speed_mps: V (m/s).

    Returns:
        T_res (N m), >= 0 (tractive).
    """
    if resistance is None:
        return 0.0
    r = float(model.parameters["wheelset.radius_m"])
    return r * resistance.force_n(model.vehicle_mass_per_axle_kg, speed_mps)


def _run_profile(
    knots: Sequence[tuple[float, float]], start_speed: float, rate: float
) -> SpeedProfile | None:
    """The speed profile in time through the position knots, knots moved to output samples."""
    if not knots or len({float(v) for _, v in knots}) == 1:
        return None  # constant: the iteration runs at the knots' speed (start_speed)
    xs = [float(x) for x, _ in knots]
    vs = [float(v) for _, v in knots]
    times = [0.0]
    speeds = [vs[0]]
    x_prev, t_prev = 0.0, 0.0
    if xs[0] > 0.0:
        t_prev = xs[0] / vs[0]
        times.append(t_prev)
        speeds.append(vs[0])
    x_prev = xs[0]
    for x, v in zip(xs[1:], vs[1:], strict=True):
        t_prev += 2.0 * (x - x_prev) / (speeds[-1] + v)
        times.append(t_prev)
        speeds.append(v)
        x_prev = x
    # knots moved to the nearest output sample (as D23), each keeping its speed: the held speeds
    # are exact and a piece's acceleration is its speed change over the rounded duration
    idx = np.rint(np.asarray(times) * rate).astype(np.int64)
    if np.any(np.diff(idx) <= 0):
        k = int(np.flatnonzero(np.diff(idx) <= 0)[0])
        raise InputError(
            "operating.speed_profile",
            f"two knots within one output period ({times[k]:.6g} s, {times[k + 1]:.6g} s)",
            "knots at least one output sample apart",
        )
    return SpeedProfile.samples(idx / rate, speeds)


def _route_curves(
    model: DynamicsModel, route: Sequence[RouteSection]
) -> list[tuple[float, float, Curve]]:
    """(from x, to x, curve) of every curved section: where wheelset 1's contact must run it."""
    transitions = isinstance(model, Locomotive)
    behind = max((o for _, _, o in model.rail_inputs()), default=0.0)
    out: list[tuple[float, float, Curve]] = []
    x = 0.0
    for i, s in enumerate(route):
        if s.radius_m is not None:
            if transitions:
                curve: Curve = CurveTrack(
                    s.radius_m,
                    s.cant_m,
                    transition_m=s.transition_m,
                    circular_m=s.length_m - 2.0 * s.transition_m,
                    start_m=x,
                )
                window = (x, x + s.length_m + behind)
            else:
                if s.transition_m != 0.0:
                    raise InputError(
                        f"operating.route[{i}].transition_m",
                        s.transition_m,
                        f"0 for the {model.name} model (no transition curves; the locomotive "
                        "has them)",
                    )
                curve = Curve(s.radius_m, s.cant_m)
                window = (x, x + s.length_m)
            if out and window[0] < out[-1][1]:
                raise InputError(
                    f"operating.route[{i}]",
                    f"a curve from {x:g} m",
                    f"a straight of at least the vehicle's length ({behind:g} m) between curves",
                )
            out.append((window[0], window[1], curve))
        x += s.length_m
    return out


def simulate_operating_wear(  # noqa: PLR0917 - one run, its inputs
    model: DynamicsModel,
    speed_mps: float,
    distance_m: float,
    irregularity: Any,
    oor: Mapping[str, npt.ArrayLike] | None,
    wear: WearSettings,
    operating: OperatingProfile,
    *,
    iteration: int = 0,
    settling_s: float = 0.3,
    output_rate_hz: float = 5000.0,
    dt_s: float = 1e-4,
    chunk_s: float = 20.0,
    on_chunk: Callable[[float], None] | None = None,
) -> WearRun:
    """:func:`~polywear_ros.programs.prediction.wear_run.simulate_wear` with an operating profile.

    The run starts from the static equilibrium at x = 0 at the iteration's start speed (the
    first knot's speed, else ``speed_mps``), runs the lead-in of ``settling_s`` (discarded) and
    then until ``distance_m`` more track is covered. It is made of pieces, each one
    :func:`~polywear_ros.physics.dynamics.simulate` call from the previous piece's last state,
    cut at the chunks (``chunk_s``), the speed knots (moved to output samples), the route's curve
    windows and, in an acceleration, every 0.5 m/s; each piece has one acceleration, one curve
    and the resistance torque at its mid speed. A piece without acceleration, curve or torque is
    the constant-speed call of ``simulate_wear`` (so a flat profile gives its result bit for bit
    on a perfect track). The wear is the local wear at each sample's speed, times the hardness
    factor H0 / H(theta).

    Args:
        model: Dynamics model (its radius already reduced, if so).
        speed_mps: The iteration's speed V (m/s) where the profile has no knots.
        distance_m: Distance after the lead-in (m).
        irregularity: Track irregularity or None.
        oor: Wheel id -> profile (m).
        wear: Wear settings.
        operating: The operating profile.
        iteration: Iteration number (0-based; picks the speed profile).
        settling_s: Lead-in (s), discarded.
        output_rate_hz: Output rate (Hz).
        dt_s: Integration step (s).
        chunk_s: Longest piece (s).
        on_chunk: Called with the distance after the lead-in after every piece (m).

    Returns:
        The :class:`WearRun`, with ``speed_mps``, ``drive_torque_nm``, the longitudinal
        creepages and the wheel-rail forces filled.

    Raises:
        InputError: A bad input or a route the model cannot run.
        ModelError: The dynamics failed.
    """
    from polywear_ros.physics.dynamics import ContactLossWarning, simulate  # noqa: PLC0415

    rate = positive_float("output_rate_hz", output_rate_hz)
    settle = finite_float("settling_s", settling_s, "a duration >= 0 (s)", minimum=0.0)
    dist = positive_float("distance_m", distance_m)
    v0 = operating.start_speed_mps(iteration, positive_float("speed_mps", speed_mps))
    profile = _run_profile(operating.knots(iteration), v0, rate)
    curves = _route_curves(model, operating.route)

    def x_at(t: FloatArray) -> FloatArray:
        return v0 * t if profile is None else np.asarray(profile.distance_at(t))

    def v_at(t: float) -> float:
        return v0 if profile is None else float(profile.speed_at(t))

    lead = math.ceil(settle * rate - 1e-9)
    x_lead = float(x_at(np.array([lead / rate]))[0])
    t_end = (x_lead + dist) / v0 if profile is None else profile.time_at_distance(x_lead + dist)
    total = math.ceil(t_end * rate - 1e-9)
    if profile is None:  # as run_periods: (distance / V + settling) rate
        total = math.ceil((dist / v0 + settle) * rate)
    # piece boundaries (output sample indices)
    cuts = {0, total}
    cuts.update(range(0, total, max(1, round(positive_float("chunk_s", chunk_s) * rate))))
    if profile is not None:
        knot_idx = np.rint(profile.time_s * rate).astype(np.int64)
        cuts.update(int(k) for k in knot_idx if 0 < k < total)
        acc = profile.accelerations_mps2
        for j, a in enumerate(acc):
            if a != 0.0:
                lo, hi = int(knot_idx[j]), int(knot_idx[j + 1])
                steps = max(1, math.ceil(abs(a) * (hi - lo) / rate / _MAX_PIECE_SPEED_CHANGE_MPS))
                cuts.update(round(lo + (hi - lo) * s / steps) for s in range(1, steps))
    sample_x = x_at(np.arange(total + 1) / rate)
    for lo_x, hi_x, _ in curves:
        for edge in (lo_x, hi_x):
            k = int(np.searchsorted(sample_x, edge))
            if 0 < k < total:
                cuts.add(k)
    bounds = sorted(c for c in cuts if 0 <= c <= total)

    ids = tuple(model.wheel_ids)
    parts: dict[str, list[list[FloatArray]]] = {w: [[] for _ in range(6)] for w in ids}
    times: list[FloatArray] = []
    dists: list[FloatArray] = []
    speeds: list[FloatArray] = []
    torques: list[FloatArray] = []
    state = None
    x = 0.0
    index = 0
    lost = False
    for lo, hi in itertools.pairwise(bounds):
        periods = hi - lo
        t0, t1 = lo / rate, hi / rate
        va, vb = v_at(t0), v_at(t1)
        mid_x = 0.5 * (float(sample_x[lo]) + float(sample_x[hi]))
        curve = next((c for a, b, c in curves if a <= mid_x < b), None)
        torque = operating.traction_torque_nm + resistance_torque_nm(
            model, operating.resistance, 0.5 * (va + vb)
        )
        sub = None if va == vb else SpeedProfile.samples([0.0, t1 - t0], [va, vb])
        length = periods * va / rate if sub is None else float(sub.distance_at(t1 - t0))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ContactLossWarning)
            res = simulate(
                model,
                va,
                length,
                irregularity,
                oor,
                torque,
                curve,
                dt_s=dt_s,
                output_rate_hz=rate,
                start_distance_m=x if sub is None else float(sample_x[lo]),
                initial_state=state,
                speed_profile=sub,
            )
        lost |= res.contact_lost or any(issubclass(w.category, ContactLossWarning) for w in caught)
        n = res.time_s.size
        if n != periods + 1:
            raise InputError(
                "operating", f"a piece of {n - 1} samples", f"{periods} samples (internal)"
            )
        first = 0 if state is None else 1
        g = np.arange(index, index + n - first)
        keep = np.flatnonzero(g >= lead) + first
        v_samples = np.broadcast_to(np.asarray(res.speed_mps, dtype=np.float64), (n,))
        if keep.size:
            times.append((index - first + keep) / rate)
            dists.append(res.distance_m[keep])
            speeds.append(np.array(v_samples[keep]))
            torques.append(np.array(res.drive_torque_nm[keep]))
            for w in ids:
                c = res.contact[w]
                depth = contact_wear(model, c, va if sub is None else v_samples[keep], wear, keep)
                if operating.hardness is not None:
                    depth = depth * operating.hardness.wear_factor(c.rolling_angle_rad[keep])
                parts[w][0].append(c.rolling_angle_rad[keep])
                parts[w][1].append(depth)
                parts[w][2].append(c.normal_force_n[keep])
                parts[w][3].append(c.creepage_longitudinal[keep])
                parts[w][4].append(c.force_vertical_n[keep])
                parts[w][5].append(c.force_lateral_n[keep])
        index += n - first
        state = res.state[-1].copy()
        x = float(res.distance_m[-1])
        if on_chunk is not None:
            on_chunk(max(0.0, x - x_lead))
    if lost:
        warnings.warn(
            f"{model.name}: wheel-rail contact lost during the run",
            ContactLossWarning,
            stacklevel=2,
        )

    def cat(arrs: list[FloatArray]) -> FloatArray:
        return np.concatenate(arrs) if arrs else np.zeros(0)

    return WearRun(
        time_s=cat(times),
        distance_m=cat(dists),
        rolling_angle_rad={w: cat(parts[w][0]) for w in ids},
        wear_m={w: cat(parts[w][1]) for w in ids},
        normal_force_n={w: cat(parts[w][2]) for w in ids},
        contact_lost=lost,
        lead_in_samples=lead,
        speed_mps=cat(speeds),
        drive_torque_nm=cat(torques),
        creepage_longitudinal={w: cat(parts[w][3]) for w in ids},
        force_vertical_n={w: cat(parts[w][4]) for w in ids},
        force_lateral_n={w: cat(parts[w][5]) for w in ids},
    )
