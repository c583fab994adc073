"""The in-process OOR prediction loop of seed Figures 3-1 and 3-12 (seed 3.2.2, DESIGN.md 6).

Pure numpy/numba, no ROS. One iteration i:

1. MBS run (step 1): :func:`polywear_ros.physics.dynamics.simulate` of the wheelset at the
   iteration's
   speed with the current OOR of every wheel and the iteration's track (none, a harmonic
   vertical irregularity on both rails, or a random spectrum drawn with
   ``iteration_seed(seed, i)`` so that every iteration sees a new, uncorrelated track, seed
   3.3.7). Every iteration is a new run from the static equilibrium at x = 0, phi = 0 (as the
   seed's Simpack runs). The first ``settling_s`` seconds (default 0.3 s, about 16 time
   constants of the P2 mode of Table 3-1, damping ratio 0.05 at 56 Hz) are a lead-in that is
   simulated and **discarded**: the start transient from the static equilibrium would otherwise
   enter the wear. Long iterations are simulated in chunks (the state carried over exactly).
2. Wear (step 2): the local KTH wear of every output sample of every wheel,
   :func:`polywear_ros.physics.wear.local.local_wear_depth_batch` (FASTSIM 50 x 50 by default),
   from the
   nine contact parameters of the run (:class:`WearSettings`). The seed's chapter 3 uses the KTH
   local model; a global model (T gamma) gives no OOR-dependent wear on tangent track without
   traction (docs/decisions.md).
3. Accumulation (step 3): :class:`polywear_ros.programs.prediction.loop.PredictionLoop` (its
   :class:`~polywear_ros.programs.prediction.accumulate.WearAccumulator`) averages the wear over
   exactly
   ``revolutions_per_iteration`` revolutions after the lead-in onto the 4096 grid.
4. Update (step 4): OOR^i = F[OOR^(i-1) - k W^i - mean]
   (:func:`~polywear_ros.programs.prediction.evolution.
   update_profile`, orders above ``max_order`` filtered).

The loop state (PredictionLoop NPZ: profile, iteration and represented distance per wheel) is
saved after every iteration, with a history file beside it (the profiles and W of every
completed iteration and each iteration's parameters); :func:`run_prediction` with
``resume=True`` continues from the last saved iteration and gives exactly the result of an
uninterrupted run (every iteration is its own deterministic run). Speed, track and k may change
per iteration (a scalar or one value per iteration).
"""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
import warnings
import zipfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.core.validation import choice, finite_float, positive_float
from polywear_ros.physics.oor.profile import GRID_SIZE, _as_profile, load_oor_csv
from polywear_ros.physics.oor.spectrum import order_levels_db
from polywear_ros.programs.prediction.loop import PredictionLoop

__all__ = [
    "HISTORY_FORMAT",
    "TRACK_KINDS",
    "IterationPlan",
    "PredictConfig",
    "PredictResult",
    "TrackSpec",
    "WearSettings",
    "build_track",
    "contact_wear",
    "history_path",
    "iteration_distance_m",
    "load_predict_config",
    "predict",
    "run_periods",
    "run_prediction",
    "simulate_wear",
]

FloatArray = npt.NDArray[np.float64]

HISTORY_FORMAT = 1
"""Version of the history NPZ written beside the PredictionLoop state."""

TRACK_KINDS = ("none", "harmonic", "random")
_TWO_PI = 2.0 * math.pi


# --------------------------------------------------------------------------------------------
# settings
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class WearSettings:
    """Local wear of every contact sample (seed 3.2.3: KTH local, Eq. 4-2).

    Attributes:
        model: ``"kth"`` (the seed's chapter 3), ``"usfd"`` or ``"zobory"`` (local method).
        nx: FASTSIM elements along x (seed Figure 4-3: >= 50).
        ny: FASTSIM strips across.
        friction: Friction coefficient; None takes the dynamics model's ``contact.friction``.
        shear_modulus_pa: G; None takes the dynamics model's (E / 2(1 + nu)).
        density_kgpm3: Wheel steel density (seed Table 4-3).
        hardness_pa: Hardness (seed Table 4-3, 2.94 GPa).
        method: Local wear index 1 (Eq. 4-36) or 2 (Eq. 4-37).
        handling: ``"average"`` or ``"maximum"`` (seed 4.2.3).
        regimes: Apply the wear regimes of Table 4-1.
    """

    model: str = "kth"
    nx: int = 50
    ny: int = 50
    friction: float | None = None
    shear_modulus_pa: float | None = None
    density_kgpm3: float = 7850.0
    hardness_pa: float = 2.94e9
    method: int = 1
    handling: str = "average"
    regimes: bool = True


@dataclass(frozen=True)
class TrackSpec:
    """The track of one iteration.

    Attributes:
        kind: ``"none"`` (perfect track), ``"harmonic"`` (vertical, the same on both rails,
            z = amplitude sin(2 pi x / wavelength + phase), seed 3.3.6) or ``"random"`` (a
            spectrum of :mod:`polywear_ros.physics.excitation.spectra`, a new sample per iteration).
        wavelength_m: Harmonic wavelength (m); C / n excites order n.
        amplitude_m: Harmonic amplitude (m) (seed Figure 3-13: 10 um).
        phase_rad: Harmonic phase at x = 0.
        spectrum: Spectrum name for ``"random"`` (seed 3.3.7: ``fra5``).
        include: Channels of the random track (``("vertical",)``: seed Figure 3-15).
        wavelength_band_m: Wavelength band of the random track (m).
        seed: Base seed; iteration i draws with ``iteration_seed(seed, i)``.
        spacing_m: Track grid spacing (m); None: wavelength / 32 (harmonic) or the shortest
            wavelength / 8 (random).
    """

    kind: str = "none"
    wavelength_m: float | None = None
    amplitude_m: float = 10e-6
    phase_rad: float = 0.0
    spectrum: str = "fra5"
    include: tuple[str, ...] = ("vertical",)
    wavelength_band_m: tuple[float, float] = (1.0, 50.0)
    seed: int = 0
    spacing_m: float | None = None

    def __post_init__(self) -> None:
        choice("track.kind", self.kind, TRACK_KINDS)
        if self.kind == "harmonic":
            if self.wavelength_m is None:
                raise InputError("track.wavelength_m", None, "a wavelength (m) for kind harmonic")
            positive_float("track.wavelength_m", self.wavelength_m)
            finite_float(
                "track.amplitude_m", self.amplitude_m, "a finite amplitude >= 0 (m)", minimum=0.0
            )
        if self.spacing_m is not None:
            positive_float("track.spacing_m", self.spacing_m)


@dataclass(frozen=True)
class IterationPlan:
    """Parameters of one iteration (they may change between iterations, DESIGN.md 6).

    Attributes:
        speed_mps: V (m/s).
        amplification: k of the OOR update.
        track: The iteration's track.
    """

    speed_mps: float
    amplification: float
    track: TrackSpec

    def key(self) -> str:
        """A canonical JSON text of the plan (compared on resume)."""
        return json.dumps(asdict(self), sort_keys=True)


def _per_iteration(name: str, value: Any, iterations: int) -> list[Any]:
    if isinstance(value, str | bytes | TrackSpec | Mapping) or not isinstance(value, Sequence):
        return [value] * iterations
    items = list(value)
    if len(items) == 1:
        return items * iterations
    if len(items) < iterations:
        raise InputError(
            name,
            f"{len(items)} values",
            f"a scalar or at least one value per iteration ({iterations})",
        )
    return items[:iterations]


def _plans(speed: Any, amplification: Any, track: Any, iterations: int) -> list[IterationPlan]:
    speeds = _per_iteration("speed_mps", speed, iterations)
    ks = _per_iteration("amplification", amplification, iterations)
    tracks = _per_iteration("track", track, iterations)
    plans = []
    for i in range(iterations):
        t = tracks[i]
        if t is None:
            t = TrackSpec()
        elif isinstance(t, Mapping):
            t = _track_from_mapping(t, f"track[{i}]")
        elif not isinstance(t, TrackSpec):
            raise InputError(f"track[{i}]", t, "a TrackSpec, a mapping or None")
        plans.append(
            IterationPlan(
                speed_mps=positive_float(f"speed_mps[{i}]", speeds[i], "a finite speed > 0 (m/s)"),
                amplification=finite_float(
                    f"amplification[{i}]", ks[i], "a finite k >= 0", minimum=0.0
                ),
                track=t,
            )
        )
    return plans


def _track_from_mapping(m: Mapping[str, Any], name: str) -> TrackSpec:
    allowed = set(TrackSpec.__dataclass_fields__)
    unknown = sorted(set(m) - allowed)
    if unknown:
        raise InputError(
            f"{name}.{unknown[0]}", m[unknown[0]], f"one of the track fields {sorted(allowed)}"
        )
    values = dict(m)
    if "include" in values:
        values["include"] = tuple(values["include"])
    if "wavelength_band_m" in values:
        values["wavelength_band_m"] = tuple(float(v) for v in values["wavelength_band_m"])
    try:
        return TrackSpec(**values)
    except TypeError as exc:
        raise InputError(name, m, f"track fields ({exc})") from exc


def build_track(spec: TrackSpec, length_m: float, iteration: int) -> Any:
    """The track irregularity of one iteration (None for a perfect track).

    Args:
        spec: The track specification.
        length_m: Track length needed (m), from x = 0.
        iteration: Iteration number (the random seed is ``iteration_seed(spec.seed, i)``).

    Returns:
        A :class:`polywear_ros.physics.excitation.TrackIrregularity` or None.
    """
    from polywear_ros.physics.excitation import iteration_seed  # noqa: PLC0415
    from polywear_ros.physics.excitation.samples import harmonic  # noqa: PLC0415
    from polywear_ros.physics.excitation.track import (  # noqa: PLC0415
        track_from_profiles,
        track_irregularity,
    )

    if spec.kind == "none":
        return None
    length = positive_float("length_m", length_m) + 1.0
    if spec.kind == "harmonic":
        assert spec.wavelength_m is not None
        spacing = spec.spacing_m or spec.wavelength_m / 32.0
        h = harmonic(length, spacing, spec.wavelength_m, spec.amplitude_m, spec.phase_rad)
        z = np.asarray(h.value_m)
        return track_from_profiles(
            h.distance_m,
            vertical_left_m=z,
            vertical_right_m=z,
            source=f"harmonic {spec.wavelength_m:g} m",
        )
    spacing = spec.spacing_m or spec.wavelength_band_m[0] / 8.0
    return track_irregularity(
        spec.spectrum,
        length,
        spacing,
        iteration_seed(spec.seed, iteration),
        spec.wavelength_band_m,
        include=spec.include,
    )


# --------------------------------------------------------------------------------------------
# simulation + wear
# --------------------------------------------------------------------------------------------


def contact_wear(
    model: Any,
    contact: Any,
    speed_mps: float,
    wear: WearSettings,
    select: slice | npt.NDArray[Any] | None = None,
) -> FloatArray:
    """Local wear depth per passage of every sample of one wheel's contact (seed Eq. 4-2).

    Args:
        model: The dynamics model (friction and shear modulus unless ``wear`` gives them).
        contact: A :class:`polywear_ros.physics.dynamics.WheelContact`.
        speed_mps: V (m/s).
        wear: The wear settings.
        select: Samples to use (a slice, boolean mask or index array; all by default).

    Returns:
        Depth per sample (m), >= 0.
    """
    from polywear_ros.physics.wear.local import local_wear_depth_batch  # noqa: PLC0415

    s = slice(None) if select is None else select
    friction = (
        float(model.parameters["contact.friction"]) if wear.friction is None else wear.friction
    )
    g = model.contact.shear_modulus_pa if wear.shear_modulus_pa is None else wear.shear_modulus_pa
    return local_wear_depth_batch(
        contact.semi_axis_a_m[s],
        contact.semi_axis_b_m[s],
        contact.normal_force_n[s],
        contact.creepage_longitudinal[s],
        contact.creepage_lateral[s],
        contact.spin_1pm[s],
        wear.model,
        speed_mps,
        friction=friction,
        shear_modulus_pa=g,
        c11=contact.c11[s],
        c22=contact.c22[s],
        c23=contact.c23[s],
        density_kgpm3=wear.density_kgpm3,
        hardness_pa=wear.hardness_pa,
        nx=wear.nx,
        ny=wear.ny,
        method=wear.method,
        handling=wear.handling,
        regimes=wear.regimes,
    )


def iteration_distance_m(
    revolutions: int, circumference_m: float, speed_mps: float, output_rate_hz: float
) -> float:
    """Distance simulated after the lead-in of one iteration (m).

    A little more than ``revolutions`` turns (0.2 % and four samples), so that every wheel
    covers them although its rolling radius differs slightly from r0; the wear after exactly
    ``revolutions`` turns is not used. Shared by :func:`run_prediction` and the
    ``vehicle_dynamics`` node's iteration mode, so that both simulate the same samples.
    """
    return revolutions * circumference_m * 1.002 + 4.0 * speed_mps / output_rate_hz


def run_periods(
    distance_m: float, speed_mps: float, settling_s: float, output_rate_hz: float
) -> tuple[int, int]:
    """Output samples of a run of :func:`simulate_wear`: (lead-in samples, output periods).

    The run has ``periods + 1`` samples (index 0 the static equilibrium); those with index
    < ``lead`` are the discarded lead-in. Shared with the ``vehicle_dynamics`` iteration mode.
    """
    lead = math.ceil(settling_s * output_rate_hz - 1e-9)
    periods = math.ceil((distance_m / speed_mps + settling_s) * output_rate_hz)
    return lead, periods


@dataclass(frozen=True, eq=False)
class WearRun:
    """Wear time series of one run after its lead-in (:func:`simulate_wear`).

    Attributes:
        time_s: Sample times from the start of the run (s), lead-in excluded.
        distance_m: Contact position (m).
        rolling_angle_rad: Wheel id -> unwrapped rolling angle (rad).
        wear_m: Wheel id -> wear depth per passage (m).
        normal_force_n: Wheel id -> normal force (N).
        contact_lost: True if a wheel lost contact at any sample (lead-in included).
        lead_in_samples: Number of output samples discarded.
    """

    time_s: FloatArray
    distance_m: FloatArray
    rolling_angle_rad: Mapping[str, FloatArray]
    wear_m: Mapping[str, FloatArray]
    normal_force_n: Mapping[str, FloatArray]
    contact_lost: bool
    lead_in_samples: int


def simulate_wear(  # noqa: PLR0917 - the run's physical inputs
    model: Any,
    speed_mps: float,
    distance_m: float,
    irregularity: Any,
    oor: Mapping[str, npt.ArrayLike] | None,
    wear: WearSettings,
    *,
    settling_s: float = 0.3,
    output_rate_hz: float = 5000.0,
    dt_s: float = 1e-4,
    wheels: Sequence[str] | None = None,
    chunk_s: float = 20.0,
    on_chunk: Callable[[float], None] | None = None,
) -> WearRun:
    """Simulate the lead-in plus ``distance_m`` and the local wear of every sample after it.

    The run is integrated in chunks of ``chunk_s`` seconds (the end state of a chunk is the
    start state of the next, its duplicate first sample dropped), so memory stays bounded for
    1000 revolutions; the wear is computed chunk by chunk.

    Args:
        model: Dynamics model.
        speed_mps: V (m/s).
        distance_m: Distance after the lead-in (m).
        irregularity: Track irregularity or None.
        oor: Wheel id -> profile (m) on the theta grid.
        wear: Wear settings.
        settling_s: Lead-in duration (s), discarded.
        output_rate_hz: Output rate (Hz).
        dt_s: Integration step (s).
        wheels: Wheels whose wear is computed (all by default).
        chunk_s: Simulated duration per chunk (s).
        on_chunk: Called with the distance (m) after the lead-in covered by each chunk.

    Returns:
        The :class:`WearRun`.
    """
    from polywear_ros.physics.dynamics import ContactLossWarning, simulate  # noqa: PLC0415

    v = positive_float("speed_mps", speed_mps)
    settle = finite_float("settling_s", settling_s, "a duration >= 0 (s)", minimum=0.0)
    rate = positive_float("output_rate_hz", output_rate_hz)
    lead, total_periods = run_periods(positive_float("distance_m", distance_m), v, settle, rate)
    chunk_periods = max(1, round(positive_float("chunk_s", chunk_s) * rate))
    ids = tuple(model.wheel_ids if wheels is None else wheels)
    parts: dict[str, list[list[FloatArray]]] = {w: [[], [], []] for w in ids}
    times: list[FloatArray] = []
    dists: list[FloatArray] = []
    state = None
    x = 0.0
    index = 0  # global index of the next new sample
    done_periods = 0
    lost = False
    while done_periods < total_periods:
        periods = min(chunk_periods, total_periods - done_periods)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ContactLossWarning)
            res = simulate(
                model,
                v,
                periods * v / rate,
                irregularity,
                oor,
                dt_s=dt_s,
                output_rate_hz=rate,
                start_distance_m=x,
                initial_state=state,
            )
        lost |= res.contact_lost or any(issubclass(w.category, ContactLossWarning) for w in caught)
        first = 0 if state is None else 1
        n = res.time_s.size
        g = np.arange(index, index + n - first)
        keep = np.flatnonzero(g >= lead) + first
        if keep.size:
            times.append((index - first + keep) / rate)
            dists.append(res.distance_m[keep])
            for w in ids:
                c = res.contact[w]
                parts[w][0].append(c.rolling_angle_rad[keep])
                parts[w][1].append(contact_wear(model, c, v, wear, keep))
                parts[w][2].append(c.normal_force_n[keep])
        index += n - first
        done_periods += periods
        state = res.state[-1].copy()
        x = float(res.distance_m[-1])
        if on_chunk is not None:
            on_chunk(max(0.0, x - settle * v))
    if lost:
        warnings.warn(
            f"{model.name}: wheel-rail contact lost during the run at {v:.4g} m/s",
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
    )


# --------------------------------------------------------------------------------------------
# the loop
# --------------------------------------------------------------------------------------------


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


def _ro(a: npt.ArrayLike, dtype: Any = np.float64) -> npt.NDArray[Any]:
    out: npt.NDArray[Any] = np.array(a, dtype=dtype)
    out.setflags(write=False)
    return out


def history_path(state_file: str | Path) -> Path:
    """The history file written beside a state file (``<state>.history.npz``)."""
    p = Path(state_file)
    return p.with_name(p.name + ".history.npz")


def _save_npz(path: Path, **arrays: Any) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
        with os.fdopen(fd, "wb") as handle:
            np.savez(handle, **arrays)
        Path(tmp).replace(path)
    except OSError as exc:
        raise InputError("state_file", str(path), f"a writable file ({exc.strerror})") from exc


def _fingerprint(
    model: Any, initial: FloatArray, wheels: Sequence[str], settings: Mapping[str, Any]
) -> str:
    params = {k: float(v) for k, v in sorted(model.parameters.items())}
    digest = float(np.sum(initial * np.arange(1, initial.size + 1).reshape(initial.shape)))
    return json.dumps(
        {
            "model": model.name,
            "parameters": params,
            "wheels": list(wheels),
            "initial": repr(digest),
            **settings,
        },
        sort_keys=True,
    )


def _progress(total: float, enabled: bool | None, desc: str) -> Any:
    from tqdm import tqdm  # noqa: PLC0415

    disable = (not sys.stderr.isatty()) if enabled is None else not enabled
    return tqdm(
        total=total,
        desc=desc,
        unit="rev",
        disable=disable,
        leave=False,
        bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f} rev [{elapsed}<{remaining}]",
    )


def run_prediction(
    model: Any,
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

    Returns:
        The :class:`PredictResult` of iterations 0..I.

    Raises:
        InputError: Bad inputs, or a state/history that does not belong to this run.
        ModelError: The dynamics failed.
    """
    from polywear_ros.physics.excitation.samples import _check_seed  # noqa: PLC0415

    if (
        isinstance(iterations, bool)
        or not isinstance(iterations, int | np.integer)
        or iterations < 1
    ):
        raise InputError("iterations", iterations, "an integer >= 1")
    n_iter = int(iterations)
    if (
        isinstance(revolutions_per_iteration, bool)
        or not isinstance(revolutions_per_iteration, int | np.integer)
        or revolutions_per_iteration < 1
    ):
        raise InputError("revolutions_per_iteration", revolutions_per_iteration, "an integer >= 1")
    n_rev = int(revolutions_per_iteration)
    wear = wear or WearSettings()
    plans = _plans(speed_mps, amplification, track, n_iter)
    for p in plans:
        _check_seed(p.track.seed)
    wheels = tuple(model.wheel_ids)
    r0 = float(model.parameters["wheelset.radius_m"])
    circ = _TWO_PI * r0
    if isinstance(initial_profiles, Mapping):
        unknown = sorted(set(map(str, initial_profiles)) - set(wheels))
        if unknown:
            raise InputError("initial_profiles", unknown[0], f"wheel ids among {wheels}")
        init = {
            str(w): _as_profile(p, f"initial profile of {w}") for w, p in initial_profiles.items()
        }
        n_grid = next(iter(init.values())).size if init else GRID_SIZE
        initial = np.stack([init.get(w, np.zeros(n_grid)) for w in wheels])
    else:
        one = _as_profile(initial_profiles, "initial_profiles")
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
    fingerprint = _fingerprint(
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
        },
    )
    profiles: list[FloatArray] = [initial.copy()]
    wears: list[FloatArray] = []
    lost_flags: list[bool] = []
    start = 0
    if state_file is not None and resume and Path(state_file).exists():
        start, profiles, wears, lost_flags = _resume(
            loop, Path(state_file), wheels, fingerprint, plans, initial
        )
    start = min(start, n_iter)
    bar = _progress((n_iter - start) * n_rev, progress, "polywear predict")
    try:
        for i in range(start, n_iter):
            plan = plans[i]
            loop.amplification = plan.amplification
            distance = iteration_distance_m(n_rev, circ, plan.speed_mps, output_rate_hz)
            irr = build_track(plan.track, distance + settling_s * plan.speed_mps, i)
            oor = {w: loop.profile(w) for w in wheels}
            done = [0.0]

            def tick(x: float, done: list[float] = done) -> None:
                rev = min(x / circ, float(n_rev))
                bar.update(rev - done[0])
                done[0] = rev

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
            new = np.empty_like(initial)
            w_it = np.empty_like(initial)
            for j, w in enumerate(wheels):
                loop.accumulator.reset(w)
                results = loop.add_wear(w, run.rolling_angle_rad[w], run.wear_m[w])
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
            bar.update(n_rev - done[0])
            if state_file is not None:
                _save_history(
                    Path(state_file), fingerprint, plans[: i + 1], profiles, wears, lost_flags
                )
                loop.save(state_file)
            if callback is not None:
                callback(i + 1, loop)
    finally:
        bar.close()
    return _result(
        wheels,
        profiles,
        wears,
        lost_flags,
        plans,
        circ,
        int(max_order),
        n_rev,
        float(settling_s),
        start,
    )


def _save_history(  # noqa: PLR0917 - internal
    state: Path,
    fingerprint: str,
    plans: Sequence[IterationPlan],
    profiles: Sequence[FloatArray],
    wears: Sequence[FloatArray],
    lost: Sequence[bool],
) -> None:
    _save_npz(
        history_path(state),
        format=np.int64(HISTORY_FORMAT),
        fingerprint=np.array(fingerprint),
        plans=np.array([p.key() for p in plans]),
        profiles_m=np.stack(profiles),
        wear_m=np.stack(wears),
        contact_lost=np.array(lost, dtype=np.bool_),
    )


def _resume(  # noqa: PLR0917 - internal
    loop: PredictionLoop,
    state: Path,
    wheels: Sequence[str],
    fingerprint: str,
    plans: Sequence[IterationPlan],
    initial: FloatArray,
) -> tuple[int, list[FloatArray], list[FloatArray], list[bool]]:
    resumed = loop.load(state)
    if sorted(resumed) != sorted(wheels):
        raise InputError("state_file", f"{state} (wheels {resumed})", f"a state of {list(wheels)}")
    done = {loop.iteration(w) for w in wheels}
    if len(done) != 1:
        raise InputError(
            "state_file",
            f"{state} (iterations {sorted(done)})",
            "the same iteration for every wheel",
        )
    n_done = done.pop()
    hist = history_path(state)
    try:
        with np.load(hist, allow_pickle=False) as data:
            fmt = int(data["format"])
            fp = str(data["fingerprint"])
            keys = [str(k) for k in data["plans"]]
            profiles = np.asarray(data["profiles_m"], dtype=np.float64)
            wears = np.asarray(data["wear_m"], dtype=np.float64)
            lost = [bool(b) for b in data["contact_lost"]]
    except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise InputError("state_file", f"{hist}", f"the history of the state file ({exc})") from exc
    if fmt != HISTORY_FORMAT:
        raise InputError("state_file", f"{hist} (format {fmt})", f"format {HISTORY_FORMAT}")
    if fp != fingerprint:
        raise InputError(
            "state_file",
            str(state),
            "a state of the same model, initial OOR and loop settings (use a new "
            "output folder or drop --resume)",
        )
    if len(keys) < n_done:
        raise InputError(
            "state_file",
            f"{hist} ({len(keys)} iterations)",
            f"a history of at least the state's {n_done} iterations",
        )
    # the history is written before the state: it may hold one more (unsaved) iteration
    for i in range(min(n_done, len(plans))):
        if keys[i] != plans[i].key():
            raise InputError(
                "state_file",
                f"{state} (iteration {i + 1}: {keys[i]})",
                f"the same parameters as this run ({plans[i].key()})",
            )
    if not np.array_equal(profiles[0], initial):
        raise InputError("state_file", str(state), "a state started from the same initial OOR")
    for j, w in enumerate(wheels):
        if not np.array_equal(loop.profile(w), profiles[n_done][j]):
            raise InputError("state_file", str(state), "a state that matches its history file")
    return (n_done, list(profiles[: n_done + 1]), list(wears[:n_done]), lost[:n_done])


def _result(  # noqa: PLR0917 - internal
    wheels: tuple[str, ...],
    profiles: Sequence[FloatArray],
    wears: Sequence[FloatArray],
    lost: Sequence[bool],
    plans: Sequence[IterationPlan],
    circ: float,
    max_order: int,
    n_rev: int,
    settling: float,
    start: int,
) -> PredictResult:
    prof = np.stack(profiles)
    n_it = prof.shape[0] - 1
    n_grid = prof.shape[2]
    wear = np.stack(wears) if wears else np.zeros((0, len(wheels), n_grid))
    levels = np.stack([[order_levels_db(p, max_order) for p in row] for row in prof])
    ks = np.array([p.amplification for p in plans[:n_it]])
    return PredictResult(
        wheel_ids=wheels,
        iteration=_ro(np.arange(n_it + 1), np.int64),
        profiles_m=_ro(prof),
        wear_per_revolution_m=_ro(wear),
        order_level_db=_ro(levels),
        runout_m=_ro(np.ptp(prof, axis=2)),
        speed_mps=_ro([p.speed_mps for p in plans[:n_it]]),
        amplification=_ro(ks),
        track_kind=tuple(p.track.kind for p in plans[:n_it]),
        contact_lost=_ro(lost, np.bool_),
        distance_m=_ro(np.concatenate(([0.0], np.cumsum(ks * circ)))),
        circumference_m=circ,
        max_order=max_order,
        revolutions_per_iteration=n_rev,
        settling_s=settling,
        resumed_from=start,
    )


# --------------------------------------------------------------------------------------------
# configuration file
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PredictConfig:
    """A prediction scenario (:func:`load_predict_config`; config/predict_table3_1.yaml).

    Attributes:
        model_config: Dynamics parameter file.
        initial_oor_file: CSV of the initial OOR (None: round wheels).
        initial_oor_options: Keyword arguments of
        :func:`polywear_ros.physics.oor.profile.load_oor_csv`.
        initial_oor_scale: Factor on the initial OOR (seed 3.3.7: 0.01).
        iterations: Number of iterations.
        speed_mps: Speed, scalar or per iteration (m/s).
        amplification: k, scalar or per iteration.
        track: Track of every iteration (or per iteration).
        revolutions_per_iteration: Revolutions per iteration.
        max_order: Orders above are filtered.
        settling_s: Lead-in per iteration (s).
        wear: Wear settings.
        output_rate_hz: Output rate (Hz).
        dt_s: Integration step (s).
        source: Where the config came from.
    """

    model_config: str
    initial_oor_file: str | None = None
    initial_oor_options: Mapping[str, Any] = field(default_factory=dict)
    initial_oor_scale: float = 1.0
    iterations: int = 10
    speed_mps: float | tuple[float, ...] = 70.0 / 3.6
    amplification: float | tuple[float, ...] = 1e6
    track: TrackSpec | tuple[TrackSpec, ...] = TrackSpec()
    revolutions_per_iteration: int = 5
    max_order: int = 40
    settling_s: float = 0.3
    wear: WearSettings = WearSettings()
    output_rate_hz: float = 5000.0
    dt_s: float = 1e-4
    source: str = "<dict>"

    def initial_profile(self) -> FloatArray:
        """The initial OOR (m) on the 4096 grid."""
        if self.initial_oor_file is None:
            return np.zeros(GRID_SIZE)
        return self.initial_oor_scale * load_oor_csv(
            self.initial_oor_file, **dict(self.initial_oor_options)
        )


_CONFIG_KEYS = {
    "model_config",
    "initial_oor",
    "iterations",
    "speed_mps",
    "amplification",
    "track",
    "revolutions_per_iteration",
    "max_order",
    "settling_s",
    "wear",
    "output_rate_hz",
    "dt_s",
}


def load_predict_config(path: str | Path, base_dir: str | Path | None = None) -> PredictConfig:
    """Read a prediction scenario YAML (see config/predict_table3_1.yaml for the fields).

    Relative file names are taken relative to ``base_dir`` (default: the current directory,
    then the config file's parent's parent, i.e. the repository for config/ files).

    Args:
        path: The YAML file.
        base_dir: Folder for relative paths.

    Returns:
        The :class:`PredictConfig`.

    Raises:
        ConfigError: Unreadable file, unknown key or a bad value.
    """
    import yaml  # noqa: PLC0415

    source = str(path)
    try:
        doc = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError(source, "<file>", source, f"a readable file ({exc.strerror})") from exc
    except yaml.YAMLError as exc:
        raise ConfigError(source, "<file>", "unparsable YAML", f"valid YAML ({exc})") from exc
    if not isinstance(doc, Mapping):
        raise ConfigError(source, "<top level>", type(doc).__name__, "a mapping")
    doc = doc.get("predict", doc)
    unknown = sorted(set(doc) - _CONFIG_KEYS)
    if unknown:
        raise ConfigError(source, unknown[0], doc[unknown[0]], f"one of {sorted(_CONFIG_KEYS)}")

    def resolve(name: str) -> str:
        p = Path(name)
        if p.is_absolute():
            return str(p)
        bases = [Path(base_dir)] if base_dir else [Path.cwd(), Path(path).resolve().parent.parent]
        for base in bases:
            if (base / p).exists():
                return str(base / p)
        raise ConfigError(
            source,
            "file",
            name,
            "an existing file (relative to the working directory or the repository)",
        )

    try:
        if "model_config" not in doc:
            raise ConfigError(source, "model_config", None, "the dynamics parameter file")
        cfg = PredictConfig(model_config=resolve(str(doc["model_config"])), source=source)
        oor = doc.get("initial_oor")
        if oor is not None:
            if not isinstance(oor, Mapping) or "file" not in oor:
                raise ConfigError(source, "initial_oor", oor, "a mapping with 'file' and options")
            opts = {k: v for k, v in oor.items() if k not in ("file", "scale")}
            cfg = replace(
                cfg,
                initial_oor_file=resolve(str(oor["file"])),
                initial_oor_options=opts,
                initial_oor_scale=float(oor.get("scale", 1.0)),
            )
        ints = ("iterations", "revolutions_per_iteration", "max_order")
        simple: dict[str, Any] = {k: doc[k] for k in ints if k in doc}
        reals = ("settling_s", "output_rate_hz", "dt_s")
        floats: dict[str, Any] = {k: float(doc[k]) for k in reals if k in doc}
        lists: dict[str, Any] = {}
        for k in ("speed_mps", "amplification"):
            if k in doc:
                v = doc[k]
                lists[k] = tuple(float(x) for x in v) if isinstance(v, list) else float(v)
        cfg = replace(cfg, **simple, **floats, **lists)
        if "track" in doc:
            t = doc["track"]
            track: TrackSpec | tuple[TrackSpec, ...]
            if isinstance(t, list):
                track = tuple(_track_from_mapping(x, f"track[{i}]") for i, x in enumerate(t))
            elif isinstance(t, Mapping):
                track = _track_from_mapping(t, "track")
            else:
                raise ConfigError(source, "track", t, "a mapping or a list of mappings")
            cfg = replace(cfg, track=track)
        if "wear" in doc:
            w = doc["wear"]
            if not isinstance(w, Mapping):
                raise ConfigError(source, "wear", w, "a mapping of WearSettings fields")
            bad = sorted(set(w) - set(WearSettings.__dataclass_fields__))
            if bad:
                raise ConfigError(
                    source,
                    f"wear.{bad[0]}",
                    w[bad[0]],
                    f"one of {sorted(WearSettings.__dataclass_fields__)}",
                )
            cfg = replace(cfg, wear=WearSettings(**w))
    except ConfigError:
        raise
    except InputError as exc:
        raise ConfigError(source, exc.input_name, exc.value, exc.expected) from exc
    except (TypeError, ValueError) as exc:
        raise ConfigError(source, "<value>", str(exc), "values of the documented types") from exc
    return cfg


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
    )
