"""The in-process OOR prediction loop of seed Figures 3-1 and 3-12 (seed 3.2.2).

See docs/architecture.md section 4.8.

Pure numpy/numba, no ROS. One iteration i:

1. MBS run (step 1) and wear (step 2):
   :func:`~polywear_ros.programs.prediction.wear_run.simulate_wear` of the wheelset at the
   iteration's speed with the current OOR of every wheel and the iteration's track
   (:mod:`polywear_ros.programs.prediction.plans`): the lead-in simulated and discarded, the
   local wear of every output sample of every wheel.
2. Accumulation (step 3): :class:`polywear_ros.programs.prediction.loop.PredictionLoop` (its
   :class:`~polywear_ros.programs.prediction.accumulate.WearAccumulator`) averages the wear over
   exactly ``revolutions_per_iteration`` revolutions after the lead-in onto the 4096 grid.
3. Update (step 4): OOR^i = F[OOR^(i-1) - k W^i - mean]
   (:func:`~polywear_ros.programs.prediction.evolution.
   update_profile`, orders above ``max_order`` filtered).

The loop state is saved after every iteration with its history
(:mod:`polywear_ros.programs.prediction.history`); :func:`run_prediction` with ``resume=True``
continues from the last saved iteration and gives exactly the result of an uninterrupted run.
Speed, track and k may change per iteration (a scalar or one value per iteration).
:func:`predict` runs a scenario (:mod:`polywear_ros.programs.prediction.config`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from polywear_ros.core.arrays import readonly_array
from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import finite_vector, integer
from polywear_ros.physics.dynamics.registry import DynamicsModel
from polywear_ros.physics.excitation.samples import check_seed
from polywear_ros.physics.oor.profile import GRID_SIZE
from polywear_ros.physics.oor.spectrum import order_levels_db
from polywear_ros.programs.prediction.accumulate import feed_in_blocks
from polywear_ros.programs.prediction.config import PredictConfig, load_predict_config
from polywear_ros.programs.prediction.history import (
    resume_history,
    run_fingerprint,
    save_history,
)
from polywear_ros.programs.prediction.loop import PredictionLoop
from polywear_ros.programs.prediction.operating import (
    OperatingProfile,
    simulate_operating_wear,
)
from polywear_ros.programs.prediction.plans import (
    IterationPlan,
    TrackSpec,
    build_track,
    iteration_plans,
)
from polywear_ros.programs.prediction.wear_run import (
    WearSettings,
    iteration_distance_m,
    simulate_wear,
)
from polywear_ros.programs.progress import progress_bar

__all__ = ["PredictResult", "predict", "prediction_result", "run_prediction"]

FloatArray = npt.NDArray[np.float64]

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True, eq=False)
class PredictResult:
    """OOR evolution of :func:`run_prediction` (all arrays read-only).

    Attributes:
        wheel_ids: The wheels, in the order of the wheel axis.
        iteration: 0..I, shape ``(I + 1,)``.
        profiles_m: OOR^i per wheel, m, ``(I + 1, wheels, N)``; row 0 the initial profiles.
        wear_per_revolution_m: W^i per wheel (m per revolution), ``(I, wheels, N)``.
        order_level_db: Eq. 5-3 levels of orders 1..max_order, ``(I + 1, wheels, max_order)``.
        runout_m: max - min per profile, ``(I + 1, wheels)``.
        speed_mps: Speed of each iteration, ``(I,)``.
        amplification: k of each iteration, ``(I,)``.
        track_kind: Track kind of each iteration.
        contact_lost: Per iteration, True if a wheel lost contact.
        distance_m: Represented running distance after each iteration (sum of k C), ``(I+1,)``.
        circumference_m: C = 2 pi r0.
        max_order: Highest order kept by the filter.
        revolutions_per_iteration: Revolutions averaged per iteration.
        settling_s: Lead-in simulated and discarded before each iteration's revolutions.
        resumed_from: Iteration the run resumed from (0 for a fresh run).
        wheel_radius_m: Wheel radius of the dynamics, ``(I + 1,)`` (m): row i < I the radius
            iteration i + 1 ran with, row I the radius after the last iteration; r0 throughout
            without the operating profile's radius reduction (docs/decisions.md D52).
        mean_radial_wear_m: Mean radial wear of each iteration per wheel, k mean_theta(W^i),
            ``(I, wheels)`` (m): what the OOR update removes as the mean.
    """

    wheel_ids: tuple[str, ...]
    iteration: npt.NDArray[np.int64]
    profiles_m: FloatArray
    wear_per_revolution_m: FloatArray
    order_level_db: FloatArray
    runout_m: FloatArray
    speed_mps: FloatArray
    amplification: FloatArray
    track_kind: tuple[str, ...]
    contact_lost: npt.NDArray[np.bool_]
    distance_m: FloatArray
    circumference_m: float
    max_order: int
    revolutions_per_iteration: int
    settling_s: float
    resumed_from: int = 0
    wheel_radius_m: FloatArray = field(default_factory=lambda: readonly_array(np.zeros(0)))
    mean_radial_wear_m: FloatArray = field(default_factory=lambda: readonly_array(np.zeros((0, 0))))


def run_prediction(
    model: DynamicsModel,
    initial_profiles: Mapping[str, npt.ArrayLike] | npt.ArrayLike,
    *,
    iterations: int,
    speed_mps: float | Sequence[float],
    amplification: float | Sequence[float] = 1e6,
    track: TrackSpec | Sequence[TrackSpec] | None = None,
    revolutions_per_iteration: int = 5,
    max_order: int = 40,
    settling_s: float = 0.3,
    wear: WearSettings | None = None,
    output_rate_hz: float = 5000.0,
    dt_s: float = 1e-4,
    state_file: str | Path | None = None,
    resume: bool = False,
    progress: bool | None = None,
    callback: Callable[[int, PredictionLoop], None] | None = None,
    chunk_s: float = 20.0,
    operating: OperatingProfile | None = None,
) -> PredictResult:
    """Run the prediction loop of seed Figures 3-1/3-12 in process (module docstring).

    Args:
        model: Dynamics model (:func:`polywear_ros.physics.dynamics.load_model`).
        initial_profiles: OOR^0 (m, on the 4096 theta grid): one profile for every wheel, or
            wheel id -> profile (missing wheels are round).
        iterations: Number of iterations I >= 1 (the seed's Figure 3-8: 10).
        speed_mps: V (m/s), a scalar or one per iteration (seed: 70 km/h).
        amplification: k, a scalar or one per iteration (seed: 1e6; 1e4 with random track).
        track: TrackSpec (or one per iteration); None is a perfect track.
        revolutions_per_iteration: Revolutions averaged per iteration after the lead-in (seed
            Figure 3-8: 5; 1000 with random track, seed 3.3.4.2).
        max_order: Orders above it are filtered (seed: 40).
        settling_s: Lead-in per iteration, simulated and discarded (s).
        wear: Wear settings (KTH local 50 x 50 by default).
        output_rate_hz: Dynamics output rate (Hz): the wear is computed on every sample.
        dt_s: Integration step (s).
        state_file: PredictionLoop NPZ state written after every iteration (with its history
            file beside it, :func:`history_path`); None keeps nothing on disk.
        resume: Continue from ``state_file`` if it exists.
        progress: tqdm bar on stderr; None shows it only on a terminal.
        callback: Called after every saved iteration with (iteration, loop); an exception
            raised there stops the run (what was saved stays).
        chunk_s: Simulated seconds per dynamics chunk.
        operating: An :class:`~polywear_ros.programs.prediction.operating.OperatingProfile`
            (speed profile, resistance torque, route, radius reduction, hardness variation;
            docs/decisions.md D52), or None: the constant-speed loop. With a speed profile an
            iteration's ``speed_mps`` is its first knot's speed.

    Returns:
        The :class:`PredictResult` of iterations 0..I.

    Raises:
        InputError: Bad inputs, or a state/history that does not belong to this run.
        ModelError: The dynamics failed.
    """
    n_iter = integer("iterations", iterations, minimum=1)
    n_rev = integer("revolutions_per_iteration", revolutions_per_iteration, minimum=1)
    wear = wear or WearSettings()
    if operating is not None and not isinstance(operating, OperatingProfile):
        raise InputError("operating", operating, "None or an OperatingProfile")
    speeds_in = speed_mps
    if operating is not None and operating.speed_profile:
        base = iteration_plans(speed_mps, amplification, track, n_iter)
        speeds_in = [operating.start_speed_mps(i, p.speed_mps) for i, p in enumerate(base)]
    plans = iteration_plans(speeds_in, amplification, track, n_iter)
    for p in plans:
        check_seed(p.track.seed)
    wheels = tuple(model.wheel_ids)
    r0 = float(model.parameters["wheelset.radius_m"])
    circ = _TWO_PI * r0
    if isinstance(initial_profiles, Mapping):
        unknown = sorted(set(map(str, initial_profiles)) - set(wheels))
        if unknown:
            raise InputError("initial_profiles", unknown[0], f"wheel ids among {wheels}")
        init = {
            str(w): finite_vector(f"initial profile of {w}", p, min_size=4)
            for w, p in initial_profiles.items()
        }
        n_grid = next(iter(init.values())).size if init else GRID_SIZE
        initial = np.stack([init.get(w, np.zeros(n_grid)) for w in wheels])
    else:
        one = finite_vector("initial_profiles", initial_profiles, min_size=4)
        initial = np.stack([one for _ in wheels])
    n_grid = initial.shape[1]
    loop = PredictionLoop(
        n_rev,
        plans[0].amplification,
        max_order,
        r0,
        n_grid=n_grid,
        initial_profiles=dict(zip(wheels, initial, strict=True)),
    )
    fingerprint = run_fingerprint(
        model,
        initial,
        wheels,
        {
            "revolutions": n_rev,
            "max_order": int(max_order),
            "settling_s": float(settling_s),
            "wear": asdict(wear),
            "output_rate_hz": float(output_rate_hz),
            "dt_s": float(dt_s),
            "chunk_s": float(chunk_s),
            **({} if operating is None else {"operating": operating.key()}),
        },
    )
    profiles: list[FloatArray] = [initial.copy()]
    wears: list[FloatArray] = []
    lost_flags: list[bool] = []
    start = 0
    if state_file is not None and resume and Path(state_file).exists():
        start, profiles, wears, lost_flags = resume_history(
            loop, Path(state_file), wheels, fingerprint, plans, initial
        )
    start = min(start, n_iter)
    reduce = operating is not None and operating.radius_reduction
    radii = [r0]
    for w_it in wears:  # resumed iterations: the radius they left
        k_i = plans[len(radii) - 1].amplification
        radii.append(radii[-1] - (k_i * float(np.mean(w_it)) if reduce else 0.0))
    bar = progress_bar(
        (n_iter - start) * n_rev, enabled=progress, desc="polywear predict", unit="rev"
    )
    try:
        for i in range(start, n_iter):
            plan = plans[i]
            loop.amplification = plan.amplification
            model_i = model
            circ_i = circ
            if reduce and radii[i] != r0:
                model_i = model.with_parameters(wheelset__radius_m=radii[i])
                circ_i = _TWO_PI * radii[i]
                loop.nominal_radius_m = radii[i]
            v_top = plan.speed_mps
            if operating is not None and operating.knots(i):
                v_top = max(v for _, v in operating.knots(i))
            distance = iteration_distance_m(n_rev, circ_i, v_top, output_rate_hz)
            irr = build_track(
                plan.track,
                distance + settling_s * v_top,
                i,
                speed_mps=v_top,
                dt_s=dt_s,
            )
            oor = {w: loop.profile(w) for w in wheels}
            done = [0.0]

            def tick(x: float, done: list[float] = done) -> None:
                rev = min(x / circ, float(n_rev))
                bar.update(rev - done[0])
                done[0] = rev

            if operating is None:
                run = simulate_wear(
                    model,
                    plan.speed_mps,
                    distance,
                    irr,
                    oor,
                    wear,
                    settling_s=settling_s,
                    output_rate_hz=output_rate_hz,
                    dt_s=dt_s,
                    chunk_s=chunk_s,
                    on_chunk=tick,
                )
            else:
                run = simulate_operating_wear(
                    model_i,
                    plan.speed_mps,
                    distance,
                    irr,
                    oor,
                    wear,
                    operating,
                    iteration=i,
                    settling_s=settling_s,
                    output_rate_hz=output_rate_hz,
                    dt_s=dt_s,
                    chunk_s=chunk_s,
                    on_chunk=tick,
                )
            new = np.empty_like(initial)
            w_it = np.empty_like(initial)
            for j, w in enumerate(wheels):
                loop.accumulator.reset(w)
                results = feed_in_blocks(loop.add_wear, w, run.rolling_angle_rad[w], run.wear_m[w])
                if len(results) != 1:
                    covered = loop.accumulator.revolutions(w)
                    raise InputError(
                        "revolutions_per_iteration",
                        n_rev,
                        f"revolutions the run covers (wheel {w} covered "
                        f"{covered:.4f}); the rolling radius is far from r0",
                    )
                loop.accumulator.reset(w)
                new[j] = results[0].profile_m
                w_it[j] = results[0].wear_per_revolution_m
            profiles.append(new)
            wears.append(w_it)
            lost_flags.append(run.contact_lost)
            radii.append(radii[i] - (plan.amplification * float(np.mean(w_it)) if reduce else 0.0))
            bar.update(n_rev - done[0])
            if state_file is not None:
                save_history(
                    Path(state_file), fingerprint, plans[: i + 1], profiles, wears, lost_flags
                )
                loop.save(state_file)
            if callback is not None:
                callback(i + 1, loop)
    finally:
        bar.close()
    return prediction_result(
        wheels,
        profiles,
        wears,
        lost_flags,
        plans,
        circumference_m=circ,
        max_order=int(max_order),
        revolutions_per_iteration=n_rev,
        settling_s=float(settling_s),
        resumed_from=start,
        wheel_radius_m=radii,
    )


def prediction_result(
    wheels: tuple[str, ...],
    profiles: Sequence[FloatArray],
    wears: Sequence[FloatArray],
    lost: Sequence[bool],
    plans: Sequence[IterationPlan],
    *,
    circumference_m: float,
    max_order: int,
    revolutions_per_iteration: int,
    settling_s: float,
    resumed_from: int = 0,
    wheel_radius_m: Sequence[float] | None = None,
) -> PredictResult:
    """The :class:`PredictResult` of a run's profiles and wear (in process or over ROS).

    Args:
        wheels: The wheel ids.
        profiles: OOR^0..OOR^I, each ``(wheels, N)`` (m).
        wears: W^1..W^I, each ``(wheels, N)`` (m per revolution).
        lost: Per iteration, True if a wheel lost contact.
        plans: The iterations' plans (at least I).
        circumference_m: C = 2 pi r0 (m).
        max_order: Highest order of the levels.
        revolutions_per_iteration: Revolutions averaged per iteration.
        settling_s: Lead-in per iteration (s).
        resumed_from: Iteration the run resumed from.
        wheel_radius_m: The radius of each iteration and after the last, ``(I + 1,)`` (m);
            None: r0 = circumference / 2 pi throughout.

    Returns:
        The result, its arrays read-only.
    """
    prof = np.stack(profiles)
    n_it = prof.shape[0] - 1
    n_grid = prof.shape[2]
    wear = np.stack(wears) if wears else np.zeros((0, len(wheels), n_grid))
    levels = np.stack([[order_levels_db(p, max_order) for p in row] for row in prof])
    ks = np.array([p.amplification for p in plans[:n_it]])
    radius = (
        np.full(n_it + 1, circumference_m / _TWO_PI)
        if wheel_radius_m is None
        else np.asarray(wheel_radius_m, dtype=np.float64)[: n_it + 1]
    )
    if wheel_radius_m is None:
        distance = np.concatenate(([0.0], np.cumsum(ks * circumference_m)))
    else:
        distance = np.concatenate(([0.0], np.cumsum(ks * _TWO_PI * radius[:n_it])))
    return PredictResult(
        wheel_ids=wheels,
        iteration=readonly_array(np.arange(n_it + 1), np.int64),
        profiles_m=readonly_array(prof),
        wear_per_revolution_m=readonly_array(wear),
        order_level_db=readonly_array(levels),
        runout_m=readonly_array(np.ptp(prof, axis=2)),
        speed_mps=readonly_array([p.speed_mps for p in plans[:n_it]]),
        amplification=readonly_array(ks),
        track_kind=tuple(p.track.kind for p in plans[:n_it]),
        contact_lost=readonly_array(lost, np.bool_),
        distance_m=readonly_array(distance),
        circumference_m=circumference_m,
        max_order=max_order,
        revolutions_per_iteration=revolutions_per_iteration,
        settling_s=settling_s,
        resumed_from=resumed_from,
        wheel_radius_m=readonly_array(radius),
        mean_radial_wear_m=readonly_array(ks[:, None] * np.mean(wear, axis=2)),
    )


def predict(
    config: PredictConfig | str | Path,
    *,
    state_file: str | Path | None = None,
    resume: bool = False,
    progress: bool | None = None,
    **overrides: Any,
) -> PredictResult:
    """Run a prediction scenario (a :class:`PredictConfig` or its YAML file).

    Args:
        config: The scenario.
        state_file: NPZ state written after every iteration (None: none).
        resume: Continue from ``state_file``.
        progress: tqdm bar (None: only on a terminal).
        **overrides: PredictConfig fields to replace (e.g. ``iterations=3``).

    Returns:
        The :class:`PredictResult`.
    """
    from polywear_ros.physics.dynamics import load_model  # noqa: PLC0415

    cfg = config if isinstance(config, PredictConfig) else load_predict_config(config)
    if overrides:
        cfg = replace(cfg, **overrides)
    model = load_model(cfg.model_config)
    return run_prediction(
        model,
        cfg.initial_profile(),
        iterations=cfg.iterations,
        speed_mps=cfg.speed_mps,
        amplification=cfg.amplification,
        track=cfg.track,
        revolutions_per_iteration=cfg.revolutions_per_iteration,
        max_order=cfg.max_order,
        settling_s=cfg.settling_s,
        wear=cfg.wear,
        output_rate_hz=cfg.output_rate_hz,
        dt_s=cfg.dt_s,
        state_file=state_file,
        resume=resume,
        progress=progress,
        operating=cfg.operating,
    )
