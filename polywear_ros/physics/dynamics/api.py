"""Public entry points of the dynamics: ``load_model``, ``simulate``, ``frequency_response``.

Model-independent: everything model-specific comes through the registry
(:mod:`polywear_ros.physics.dynamics.registry`) and the shared diagnostic layout
(:mod:`polywear_ros.physics.dynamics.wheel_rail`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml

from polywear_ros.core.errors import ConfigError, InputError, ModelError
from polywear_ros.physics.contact.creep import creep_force_kernel
from polywear_ros.physics.dynamics.integrator import MAX_STEP_S, output_plan
from polywear_ros.physics.dynamics.linearize import (
    LinearSystem,
    balanced_vector,
    evaluate,
    frf,
    linearize,
    static_equilibrium,
)
from polywear_ros.physics.dynamics.profile import SpeedProfile
from polywear_ros.physics.dynamics.registry import Curve, DynamicsModel, build_model
from polywear_ros.physics.dynamics.tables import oor_table, track_table
from polywear_ros.physics.dynamics.wheel_rail import (
    BOX_ACC_X,
    BOX_ACC_Y,
    BOX_ACC_Z,
    BOX_DIAG,
    D_A,
    D_B,
    D_FX,
    D_FY_TOTAL,
    D_N,
    D_RC,
    D_SPIN,
    D_XI_X,
    D_XI_Y,
    FL_FY,
    FL_FZ,
    FL_N,
    FL_PENETRATION,
    FLANGE_DIAG,
    WHEEL_DIAG,
)

__all__ = [
    "FRF_OUTPUTS",
    "AxleBoxAcceleration",
    "BodyAcceleration",
    "ContactLossWarning",
    "SimulationResult",
    "WheelContact",
    "acceleration_torque_nm",
    "frequency_response",
    "load_model",
    "simulate",
]

FloatArray = npt.NDArray[np.float64]

FRF_OUTPUTS = (
    "normal_force",
    "creepage_longitudinal",
    "creepage_lateral",
    "spin",
    "axlebox_acceleration",
    "wear_depth",
)
_FRF_COLUMNS = {
    "normal_force": D_N,
    "creepage_longitudinal": D_XI_X,
    "creepage_lateral": D_XI_Y,
    "spin": D_SPIN,
}


class ContactLossWarning(UserWarning):
    """A wheel lost contact with the rail (N = 0) during a simulation."""


def load_model(config: str | Path | Mapping[str, Any]) -> DynamicsModel:
    """Build a dynamics model from a parameter file or its loaded content.

    The file is a ROS 2 parameter file (``/**: {ros__parameters: {dynamics: {...}}}``) whose
    ``dynamics.model`` names the model (``wheelset_cosleeper``); a mapping may be the whole
    document, the ``ros__parameters`` mapping or the ``dynamics`` section itself.

    Args:
        config: Path of the YAML file, or the loaded mapping.

    Returns:
        The built :class:`~polywear_ros.physics.dynamics.registry.DynamicsModel` (e.g.
        :class:`polywear_ros.physics.dynamics.models.wheelset_cosleeper.WheelsetCosleeper`).

    Raises:
        ConfigError: Unreadable file, no ``dynamics`` section, or a bad parameter.
        InputError: Unknown model name.
    """
    if isinstance(config, str | Path):
        source = str(config)
        try:
            document = yaml.safe_load(Path(config).read_text(encoding="utf-8"))
        except OSError as exc:
            raise ConfigError(
                source, "<file>", source, f"a readable file ({exc.strerror})"
            ) from exc
        except yaml.YAMLError as exc:
            raise ConfigError(source, "<file>", "unparsable YAML", f"valid YAML ({exc})") from exc
    elif isinstance(config, Mapping):
        source, document = "<dict>", config
    else:
        raise InputError("config", config, "a path to a parameter file or a mapping")
    section = _dynamics_section(document, source)
    if "model" not in section:
        raise ConfigError(source, "dynamics.model", None, "a model name (wheelset_cosleeper)")
    return build_model(section["model"], section, source)


def _dynamics_section(document: Any, source: str) -> Mapping[str, Any]:
    if not isinstance(document, Mapping):
        raise ConfigError(source, "<top level>", type(document).__name__, "a mapping")
    if "model" in document:
        return document
    if isinstance(document.get("dynamics"), Mapping):
        return document["dynamics"]
    for section in document.values():
        if isinstance(section, Mapping):
            params = section.get("ros__parameters", section)
            if isinstance(params, Mapping) and isinstance(params.get("dynamics"), Mapping):
                return params["dynamics"]
    raise ConfigError(source, "dynamics", None, "a 'dynamics' section with the model parameters")


@dataclass(frozen=True, eq=False)
class WheelContact:
    """The nine contact parameters of seed 3.2.2 and the wheel-rail forces of one wheel.

    Every array has shape (n,) at the output rate.

    Attributes:
        normal_force_n: Normal force N (N), >= 0 (0 while the contact is lost).
        creepage_longitudinal: xi_x (-), braking > 0.
        creepage_lateral: xi_y (-).
        spin_1pm: Spin creepage (1/m).
        semi_axis_a_m: Hertz semi-axis a along x (m); 0 without contact.
        semi_axis_b_m: Hertz semi-axis b (m).
        c11: Kalker C11 (-), constant (a/b does not depend on the load).
        c22: Kalker C22 (-).
        c23: Kalker C23 (-).
        rolling_angle_rad: Unwrapped rolling angle phi (rad), phi(0) = 0; theta = phi mod 2 pi.
        rolling_radius_m: Rolling radius at the contact r0 + dr(theta) +- gamma y (m).
        force_longitudinal_n: Longitudinal creep force on the wheel (N).
        force_lateral_n: Lateral wheel-rail force on the wheel, creep + normal component (N).
        force_vertical_n: Vertical wheel-rail force on the wheel (N), = N to first order,
            plus the flange contact's vertical force in models with flange contact.
        contact_lost: Per sample, True where N = 0.
        flange_normal_force_n: Flange contact normal force (N), >= 0; None for models
            without flange contact.
        flange_penetration_m: Lateral flange penetration s y_rel - clearance (m), < 0 while
            the flange is clear of the rail; None without flange contact.
        flange_force_lateral_n: The flange contact's part of ``force_lateral_n`` (N); None
            without flange contact.
    """

    normal_force_n: FloatArray
    creepage_longitudinal: FloatArray
    creepage_lateral: FloatArray
    spin_1pm: FloatArray
    semi_axis_a_m: FloatArray
    semi_axis_b_m: FloatArray
    c11: FloatArray
    c22: FloatArray
    c23: FloatArray
    rolling_angle_rad: FloatArray
    rolling_radius_m: FloatArray
    force_longitudinal_n: FloatArray
    force_lateral_n: FloatArray
    force_vertical_n: FloatArray
    contact_lost: npt.NDArray[np.bool_]
    flange_normal_force_n: FloatArray | None = None
    flange_penetration_m: FloatArray | None = None
    flange_force_lateral_n: FloatArray | None = None


@dataclass(frozen=True, eq=False)
class AxleBoxAcceleration:
    """Acceleration of one axle box (axle end), arrays of shape (n,) in m/s^2.

    Attributes:
        vertical_mps2: z (up). lateral_mps2: y (left). longitudinal_mps2: x (forward; the
            inertial acceleration, a speed profile's acceleration included).
    """

    vertical_mps2: FloatArray
    lateral_mps2: FloatArray
    longitudinal_mps2: FloatArray


@dataclass(frozen=True, eq=False)
class BodyAcceleration:
    """Acceleration of a point of a vehicle body (bogie frame, cab, motor), shape (n,), m/s^2.

    Attributes:
        vertical_mps2: z (up). lateral_mps2: y (left). longitudinal_mps2: x (forward, the
            inertial acceleration: a speed profile's acceleration for bodies without a
            longitudinal freedom, 0 at constant speed).
    """

    vertical_mps2: FloatArray
    lateral_mps2: FloatArray
    longitudinal_mps2: FloatArray


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Result of :func:`simulate`.

    Attributes:
        model: Model name.
        time_s: Sample times (n,), from 0 at the output rate.
        distance_m: Contact position along the track (n,) (start_distance_m + V t; with a
            speed profile start_distance_m + the exact integral of V(t)).
        speed_mps: V (m/s), a float at constant speed; with a speed profile the speed V(t) at
            the samples, an array (n,).
        contact: Wheel id -> :class:`WheelContact`.
        axlebox: Axle-end id (named after its wheel) -> :class:`AxleBoxAcceleration`.
        state: Model state at the samples (n, n_state).
        equilibrium: The static equilibrium state the run started from.
        static_normal_force_n: Wheel id -> normal force at the start equilibrium (N).
        contact_lost: True if any wheel had N = 0 at any sample.
        dt_s: Integration step used (s).
        output_rate_hz: Output rate (Hz).
        seed: The seed given (recorded; the models have no random input of their own).
        bodies: Point id -> :class:`BodyAcceleration` for models with vehicle bodies
            (``locomotive``: ``bogie_frame_1``, ``bogie_frame_2``, ``cab_front``, ``cab_rear``,
            ``motor_1`` .. ``motor_4``); empty for the single wheelset.
        drive_torque_nm: Torque on each axle about +y at the samples (n,), N m: the given
            traction_torque_nm plus, with a speed profile, the torque that accelerates the
            vehicle, :func:`acceleration_torque_nm` of the sample's segment.
    """

    model: str
    time_s: FloatArray
    distance_m: FloatArray
    speed_mps: float | FloatArray
    contact: Mapping[str, WheelContact]
    axlebox: Mapping[str, AxleBoxAcceleration]
    state: FloatArray
    equilibrium: FloatArray
    static_normal_force_n: Mapping[str, float]
    contact_lost: bool
    dt_s: float
    output_rate_hz: float
    seed: int
    bodies: Mapping[str, BodyAcceleration] = field(default_factory=dict)
    drive_torque_nm: FloatArray = field(default_factory=lambda: np.zeros(0))

    def mean_speed_mps(self, lo: int = 0, hi: int | None = None) -> float:
        """Mean speed over the samples [lo, hi) (m/s): ``speed_mps`` itself at constant speed.

        Args:
            lo: First sample.
            hi: End sample (exclusive), None for the last sample included.

        Returns:
            The mean of V(t) over the rows (the constant V exactly without a speed profile).
        """
        if isinstance(self.speed_mps, float):
            return self.speed_mps
        rows = self.speed_mps[lo:hi]
        return float(np.mean(rows)) if rows.size else float(self.speed_mps[lo])


def _positive(name: str, value: Any, unit: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(name, value, f"a finite number > 0 ({unit})") from None
    if isinstance(value, bool) or not math.isfinite(v) or v <= 0.0:
        raise InputError(name, value, f"a finite number > 0 ({unit})")
    return v


def _finite(name: str, value: Any, unit: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(name, value, f"a finite number ({unit})") from None
    if not math.isfinite(v):
        raise InputError(name, value, f"a finite number ({unit})")
    return v


def _check_model(model: Any) -> None:
    if not isinstance(model, DynamicsModel):
        raise InputError("model", model, "a model from polywear_ros.physics.dynamics.load_model")


def _check_curve(curve: Any) -> Curve | None:
    if curve is None or isinstance(curve, Curve):
        return curve
    if isinstance(curve, Mapping):
        try:
            return Curve(**curve)
        except TypeError as exc:
            raise InputError("curve", curve, "a Curve or {radius_m, cant_m}") from exc
    raise InputError("curve", curve, "None, a Curve or {radius_m, cant_m}")


def simulate(  # noqa: PLR0917 - the documented signature
    model: DynamicsModel,
    speed_mps: float,
    distance_m: float,
    irregularity: Any = None,
    oor: Mapping[str, npt.ArrayLike] | None = None,
    traction_torque_nm: float = 0.0,
    curve: Curve | Mapping[str, float] | None = None,
    dt_s: float = 1e-4,
    output_rate_hz: float = 5000.0,
    seed: int = 0,
    *,
    allow_large_step: bool = False,
    start_distance_m: float = 0.0,
    initial_state: npt.ArrayLike | None = None,
    speed_profile: SpeedProfile | None = None,
) -> SimulationResult:
    """Time integration at constant speed (or a speed profile) from the static equilibrium.

    Seed 3.2.2 step 1.

    The equilibrium is found at the start position (the rail heights and the OOR under the
    contacts at t = 0), so a track that does not start at zero height gives no start jump.

    Classical RK4 at a fixed step in one numba loop (the model's cached ``run``, which inlines
    :func:`polywear_ros.physics.dynamics.integrator.rk4_loop`); the step is reduced, if needed,
    so that it divides the output period and the outputs are exact samples of the integrated
    solution. The irregularity is read under the contacts at x = start_distance_m + V t, the
    OOR at the wheel's material angle theta = phi(t) mod 2 pi (docs/conventions.md 5). A lost
    contact gives N = 0 (never negative, never NaN), a :class:`ContactLossWarning`
    and ``contact_lost=True``.

    Speed profile (docs/decisions.md D23): the run follows V(t) as consecutive segments of
    constant acceleration, each one ``model.run`` call that goes on from the previous segment's
    last state, so that the output stays one uniform grid: the profile's knots are moved to the
    nearest output sample (the run follows the piecewise-linear speed through V at those
    samples; a knot on a sample is kept exactly), consecutive pieces of the same acceleration
    are one segment (a constant profile is one call, bit for bit the constant-speed run). In a
    segment of acceleration a the model sees V(t) = V_j + a t and x(t) = x_j + V_j t + a t^2 / 2
    (t from the segment's start), and every axle gets the extra torque
    :func:`acceleration_torque_nm` (r0 M a + I a / r0) on top of ``traction_torque_nm``. The run
    lasts until the profile has covered ``distance_m`` (its last speed is held after its end).
    The static equilibrium is that of the start speed with ``traction_torque_nm`` alone.

    Args:
        model: A model from :func:`load_model`.
        speed_mps: V (m/s), > 0.
        distance_m: Distance to run (m), > 0; the duration is distance / V.
        irregularity: A :class:`polywear_ros.physics.excitation.TrackIrregularity` or None
        (perfect).
        oor: Wheel id -> radius deviation over one revolution (m), N points, value k at
            theta_k = 2 pi (k + 0.5)/N; missing wheels are round.
        traction_torque_nm: Torque on each axle about +y (N m), > 0 tractive.
        curve: A steady :class:`Curve` (or {radius_m, cant_m}) or None.
        dt_s: Largest integration step (s), <= 1e-4 unless allow_large_step.
        output_rate_hz: Output rate (Hz), <= 1 / dt_s.
        seed: Recorded in the result (no random input in the model itself).
        allow_large_step: Accept dt_s > 1e-4 s (the caller has shown it stable and accurate).
        start_distance_m: Contact position at t = 0 (m).
        initial_state: Start state instead of the equilibrium (a run continued in chunks, tests);
            the result's ``equilibrium`` is then this state when Newton finds none.
        speed_profile: A :class:`~polywear_ros.physics.dynamics.profile.SpeedProfile` V(t), t
            from the run's start, or None for the constant ``speed_mps``; ``speed_mps`` must then
            be its start speed.

    Returns:
        The :class:`SimulationResult`.

    Raises:
        InputError: Bad speed, distance, step, rate, OOR (NaN, unknown wheel) or irregularity,
            a speed profile that is not a SpeedProfile or does not start at speed_mps.
        ModelError: No static equilibrium, or the integration became non-finite.
    """
    _check_model(model)
    speed = _positive("speed_mps", speed_mps, "m/s")
    distance = _positive("distance_m", distance_m, "m")
    dt = _positive("dt_s", dt_s, "s")
    if dt > MAX_STEP_S * (1 + 1e-12) and not allow_large_step:
        raise InputError("dt_s", dt_s, f"a step <= {MAX_STEP_S:g} s (or allow_large_step=True)")
    rate = _positive("output_rate_hz", output_rate_hz, "Hz")
    torque = _finite("traction_torque_nm", traction_torque_nm, "N m")
    x_start = _finite("start_distance_m", start_distance_m, "m")
    crv = _check_curve(curve)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise InputError("seed", seed, "an integer")
    profile = _check_profile(speed_profile, speed)
    irr, x0, dx = track_table(irregularity)
    otab = oor_table(oor, model.wheel_ids)
    p = model.parameter_vector(speed, torque, crv, x0, dx, x_start)
    if initial_state is None:
        equilibrium = static_equilibrium(model, p, irr=irr, oor=otab, include_imbalance=True)
        y0 = equilibrium.copy()
    else:
        y0 = np.asarray(initial_state, dtype=np.float64).copy()
        if y0.shape != (model.n_state,) or not np.all(np.isfinite(y0)):
            raise InputError(
                "initial_state", initial_state, f"a finite state of shape ({model.n_state},)"
            )
        # a run that goes on from a given state does not need the equilibrium; it is only
        # reported (and the static loads read at it), so a start position where Newton does
        # not converge (a worn wheel's start angle on a rough track) must not stop the run
        try:
            equilibrium = static_equilibrium(model, p, irr=irr, oor=otab, include_imbalance=True)
        except ModelError:
            equilibrium = y0.copy()
    duration = distance / speed if profile is None else profile.time_at_distance(distance)
    plan = output_plan(duration, dt, rate)
    speeds: float | FloatArray = speed
    if profile is None:
        t, ys, ds, n_valid = model.run(
            y0, p, irr, otab, 0.0, plan.dt_s, plan.n_sub, plan.n_out, model.n_diag
        )
        _check_finite(model, plan.dt_s, plan.output_period_s, n_valid, plan.n_out, ds, first=0)
        distances = x_start + speed * t
        drive = np.full(plan.n_out, torque)
    else:
        run_profile, bounds = _segments(profile, plan.n_out, plan.n_sub * plan.dt_s)
        accels = run_profile.accelerations_mps2
        t = np.arange(plan.n_out, dtype=np.float64) * plan.n_sub * plan.dt_s
        ys = np.empty((plan.n_out, model.n_state))
        ds = np.empty((plan.n_out, model.n_diag))
        drive = np.empty(plan.n_out)
        y = y0
        for j in range(bounds.size - 1):
            lo, hi = int(bounds[j]), int(bounds[j + 1])
            t_j = float(run_profile.time_s[j])
            a_j = float(accels[j]) if j < accels.size else 0.0
            torque_j = torque + acceleration_torque_nm(model, a_j)
            p_j = model.parameter_vector(
                float(run_profile.speed_mps[j]),
                torque_j,
                crv,
                x0,
                dx,
                x_start + run_profile.distance_at(t_j),
                accel_mps2=a_j,
            )
            _, ys_j, ds_j, n_valid = model.run(
                y, p_j, irr, otab, 0.0, plan.dt_s, plan.n_sub, hi - lo + 1, model.n_diag
            )
            _check_finite(
                model, plan.dt_s, plan.output_period_s, n_valid, hi - lo + 1, ds_j, first=lo
            )
            ys[lo : hi + 1] = ys_j  # the segment's last row is the next one's first
            ds[lo : hi + 1] = ds_j
            drive[lo : hi + 1] = torque_j
            y = ys_j[-1].copy()
        distances = x_start + run_profile.distance_at(t)
        speeds = run_profile.speed_at(t)
    contact: dict[str, WheelContact] = {}
    c = model.contact
    lost_any = False
    static_n: dict[str, float] = {}
    _, diag_eq = _diag_at(model, p, equilibrium, irr, otab)
    flange_base = model.flange_diag_base
    for w, wid in enumerate(model.wheel_ids):
        k = w * WHEEL_DIAG
        n = np.maximum(ds[:, k + D_N], 0.0)
        lost = n <= 0.0
        lost_any |= bool(lost.any())
        ones = np.ones_like(n)
        flange: dict[str, FloatArray] = {}
        vertical = n
        if flange_base is not None:
            kf = flange_base + w * FLANGE_DIAG
            flange = {
                "flange_normal_force_n": ds[:, kf + FL_N],
                "flange_penetration_m": ds[:, kf + FL_PENETRATION],
                "flange_force_lateral_n": ds[:, kf + FL_FY],
            }
            vertical = n + ds[:, kf + FL_FZ]
        contact[wid] = WheelContact(
            normal_force_n=n,
            creepage_longitudinal=ds[:, k + D_XI_X],
            creepage_lateral=ds[:, k + D_XI_Y],
            spin_1pm=ds[:, k + D_SPIN],
            semi_axis_a_m=ds[:, k + D_A],
            semi_axis_b_m=ds[:, k + D_B],
            c11=c.c11 * ones,
            c22=c.c22 * ones,
            c23=c.c23 * ones,
            rolling_angle_rad=ys[:, model.rolling_angle_index[w]],
            rolling_radius_m=ds[:, k + D_RC],
            force_longitudinal_n=ds[:, k + D_FX],
            force_lateral_n=ds[:, k + D_FY_TOTAL],
            force_vertical_n=vertical,
            contact_lost=lost,
            **flange,
        )
        static_n[wid] = float(diag_eq[k + D_N])
    base = len(model.wheel_ids) * WHEEL_DIAG
    boxes = {
        bid: AxleBoxAcceleration(
            vertical_mps2=ds[:, base + j * BOX_DIAG + BOX_ACC_Z],
            lateral_mps2=ds[:, base + j * BOX_DIAG + BOX_ACC_Y],
            longitudinal_mps2=ds[:, base + j * BOX_DIAG + BOX_ACC_X],
        )
        for j, bid in enumerate(model.axle_end_ids())
    }
    base += len(model.axle_end_ids()) * BOX_DIAG
    point_ids = model.body_point_ids()
    bodies = {
        pid: BodyAcceleration(
            vertical_mps2=ds[:, base + j * BOX_DIAG + BOX_ACC_Z],
            lateral_mps2=ds[:, base + j * BOX_DIAG + BOX_ACC_Y],
            longitudinal_mps2=ds[:, base + j * BOX_DIAG + BOX_ACC_X],
        )
        for j, pid in enumerate(point_ids)
    }
    if lost_any:
        frac = {wid: float(np.mean(contact[wid].contact_lost)) for wid in model.wheel_ids}
        warnings.warn(
            f"{model.name}: wheel-rail contact lost (N = 0) in a fraction of the samples "
            + ", ".join(f"{w}: {f:.3f}" for w, f in frac.items()),
            ContactLossWarning,
            stacklevel=2,
        )
    return SimulationResult(
        model=model.name,
        time_s=t,
        distance_m=distances,
        speed_mps=speeds,
        contact=contact,
        axlebox=boxes,
        state=ys,
        equilibrium=equilibrium,
        static_normal_force_n=static_n,
        contact_lost=lost_any,
        dt_s=plan.dt_s,
        output_rate_hz=rate,
        seed=int(seed),
        bodies=bodies,
        drive_torque_nm=drive,
    )


def acceleration_torque_nm(model: DynamicsModel, accel_mps2: float) -> float:
    """Torque per axle that accelerates the vehicle at a, T_a = r0 M a + I a / r0 (N m).

    Newton's second law for the vehicle mass per axle M (the creep force M a at the rolling
    radius r0) and for the axle's spin inertia I (with the reflected motor inertia, the angular
    acceleration a / r0); no running resistance, grade or curving resistance.

    Args:
        model: The model (``vehicle_mass_per_axle_kg``, ``spin_inertia_kgm2``,
            ``wheelset.radius_m``).
        accel_mps2: Acceleration a (m/s^2), < 0 braking.

    Returns:
        T_a (N m), > 0 tractive, < 0 braking (0.0 exactly for a = 0).
    """
    r0 = float(model.parameters["wheelset.radius_m"])
    return r0 * model.vehicle_mass_per_axle_kg * accel_mps2 + (
        model.spin_inertia_kgm2 * accel_mps2 / r0
    )


def _check_profile(profile: Any, speed: float) -> SpeedProfile | None:
    if profile is None:
        return None
    if not isinstance(profile, SpeedProfile):
        raise InputError(
            "speed_profile", profile, "None or a polywear_ros.physics.dynamics.SpeedProfile"
        )
    if abs(profile.start_speed_mps - speed) > 1e-9 * speed:
        raise InputError(
            "speed_mps", speed, f"the speed profile's start speed {profile.start_speed_mps:g} m/s"
        )
    return profile


def _segments(
    profile: SpeedProfile, n_out: int, period_s: float
) -> tuple[SpeedProfile, npt.NDArray[np.int64]]:
    """The profile as run and its segments' first sample indices (and the last sample).

    The knots are moved to the nearest output sample (D23); the run's profile goes through the
    given profile's speed at those samples and the run's end, and consecutive pieces of the same
    acceleration are merged.

    Returns:
        (run profile, sample indices (m + 1,)): segment j covers samples bounds[j]..bounds[j+1],
        the run profile's knot j is at bounds[j] (time bounds[j] * period_s).
    """
    last = n_out - 1
    if last == 0:  # a single sample: one segment of one sample at the start speed
        return SpeedProfile(np.zeros(1), profile.speed_mps[:1]), np.zeros(2, dtype=np.int64)
    idx = np.rint(profile.time_s / period_s).astype(np.int64)
    idx = np.unique(np.concatenate([[0], idx[(idx > 0) & (idx < last)], [last]]))
    times: FloatArray = idx.astype(np.float64) * period_s
    speeds = profile.speed_at(times)
    keep = [0]
    for k in range(1, idx.size - 1):  # drop a knot between two pieces of one acceleration
        a_in = (speeds[k] - speeds[keep[-1]]) / (times[k] - times[keep[-1]])
        a_out = (speeds[k + 1] - speeds[k]) / (times[k + 1] - times[k])
        if a_in != a_out:
            keep.append(k)
    keep.append(idx.size - 1)
    return SpeedProfile(times[keep], speeds[keep]), idx[keep]


def _check_finite(  # noqa: PLR0917 - private helper
    model: DynamicsModel,
    dt: float,
    period: float,
    n_valid: int,
    n_out: int,
    ds: FloatArray,
    *,
    first: int,
) -> None:
    """Raise ModelError if a run call (from output sample ``first``) became non-finite."""
    if n_valid < n_out or not np.all(np.isfinite(ds)):
        raise ModelError(
            f"{model.name}: the integration became non-finite at t = "
            f"{period * (first + n_valid):.4g} s (dt = {dt:g} s); reduce dt_s"
        )


def _diag_at(
    model: DynamicsModel,
    p: FloatArray,
    y: FloatArray,
    irr: FloatArray | None = None,
    oor: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray]:
    return evaluate(model, p, y, irr, oor)


def _wear_gradient(
    model: DynamicsModel, diag_eq: FloatArray, w: int, speed: float, wear_model: str
) -> FloatArray:
    """d(wear depth)/d(N, xi_x, xi_y, spin) of wheel w at the equilibrium (central differences)."""
    from polywear_ros.physics.wear.global_ import global_wear_depth  # noqa: PLC0415 - optional output

    c = model.contact
    k = w * WHEEL_DIAG
    x0 = np.array([diag_eq[k + D_N], diag_eq[k + D_XI_X], diag_eq[k + D_XI_Y], diag_eq[k + D_SPIN]])
    steps = np.array([1e-6 * max(x0[0], 1.0), 1e-7, 1e-7, 1e-6])

    def depth(x: FloatArray) -> float:
        n = max(float(x[0]), 0.0)
        if n <= 0.0:
            return 0.0
        a, b = c.patch(n)
        fx, fy = creep_force_kernel(
            a,
            b,
            n,
            float(x[1]),
            float(x[2]),
            float(x[3]),
            float(model.parameters["contact.friction"]),
            c.shear_modulus_pa,
            c.c11,
            c.c22,
            c.c23,
        )
        return global_wear_depth(
            wear_model, fx, fy, 0.0, float(x[1]), float(x[2]), float(x[3]), a, b, speed
        )

    grad = np.empty(4)
    for i, h in enumerate(steps):
        e = np.zeros(4)
        e[i] = h
        grad[i] = (depth(x0 + e) - depth(x0 - e)) / (2.0 * h)
    return grad


def _input_weights(
    model: DynamicsModel,
    input_names: Sequence[str],
    excitation: str,
    speed: float,
    f: FloatArray,
) -> npt.NDArray[np.complex128]:
    """Weights (inputs, nf) of the linear inputs for one excitation name."""
    delays = {suffix: offset / speed for suffix, _, offset in model.rail_inputs()}
    w = np.zeros((len(input_names), f.size), dtype=np.complex128)
    for j, name in enumerate(input_names):
        if excitation == "rail_vertical" and name.startswith("rail_vertical_"):
            suffix = name.split("_", 3)[3] if name.count("_") >= 3 else ""
            w[j] = np.exp(-2j * np.pi * f * delays.get(suffix, 0.0))
        elif (excitation == "oor" and name.startswith("oor_")) or name == excitation:
            w[j] = 1.0
        elif excitation == "imbalance" and name == "imbalance_vertical":
            w[j] = 1.0  # U omega^2 sin(omega t): the input's coefficient -i, the force's -i
        elif excitation == "imbalance" and name == "imbalance_longitudinal":
            w[j] = -1j  # -U omega^2 cos(omega t): coefficient -1, i.e. -i times the input's
    return w


#: The last few linearizations, by model and parameter vector: the FRFs of several excitations
#: (e.g. ``oor_<wheel>`` for every wheel of a vehicle) share one equilibrium and one Jacobian.
_LINEARIZED: dict[tuple[int, bytes], tuple[DynamicsModel, FloatArray, LinearSystem]] = {}
_LINEARIZED_MAX = 16


def _linearized(model: DynamicsModel, p: FloatArray) -> tuple[FloatArray, LinearSystem]:
    """Static equilibrium and linearization of ``model`` at ``p``, memoized (exact key)."""
    key = (id(model), np.ascontiguousarray(p, dtype=np.float64).tobytes())
    hit = _LINEARIZED.get(key)
    if hit is not None and hit[0] is model:
        return hit[1], hit[2]
    eq = static_equilibrium(model, p)
    system = linearize(model, p, eq)
    if len(_LINEARIZED) >= _LINEARIZED_MAX:
        _LINEARIZED.pop(next(iter(_LINEARIZED)))
    _LINEARIZED[key] = (model, eq, system)  # the model is kept so that id() stays unique
    return eq, system


def frequency_response(
    model: DynamicsModel,
    speed_mps: float,
    frequencies_hz: npt.ArrayLike,
    excitation: str,
    outputs: Sequence[str] = FRF_OUTPUTS,
    *,
    traction_torque_nm: float = 0.0,
    curve: Curve | Mapping[str, float] | None = None,
    wear_model: str = "usfd",
) -> dict[str, npt.NDArray[np.complex128]]:
    """Frequency responses from the linearization about the static equilibrium.

    ``excitation="rail_vertical"``: the same vertical irregularity under both rails
    (z_irr = Re(Z e^{i 2 pi f t}) under the reference contact, i.e. wavelength V / f; an axle
    a distance L behind it sees it delayed by L / V, weight e^{-i 2 pi f L / V}); ``"oor"``: the
    same radius deviation on every wheel, dr = Re(R e^{i 2 pi f t}), which is an OOR of order
    O = f C / V at the wheel angle theta (docs/conventions.md 5; f = V O / C, Eq. 1-2);
    ``"oor_<wheel id>"`` (e.g. ``"oor_2L"``): that radius deviation on one wheel only, the others
    round; ``"imbalance"`` (a model with a wheelset imbalance, docs/decisions.md D60): the
    rotating force of a unit U omega^2 on the axle, Fz = sin(2 pi f t), Fx = -cos(2 pi f t) (N),
    about the balanced wheelset (the imbalance is a forcing, not a parameter change): the
    response to the model's own imbalance is |H| U omega^2 sin(phi + phase + arg H) at
    f = omega / (2 pi), i.e. order 1, and ``normal_force`` is then in N per N. Each FRF is the
    complex ratio of the output's Fourier coefficient to the input's (for dr = A sin(O theta)
    the output is |H| A sin(O theta + arg H)).

    Outputs (each a complex array of shape (wheels, frequencies), per wheel in model.wheel_ids
    order; for the axle boxes, the axle end of that wheel):
    ``normal_force`` (N/m), ``creepage_longitudinal`` (1/m), ``creepage_lateral`` (1/m),
    ``spin`` (1/m^2), ``axlebox_acceleration`` (vertical, m/s^2 per m), ``wear_depth`` (m/m):
    the instantaneous global wear depth of
    :func:`polywear_ros.physics.wear.global_.global_wear_depth`
    (``wear_model``, regimes of Table 4-1) linearized numerically in N and the creepages. It is
    zero when the equilibrium creepages are zero (T gamma is quadratic in them): a traction
    torque or a curve makes it non-zero.

    Args:
        model: A model from :func:`load_model`.
        speed_mps: V (m/s), > 0.
        frequencies_hz: Frequencies (Hz), finite, >= 0, shape (nf,).
        excitation: ``"oor"``, ``"oor_<wheel id>"``, ``"rail_vertical"`` or ``"imbalance"``.
        outputs: Names among FRF_OUTPUTS.
        traction_torque_nm: Traction torque of the equilibrium (N m).
        curve: Steady curve of the equilibrium, or None.
        wear_model: Global wear model for ``wear_depth`` (``brr``, ``usfd``, ``zobory``).

    Returns:
        Dict output name -> complex array (wheels, nf).

    Raises:
        InputError: Bad speed, frequencies, excitation or output name.
        ModelError: No static equilibrium.
    """
    _check_model(model)
    speed = _positive("speed_mps", speed_mps, "m/s")
    torque = _finite("traction_torque_nm", traction_torque_nm, "N m")
    crv = _check_curve(curve)
    try:
        f = np.atleast_1d(np.asarray(frequencies_hz, dtype=np.float64))
    except (TypeError, ValueError):
        raise InputError("frequencies_hz", frequencies_hz, "an array of frequencies (Hz)") from None
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)) or np.any(f < 0):
        raise InputError("frequencies_hz", frequencies_hz, "a 1-D array of finite frequencies >= 0")
    n_w = len(model.wheel_ids)
    allowed = ("rail_vertical", "oor", *(f"oor_{w}" for w in model.wheel_ids))
    if model.imbalance_slots() is not None:
        allowed = (*allowed, "imbalance")
    if not isinstance(excitation, str) or excitation not in allowed:
        raise InputError(
            "excitation",
            excitation,
            "'oor', 'rail_vertical', 'oor_<wheel id>' with a wheel id among "
            + ", ".join(model.wheel_ids)
            + (" or 'imbalance'" if model.imbalance_slots() is not None else ""),
        )
    outputs = tuple(outputs)
    for name in outputs:
        if name not in FRF_OUTPUTS:
            raise InputError("outputs", name, f"names among {', '.join(FRF_OUTPUTS)}")
    # e.g. the mean track without sleeper passing
    p = balanced_vector(
        model, model.linearization_vector(model.parameter_vector(speed, torque, crv))
    )
    eq, system = _linearized(model, p)
    h = frf(system, f, _input_weights(model, system.input_names, excitation, speed, f))
    result: dict[str, npt.NDArray[np.complex128]] = {}
    for name in outputs:
        if name in _FRF_COLUMNS:
            col = _FRF_COLUMNS[name]
            result[name] = np.stack([h[w * WHEEL_DIAG + col] for w in range(n_w)])
        elif name == "axlebox_acceleration":
            base = n_w * WHEEL_DIAG
            result[name] = np.stack(
                [h[base + j * BOX_DIAG + BOX_ACC_Z] for j in range(len(model.axle_end_ids()))]
            )
    if "wear_depth" in outputs:
        _, diag_eq = _diag_at(model, p, eq)
        rows = []
        for w in range(n_w):
            g = _wear_gradient(model, diag_eq, w, speed, wear_model)
            k = w * WHEEL_DIAG
            rows.append(
                g[0] * h[k + D_N]
                + g[1] * h[k + D_XI_X]
                + g[2] * h[k + D_XI_Y]
                + g[3] * h[k + D_SPIN]
            )
        result["wear_depth"] = np.stack(rows)
    return {name: result[name] for name in outputs}
