"""Effects of wheel OOR on the locomotive: the parametric map of seed 5.4.4 (library, no ROS).

The seed's parametric analysis (5.4.4, Figures 5-22 to 5-24) runs the locomotive on a straight
track without irregularity at constant speed, with a sinusoidal OOR of one order (1-40) and a
radius run-out of 0-0.6 mm, and maps the maximum and minimum vertical wheel-rail force and the
maximum vertical accelerations of the axle box, the bogie frame, the driver cab and the motor.
The run-out of a sinusoid is twice its amplitude (seed 5.4.4). Limits (seed 5.4.4, reference
model_parameters.md): UIC 518 maximum vertical force 200 kN (V < 160 km/h), EN 14363 load
reduction dQ/Q <= 0.6, i.e. a minimum force of 122 (1 - 0.6) = 49 kN. From the map follow the
run-out threshold of every order at every speed (the smallest run-out at which a limit is
reached) and the most influential order, which the seed explains by the P2 resonance (8th order
at 70 km/h, 5th at 120 km/h, f = V O / C, Eq. 5-4, near 40 Hz).

Choices of this implementation (stated, not the seed's, which does not say):

* The same OOR profile dr(theta) = (run-out / 2) sin(O theta) is put on all eight wheels (each
  at its own rolling angle; all axles start at phi = 0) unless ``wheels="axle1"`` (wheels 1L and
  1R only). The forces are the extremes over all eight wheels; the seed plots wheel 1L, which is
  kept too (``max_force_1l_n``, ``min_force_1l_n``).
* The run starts from the static equilibrium with the OOR under the contacts, is run for
  ``settle_s`` (transients of the start) and the extremes are taken over the next
  ``measure_s`` (at least two wheel revolutions are required).
* The sleeper passing stiffness variation of the model (seed 5.4.1) stays on by default, so the
  map at zero run-out is not flat 122 kN (a few kN at the sleeper passing frequency).
* Accelerations are vertical (seed Figure 5-23): the largest |a_z| over the 8 axle boxes, the
  2 bogie frames (at their centres of gravity), the 2 cabs and the 4 motors.

The sweep runs on :mod:`polywear_ros.programs.studies.sweep` (serial, a local Dask cluster or an
existing
scheduler); :func:`effects_task` is its module-level task function.
"""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml

from polywear_ros.core.errors import InputError
from polywear_ros.core.paths import REPO_ROOT
from polywear_ros.core.validation import finite_array, finite_float, integer, positive_float
from polywear_ros.physics.dynamics.models.locomotive import Locomotive

__all__ = [
    "DEFAULT_CONFIG",
    "EFFECT_FIELDS",
    "MAX_FORCE_LIMIT_N",
    "MIN_FORCE_LIMIT_N",
    "EffectsMap",
    "EffectsSettings",
    "ForceLimits",
    "Mode",
    "OrderExplanation",
    "RunoutThresholds",
    "effects_map",
    "effects_task",
    "excitation_frequency_hz",
    "explain_most_influential_order",
    "harmonic_oor",
    "load_effects_map",
    "locomotive_model",
    "model_modes",
    "most_influential_order",
    "nearest_order",
    "p2_mode",
    "runout_thresholds",
    "save_effects_map",
    "write_limits_file",
]

FloatArray = npt.NDArray[np.float64]

DEFAULT_CONFIG = REPO_ROOT / "config" / "locomotive.yaml"
"""The locomotive parameter file (seed 5.4.1)."""

MAX_FORCE_LIMIT_N = 200e3
"""UIC 518 maximum vertical wheel-rail force for V < 160 km/h (seed 5.4.4)."""

MIN_FORCE_LIMIT_N = 49e3
"""EN 14363 dQ/Q <= 0.6 on the 122 kN static load: 122 (1 - 0.6) ~ 49 kN (seed 5.4.4)."""

EFFECT_FIELDS = (
    "max_force_n",
    "min_force_n",
    "max_force_1l_n",
    "min_force_1l_n",
    "max_acc_axlebox_mps2",
    "max_acc_frame_mps2",
    "max_acc_cab_mps2",
    "max_acc_motor_mps2",
    "contact_loss_fraction",
)
"""Components of the result of :func:`effects_task`, in order."""

_WHEEL_SETS = {"all": ("1L", "1R", "2L", "2R", "3L", "3R", "4L", "4R"), "axle1": ("1L", "1R")}
_N_THETA = 4096
_MAX_RUNOUT_M = 5e-3


@dataclass(frozen=True)
class EffectsSettings:
    """How one map point is simulated (SI).

    Attributes:
        settle_s: Time run before the extremes are taken (s), >= 0.
        measure_s: Time over which the extremes are taken (s), > 0, and at least two wheel
            revolutions at every speed of the map.
        wheels: ``"all"`` (the OOR on all eight wheels) or ``"axle1"`` (wheels 1L and 1R).
        sleeper_passing: Keep the model's sleeper passing stiffness variation (seed 5.4.1).
        dt_s: Integration step (s), <= 1e-4.
        output_rate_hz: Output rate (Hz) at which the extremes are sampled.
        config: Locomotive parameter file (None: config/locomotive.yaml).

    Raises:
        InputError: A value out of range.
    """

    settle_s: float = 1.0
    measure_s: float = 1.0
    wheels: str = "all"
    sleeper_passing: bool = True
    dt_s: float = 1e-4
    output_rate_hz: float = 10000.0
    config: str | None = None

    def __post_init__(self) -> None:
        finite_float("settle_s", self.settle_s, "a time >= 0 s", minimum=0.0)
        positive_float("measure_s", self.measure_s, "a time > 0 s")
        if self.wheels not in _WHEEL_SETS:
            raise InputError("wheels", self.wheels, f"one of {sorted(_WHEEL_SETS)}")
        if not isinstance(self.sleeper_passing, bool):
            raise InputError("sleeper_passing", self.sleeper_passing, "True or False")
        positive_float("dt_s", self.dt_s, "a step > 0 s")
        positive_float("output_rate_hz", self.output_rate_hz, "a rate > 0 Hz")
        if self.config is not None and not isinstance(self.config, str):
            raise InputError("config", self.config, "None or a parameter file path (str)")

    def as_parameters(self) -> dict[str, Any]:
        """The settings as plain sweep parameters (the task reads them back)."""
        return {
            "settle_s": float(self.settle_s),
            "measure_s": float(self.measure_s),
            "wheels": self.wheels,
            "sleeper_passing": self.sleeper_passing,
            "dt_s": float(self.dt_s),
            "output_rate_hz": float(self.output_rate_hz),
            "config": self.config,
        }


@functools.lru_cache(maxsize=8)
def locomotive_model(config: str | None = None, sleeper_passing: bool = True) -> Locomotive:
    """The built locomotive model of the studies (cached per process).

    The model is immutable, so the cache keeps the studies pure functions of their settings.

    Args:
        config: Locomotive parameter file (None: :data:`DEFAULT_CONFIG`).
        sleeper_passing: Keep the sleeper-passing stiffness variation (else its amplitude is 0).

    Returns:
        The model.

    Raises:
        InputError: The file is not a parameter file of the locomotive model.
    """
    from polywear_ros.physics.dynamics import load_model  # noqa: PLC0415 - numba import on demand

    model = load_model(config if config is not None else DEFAULT_CONFIG)
    if not isinstance(model, Locomotive):
        raise InputError("config", config, "a parameter file of the locomotive model")
    if not sleeper_passing:
        model = model.with_parameters(track__sleeper_passing_eps=0.0)
    return model


def harmonic_oor(order: int, runout_m: float, n: int = _N_THETA) -> FloatArray:
    """Sinusoidal OOR of one order: dr(theta) = (run-out / 2) sin(O theta) on the theta grid.

    Args:
        order: OOR order O >= 1.
        runout_m: Radius run-out max - min (m), twice the amplitude (seed 5.4.4).
        n: Grid points (docs/conventions.md section 5: theta_k = 2 pi (k + 1/2) / n).

    Returns:
        The radius deviation (m), shape (n,).
    """
    theta = 2.0 * np.pi * (np.arange(n) + 0.5) / n
    return np.asarray(0.5 * runout_m * np.sin(order * theta), dtype=np.float64)


def effects_task(parameters: Mapping[str, Any], seed: int) -> FloatArray:
    """One map point: the locomotive with a harmonic OOR at constant speed (seed 5.4.4).

    Module-level sweep task (:func:`polywear_ros.programs.studies.sweep.run_sweep`); a pure
    function of its
    arguments (the model is deterministic, the seed is only recorded).

    Args:
        parameters: ``order`` (int >= 1), ``runout_m`` (radius run-out, m, 0 <= r < 5 mm),
            ``speed_mps`` (> 0) and optionally the fields of :class:`EffectsSettings`.
        seed: Sweep seed (unused by the deterministic model).

    Returns:
        Array of the :data:`EFFECT_FIELDS` (N, m/s^2 and the fraction of wheel samples with
        contact lost).

    Raises:
        InputError: A bad parameter, or a measuring window shorter than two wheel revolutions.
        ModelError: No static equilibrium or a non-finite integration.
    """
    from polywear_ros.physics.dynamics import ContactLossWarning, simulate  # noqa: PLC0415

    del seed
    known = {"order", "runout_m", "speed_mps", *EffectsSettings().as_parameters()}
    unknown = sorted(set(parameters) - known)
    if unknown:
        raise InputError("parameters", unknown[0], f"parameter names among {sorted(known)}")
    order = integer("order", parameters.get("order"), "an integer OOR order >= 1", minimum=1)
    runout = finite_float(
        "runout_m",
        parameters.get("runout_m"),
        "a run-out in m, 0 <= r < 5e-3",
        minimum=0.0,
        maximum=_MAX_RUNOUT_M,
    )
    speed = positive_float("speed_mps", parameters.get("speed_mps"), "a speed > 0 m/s")
    settings = EffectsSettings(
        **{k: v for k, v in parameters.items() if k not in ("order", "runout_m", "speed_mps")}
    )
    model = locomotive_model(settings.config, settings.sleeper_passing)
    r0 = float(model.parameters["wheelset.radius_m"])
    revolution_s = 2.0 * math.pi * r0 / speed
    if settings.measure_s < 2.0 * revolution_s * (1 - 1e-9):
        raise InputError(
            "measure_s",
            settings.measure_s,
            f">= two wheel revolutions ({2 * revolution_s:.3g} s at {speed:g} m/s)",
        )
    profile = harmonic_oor(order, runout)
    oor = dict.fromkeys(_WHEEL_SETS[settings.wheels], profile)
    duration = settings.settle_s + settings.measure_s
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactLossWarning)  # counted in the result instead
        result = simulate(
            model,
            speed,
            speed * duration,
            oor=oor,
            dt_s=settings.dt_s,
            output_rate_hz=settings.output_rate_hz,
        )
    keep = result.time_s >= settings.settle_s - 0.5 / settings.output_rate_hz
    forces = np.stack([result.contact[w].normal_force_n[keep] for w in model.wheel_ids])
    boxes = np.stack([result.axlebox[w].vertical_mps2[keep] for w in model.axle_end_ids()])

    def peak(prefix: str) -> float:
        return float(
            max(
                np.max(np.abs(b.vertical_mps2[keep]))
                for k, b in result.bodies.items()
                if k.startswith(prefix)
            )
        )

    i1l = model.wheel_ids.index("1L")
    return np.array(
        [
            forces.max(),
            forces.min(),
            forces[i1l].max(),
            forces[i1l].min(),
            float(np.max(np.abs(boxes))),
            peak("bogie_frame"),
            peak("cab"),
            peak("motor"),
            float(np.mean(forces <= 0.0)),
        ],
        dtype=np.float64,
    )


@dataclass(frozen=True)
class EffectsMap:
    """The parametric map (seed 5.4.4): results over speed x order x run-out.

    Attributes:
        speeds_mps: Speeds (s,), m/s.
        orders: OOR orders (o,).
        runouts_m: Radius run-outs (r,), m, increasing.
        values: Results (s, o, r, len(EFFECT_FIELDS)) in the order of :data:`EFFECT_FIELDS`.
        static_force_n: Static wheel load of the model (N).
        settings: The :class:`EffectsSettings` used.
        seeds: Task seeds (s, o, r) (recorded; the model is deterministic).
    """

    speeds_mps: FloatArray
    orders: npt.NDArray[np.int64]
    runouts_m: FloatArray
    values: FloatArray
    static_force_n: float
    settings: EffectsSettings = field(default_factory=EffectsSettings)
    seeds: npt.NDArray[np.int64] | None = None

    def field(self, name: str) -> FloatArray:
        """One result over (speed, order, run-out), e.g. ``"max_force_n"``.

        Raises:
            InputError: Unknown name.
        """
        if name not in EFFECT_FIELDS:
            raise InputError("name", name, f"one of {list(EFFECT_FIELDS)}")
        return np.asarray(self.values[..., EFFECT_FIELDS.index(name)])

    def speed_index(self, speed_mps: float) -> int:
        """Index of a speed of the map (within 1e-6 relative).

        Raises:
            InputError: The speed is not on the map.
        """
        v = positive_float("speed_mps", speed_mps, "a speed > 0 m/s")
        hits = np.flatnonzero(np.isclose(self.speeds_mps, v, rtol=1e-6, atol=0.0))
        if hits.size == 0:
            raise InputError(
                "speed_mps",
                speed_mps,
                f"a speed of the map ({', '.join(f'{s:g}' for s in self.speeds_mps)} m/s)",
            )
        return int(hits[0])


def _axis(name: str, values: Any, *, orders: bool = False) -> list[Any]:
    if isinstance(values, str | bytes):
        raise InputError(name, values, "a sequence of values")
    try:
        items = list(values)
    except TypeError:
        raise InputError(name, values, "a sequence of values") from None
    if not items:
        raise InputError(name, values, "at least one value")
    if orders:
        out: list[Any] = [integer(name, v, "an integer OOR order >= 1", minimum=1) for v in items]
    else:
        out = [float(v) for v in finite_array(name, items, ndim=1)]
    if len(set(out)) != len(out):
        raise InputError(name, values, "distinct values")
    return out


def effects_map(  # noqa: PLR0917 - the documented signature
    orders: Sequence[int],
    runouts_m: Sequence[float],
    speeds_mps: Sequence[float],
    scheduler: str | None = None,
    n_workers: int = 2,
    serial: bool = False,
    *,
    settings: EffectsSettings | None = None,
    progress: bool = True,
    base_seed: int = 0,
) -> EffectsMap:
    """Run the parametric map of seed 5.4.4 through :func:`~.studies.sweep.run_sweep`.

    Args:
        orders: OOR orders (integers >= 1), e.g. 1..40.
        runouts_m: Radius run-outs (m), >= 0 and < 5 mm, e.g. 0..0.6e-3; sorted on the map.
        speeds_mps: Speeds (m/s), > 0, e.g. 70 / 3.6 and 120 / 3.6.
        scheduler: Existing Dask scheduler address, or None for a local cluster.
        n_workers: Workers of the local cluster.
        serial: Run in this process (the reference).
        settings: Simulation settings (:class:`EffectsSettings`).
        progress: tqdm progress bar of the sweep (on a terminal).
        base_seed: Base seed of the sweep's task seeds.

    Returns:
        The :class:`EffectsMap` (speeds and orders in the given order, run-outs increasing).

    Raises:
        InputError: Bad axes or settings. SweepError: A task failed (named by the sweep).
    """
    from polywear_ros.programs.studies.sweep import grid, run_sweep, sweep_to_arrays  # noqa: PLC0415

    o_axis = _axis("orders", orders, orders=True)
    r_axis = sorted(_axis("runouts_m", runouts_m))
    v_axis = _axis("speeds_mps", speeds_mps)
    for r in r_axis:
        finite_float(
            "runouts_m", r, "run-outs in m, 0 <= r < 5e-3", minimum=0.0, maximum=_MAX_RUNOUT_M
        )
    for v in v_axis:
        positive_float("speeds_mps", v, "speeds > 0 m/s")
    cfg = settings if settings is not None else EffectsSettings()
    if not isinstance(cfg, EffectsSettings):
        raise InputError("settings", settings, "an EffectsSettings")
    axes = {"speed_mps": v_axis, "order": o_axis, "runout_m": r_axis}
    tasks = grid(base_seed, **axes)
    fixed = cfg.as_parameters()
    from polywear_ros.programs.studies.sweep import SweepTask  # noqa: PLC0415

    tasks = [SweepTask(t.index, {**t.parameters, **fixed}, t.seed) for t in tasks]
    results = run_sweep(
        effects_task,
        tasks,
        scheduler=scheduler,
        n_workers=n_workers,
        serial=serial,
        progress=progress,
    )
    values = sweep_to_arrays(tasks, results, axes)
    seeds = sweep_to_arrays(tasks, [t.seed for t in tasks], axes)
    model = locomotive_model(cfg.config, cfg.sleeper_passing)
    return EffectsMap(
        speeds_mps=np.asarray(v_axis, dtype=np.float64),
        orders=np.asarray(o_axis, dtype=np.int64),
        runouts_m=np.asarray(r_axis, dtype=np.float64),
        values=np.asarray(values, dtype=np.float64),
        static_force_n=float(model.static_normal_force_n),
        settings=cfg,
        seeds=np.asarray(seeds, dtype=np.int64),
    )


# --------------------------------------------------------------------------------------------
# thresholds and limits file
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ForceLimits:
    """Vertical wheel-rail force limits (seed 5.4.4).

    Attributes:
        max_force_n: UIC 518 maximum vertical force (200 kN, V < 160 km/h).
        min_force_n: Minimum force from EN 14363 dQ/Q <= 0.6 (49 kN on 122 kN).
    """

    max_force_n: float = MAX_FORCE_LIMIT_N
    min_force_n: float = MIN_FORCE_LIMIT_N

    def __post_init__(self) -> None:
        hi = positive_float("max_force_n", self.max_force_n, "a force > 0 N")
        lo = finite_float("min_force_n", self.min_force_n, "a force >= 0 N", minimum=0.0)
        if lo >= hi:
            raise InputError("min_force_n", self.min_force_n, f"a force below max_force_n {hi:g}")


@dataclass(frozen=True)
class RunoutThresholds:
    """Run-out thresholds per speed and order (seed 5.4.4), in m; NaN: not reached in the grid.

    Attributes:
        speeds_mps: Speeds (s,).
        orders: Orders (o,).
        max_force_m: Run-out at which the maximum force reaches the maximum limit (s, o).
        min_force_m: Run-out at which the minimum force reaches the minimum limit (s, o).
        runout_limit_m: The smaller of the two (s, o); NaN if neither is reached.
        criterion: Which limit gives ``runout_limit_m`` (s, o), "" where NaN.
        limits: The :class:`ForceLimits` used.
        max_runout_m: Largest run-out of the grid (a NaN threshold is above it).
    """

    speeds_mps: FloatArray
    orders: npt.NDArray[np.int64]
    max_force_m: FloatArray
    min_force_m: FloatArray
    runout_limit_m: FloatArray
    criterion: npt.NDArray[np.object_]
    limits: ForceLimits
    max_runout_m: float


def _first_crossing(runouts: FloatArray, margin: FloatArray) -> float:
    """Smallest run-out where margin >= 0 (linear between grid points), NaN if never."""
    hit = np.flatnonzero(margin >= 0.0)
    if hit.size == 0:
        return math.nan
    k = int(hit[0])
    if k == 0:
        return float(runouts[0])
    m0, m1 = float(margin[k - 1]), float(margin[k])
    r0, r1 = float(runouts[k - 1]), float(runouts[k])
    return r0 + (r1 - r0) * (-m0) / (m1 - m0)


def runout_thresholds(effects: EffectsMap, limits: ForceLimits | None = None) -> RunoutThresholds:
    """Per order and speed, the smallest run-out at which a force limit is reached (seed 5.4.4).

    The seed reads them off Figure 5-22: at 70 km/h, 8th order, 0.24 mm for 200 kN and 0.16 mm
    for 49 kN. Here the crossing of max force = 200 kN (or min force = 49 kN) is interpolated
    linearly between the two grid run-outs around the first grid point at or beyond the limit.

    Args:
        effects: The map.
        limits: Force limits (default 200 kN / 49 kN).

    Returns:
        :class:`RunoutThresholds`.
    """
    lim = limits if limits is not None else ForceLimits()
    fmax = effects.field("max_force_n")
    fmin = effects.field("min_force_n")
    ns, no = fmax.shape[:2]
    t_max = np.full((ns, no), np.nan)
    t_min = np.full((ns, no), np.nan)
    for i in range(ns):
        for j in range(no):
            t_max[i, j] = _first_crossing(effects.runouts_m, fmax[i, j] - lim.max_force_n)
            t_min[i, j] = _first_crossing(effects.runouts_m, lim.min_force_n - fmin[i, j])
    combined = np.fmin(t_max, t_min)
    crit = np.full((ns, no), "", dtype=object)
    text_max = f"max vertical force {lim.max_force_n / 1e3:g} kN (UIC 518)"
    text_min = f"min vertical force {lim.min_force_n / 1e3:g} kN (EN 14363 dQ/Q)"
    for i in range(ns):
        for j in range(no):
            if math.isnan(combined[i, j]):
                continue
            crit[i, j] = (
                text_min if (math.isnan(t_max[i, j]) or t_min[i, j] <= t_max[i, j]) else text_max
            )
    return RunoutThresholds(
        effects.speeds_mps.copy(),
        effects.orders.copy(),
        t_max,
        t_min,
        combined,
        crit,
        lim,
        float(effects.runouts_m[-1]),
    )


def write_limits_file(path: str | Path, thresholds: RunoutThresholds) -> Path:
    """Write the thresholds as an order/speed limits file (:mod:`~.monitoring.limits`).

    One row per speed and order with a threshold reached in the grid (``speed_mps``, ``order``,
    ``runout_limit_m``, ``criterion``); orders whose threshold is NaN (not reached up to the
    grid's largest run-out) or 0 (a limit already reached without OOR) get no row, so the
    monitor applies the depot limit to them. YAML (``.yaml``/``.yml``) or CSV (``.csv``).

    Args:
        path: File to write (suffix chooses the format).
        thresholds: From :func:`runout_thresholds`.

    Returns:
        The path written.

    Raises:
        InputError: An unknown suffix, or no threshold at all (the file would have no row).
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in (".yaml", ".yml", ".csv"):
        raise InputError("path", str(path), "a .yaml, .yml or .csv file")
    rows = []
    for i, v in enumerate(thresholds.speeds_mps):
        for j, o in enumerate(thresholds.orders):
            lim = float(thresholds.runout_limit_m[i, j])
            if math.isfinite(lim) and lim > 0.0:
                rows.append(
                    {
                        "speed_mps": float(v),
                        "order": int(o),
                        "runout_limit_m": lim,
                        "criterion": str(thresholds.criterion[i, j]),
                    }
                )
    if not rows:
        raise InputError(
            "thresholds",
            "no finite threshold",
            "at least one order reaching a force limit within the grid",
        )
    header = (
        "order/speed run-out thresholds from the effects map (polywear effects, seed 5.4.4);\n"
        f"limits: max {thresholds.limits.max_force_n / 1e3:g} kN, "
        f"min {thresholds.limits.min_force_n / 1e3:g} kN; grid up to "
        f"{thresholds.max_runout_m * 1e3:g} mm; orders without a row did not reach a limit\n"
        "schema: polywear_ros.programs.monitoring.limits "
        "(speed_mps, order, runout_limit_m, criterion)"
    )
    p.parent.mkdir(parents=True, exist_ok=True)
    comment = "".join(f"# {line}\n" for line in header.splitlines())
    if suffix == ".csv":
        body = "speed_mps,order,runout_limit_m,criterion\n" + "".join(
            f'{r["speed_mps"]!r},{r["order"]},{r["runout_limit_m"]!r},"{r["criterion"]}"\n'
            for r in rows
        )
    else:
        body = yaml.safe_dump({"order_speed_limits": rows}, sort_keys=False)
    tmp = p.with_name(p.name + ".tmp")
    tmp.write_text(comment + body, encoding="utf-8")
    tmp.replace(p)
    return p


# --------------------------------------------------------------------------------------------
# modes and the most influential order
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Mode:
    """One mode of the linearized locomotive (about the static equilibrium, mean track).

    Attributes:
        frequency_hz: Undamped natural frequency |lambda| / (2 pi).
        damping_ratio: -Re(lambda) / |lambda|.
        dominant: The body freedom with the largest share of the modal kinetic energy
            (e.g. ``"wheelset.z"``: the four wheelsets' z together).
        share: Kinetic-energy share of each body-type freedom (``"wheelset.z"``,
            ``"bogie_frame.z"`` ...), summing to 1.
    """

    frequency_hz: float
    damping_ratio: float
    dominant: str
    share: Mapping[str, float]


def model_modes(model: Locomotive | None = None, speed_mps: float = 70 / 3.6) -> list[Mode]:
    """Eigen-analysis of the linearized locomotive, modes sorted by frequency.

    The energy shares group the bodies by type (``wheelset_1..4`` -> ``wheelset``), so
    ``share["wheelset.z"]`` is the fraction of the kinetic energy in the vertical motion of the
    wheelsets (the P2 mode, seed 5.4.4: unsprung mass and sleeper on the track stiffness).

    Args:
        model: The locomotive (None: config/locomotive.yaml).
        speed_mps: Speed of the linearization (m/s).

    Returns:
        The modes (complex pairs once, positive imaginary part).
    """
    from polywear_ros.physics.dynamics import linearize, static_equilibrium  # noqa: PLC0415

    m = model if model is not None else locomotive_model(None, True)
    v = positive_float("speed_mps", speed_mps, "a speed > 0 m/s")
    p = m.linearization_vector(m.parameter_vector(v))
    system = linearize(m, p, static_equilibrium(m, p))
    ev, vec = np.linalg.eig(system.a)
    names = [m.state_names[i] for i in system.state_indices]
    npos = sum(not n.endswith("_rate") for n in names)
    inertia = m.position_inertias()[system.state_indices[:npos]]
    groups = []
    for n in names[:npos]:
        body, dof = n.split(".")
        groups.append(f"{body.rstrip('_0123456789')}.{dof}")
    keys = sorted(set(groups))
    index = np.array([keys.index(g) for g in groups])
    modes = []
    for k in np.flatnonzero(ev.imag > 0):
        energy = inertia * np.abs(vec[:npos, k]) ** 2
        total = np.asarray(
            np.bincount(index, weights=energy, minlength=len(keys)), dtype=np.float64
        )
        total = total / total.sum()
        share = {key: float(s) for key, s in zip(keys, total, strict=True)}
        lam = ev[k]
        modes.append(
            Mode(
                float(abs(lam) / (2 * np.pi)),
                float(-lam.real / abs(lam)),
                keys[int(np.argmax(total))],
                share,
            )
        )
    return sorted(modes, key=lambda mode: mode.frequency_hz)


def p2_mode(model: Locomotive | None = None, speed_mps: float = 70 / 3.6) -> Mode:
    """The P2 mode: the mode with the largest wheelset-vertical energy share (seed 5.4.4).

    Args:
        model: The locomotive (None: config/locomotive.yaml).
        speed_mps: Speed of the linearization (m/s).

    Returns:
        The :class:`Mode` (about 40 Hz for the configured locomotive).
    """
    modes = model_modes(model, speed_mps)
    return max(modes, key=lambda mode: mode.share.get("wheelset.z", 0.0))


def excitation_frequency_hz(
    order: int | npt.ArrayLike, speed_mps: float, radius_m: float = 0.625
) -> Any:
    """Excitation frequency f = V O / C with C = 2 pi r0 (Eq. 1-2, 5-4), Hz."""
    return positive_float("speed_mps", speed_mps) * np.asarray(order) / (2 * math.pi * radius_m)


def nearest_order(
    frequency_hz: float, speed_mps: float, orders: npt.ArrayLike, radius_m: float = 0.625
) -> int:
    """The order among ``orders`` whose f = V O / C is nearest ``frequency_hz``."""
    o = np.asarray(orders, dtype=np.int64)
    f = excitation_frequency_hz(o, speed_mps, radius_m)
    return int(o[int(np.argmin(np.abs(f - positive_float("frequency_hz", frequency_hz))))])


_METRICS = {
    "force_range": ("max_force_n", "min_force_n"),
    "max_force": ("max_force_n",),
    **{f"acc_{b}": (f"max_acc_{b}_mps2",) for b in ("axlebox", "frame", "cab", "motor")},
}


def _score(effects: EffectsMap, speed_mps: float, metric: str) -> FloatArray:
    if metric not in _METRICS:
        raise InputError("metric", metric, f"one of {sorted(_METRICS)}")
    i = effects.speed_index(speed_mps)
    names = _METRICS[metric]
    if metric == "force_range":
        data = effects.field(names[0])[i] - effects.field(names[1])[i]
    else:
        data = effects.field(names[0])[i]
    data = data - data[:, :1]  # the response to the OOR: minus the zero-run-out (or first) point
    return np.asarray(data.sum(axis=1), dtype=np.float64)


def most_influential_order(
    effects: EffectsMap,
    speed_mps: float,
    metric: str = "force_range",
    max_frequency_hz: float | None = None,
) -> int:
    """The order with the largest response at a speed (seed 5.4.4: 8th at 70, 5th at 120 km/h).

    The response of an order is summed over the map's run-outs after subtracting its value at
    the first run-out (0 mm on the seed grid: what the track gives without OOR), so the order
    whose index grows most with the run-out wins. Metrics: ``"force_range"`` (max - min vertical
    force, default), ``"max_force"``, ``"acc_axlebox"``, ``"acc_frame"``, ``"acc_cab"``,
    ``"acc_motor"``.

    Args:
        effects: The map.
        speed_mps: A speed of the map (m/s).
        metric: See above.
        max_frequency_hz: Only orders whose V O / C is at most this (e.g. 100 Hz for the P2
            region; None: all orders of the map).

    Returns:
        The order.

    Raises:
        InputError: Speed not on the map, unknown metric, or no order below max_frequency_hz.
    """
    score = _score(effects, speed_mps, metric)
    if max_frequency_hz is not None:
        f = excitation_frequency_hz(effects.orders, speed_mps)
        score = np.where(f <= positive_float("max_frequency_hz", max_frequency_hz), score, -np.inf)
        if not np.any(np.isfinite(score)):
            raise InputError(
                "max_frequency_hz", max_frequency_hz, "a frequency above the lowest order's"
            )
    return int(effects.orders[int(np.argmax(score))])


@dataclass(frozen=True)
class OrderExplanation:
    """Why an order is the most influential: its frequency against the model's P2 mode.

    Attributes:
        speed_mps: Speed.
        order: Most influential order (:func:`most_influential_order`).
        frequency_hz: Its excitation frequency V O / C.
        p2_hz: The model's P2 frequency (:func:`p2_mode`).
        p2_order: The map order whose frequency is nearest the P2 mode.
        matches_p2: order == p2_order.
    """

    speed_mps: float
    order: int
    frequency_hz: float
    p2_hz: float
    p2_order: int
    matches_p2: bool


def explain_most_influential_order(
    effects: EffectsMap,
    speed_mps: float,
    p2_hz: float | None = None,
    metric: str = "force_range",
    max_frequency_hz: float | None = None,
) -> OrderExplanation:
    """The most influential order and the P2 explanation of seed 5.4.4.

    Args:
        effects: The map.
        speed_mps: A speed of the map.
        p2_hz: P2 frequency (None: :func:`p2_mode` of the map's model at that speed).
        metric: As :func:`most_influential_order`.
        max_frequency_hz: As :func:`most_influential_order`.

    Returns:
        :class:`OrderExplanation`.
    """
    model = locomotive_model(effects.settings.config, effects.settings.sleeper_passing)
    r0 = float(model.parameters["wheelset.radius_m"])
    f2 = p2_hz if p2_hz is not None else p2_mode(model, speed_mps).frequency_hz
    order = most_influential_order(effects, speed_mps, metric, max_frequency_hz)
    near = nearest_order(f2, speed_mps, effects.orders, r0)
    return OrderExplanation(
        float(speed_mps),
        order,
        float(excitation_frequency_hz(order, speed_mps, r0)),
        float(f2),
        near,
        order == near,
    )


# --------------------------------------------------------------------------------------------
# files
# --------------------------------------------------------------------------------------------


def save_effects_map(folder: str | Path, effects: EffectsMap) -> tuple[Path, Path]:
    """Write the map as ``effects_map.npz`` and ``effects_map.csv`` (one row per point).

    Args:
        folder: Output folder (created).
        effects: The map.

    Returns:
        (npz path, csv path).
    """
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    npz = out / "effects_map.npz"
    arrays: dict[str, Any] = {
        "speeds_mps": effects.speeds_mps,
        "orders": effects.orders,
        "runouts_m": effects.runouts_m,
        "values": effects.values,
        "fields": np.array(EFFECT_FIELDS),
        "static_force_n": np.float64(effects.static_force_n),
        "settings": np.array(yaml.safe_dump(effects.settings.as_parameters())),
    }
    if effects.seeds is not None:
        arrays["seeds"] = effects.seeds
    with npz.open("wb") as fh:
        np.savez(fh, allow_pickle=False, **arrays)
    csv = out / "effects_map.csv"
    lines = ["speed_kmh,order,runout_mm," + ",".join(EFFECT_FIELDS)]
    for i, v in enumerate(effects.speeds_mps):
        for j, o in enumerate(effects.orders):
            for k, r in enumerate(effects.runouts_m):
                vals = ",".join(f"{x:.9g}" for x in effects.values[i, j, k])
                lines.append(f"{v * 3.6:.6g},{o},{r * 1e3:.6g},{vals}")
    csv.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return npz, csv


def load_effects_map(path: str | Path) -> EffectsMap:
    """Read a map written by :func:`save_effects_map` (the NPZ).

    Raises:
        InputError: Missing or foreign file.
    """
    p = Path(path)
    try:
        with np.load(p, allow_pickle=False) as data:
            if tuple(str(f) for f in data["fields"]) != EFFECT_FIELDS:
                raise InputError("path", str(p), f"an effects map with fields {EFFECT_FIELDS}")
            settings = EffectsSettings(**yaml.safe_load(str(data["settings"])))
            return EffectsMap(
                data["speeds_mps"],
                data["orders"].astype(np.int64),
                data["runouts_m"],
                data["values"],
                float(data["static_force_n"]),
                settings,
                data["seeds"] if "seeds" in data.files else None,
            )
    except (OSError, KeyError, ValueError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError("path", str(p), f"an effects_map.npz ({exc})") from exc
