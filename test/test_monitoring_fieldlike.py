"""Acceptance of issue 11: monitoring without an exact radius or speed (field-like data).

The data come from the locomotive model (config/locomotive.yaml) through the demo generator's
acquisition chain (:mod:`polywear_ros.programs.studies.demo_data`), with conditions the monitor
is not told about:

- every axle's true rolling radius differs from the nominal 0.625 m that the monitor assumes,
  by -4 % .. +1 % (all four axles different; the generator's ``axle_radius_offsets``, so the
  wheelset really rolls at about V / (r0 (1 + offset)); the truth of the effective radius is the
  simulation's own distance / rolling angle);
- the speed the monitor gets is biased by -2 % .. +2 % and carries 0.2 % RMS noise (one value
  per 0.1 s block, as a TwistStamped or the block's own speed field would);
- the polygon, its orders, the speeds (40-140 km/h) and the seeds are this file's own; none
  of these scenarios was used to choose any setting of the search (those were chosen on other
  seeds, radii and speeds while writing polywear_ros/programs/monitoring/rotation.py).

The polygons are put where the vehicle lets them be seen: at 140 km/h the locomotive model's
axle-box FRF has antiresonances at orders 15-18 and 24 (|H| <= 3e4 m/s^2 per m, a seventh of its
neighbours), so an order-19 polygon there reads about 30 % low even with the exact angle (orders
17-18 stay under the noise); the fast scenario's polygon is of order 27. That limit is the
estimator's, not the rotation search's (noted on issue 12).

Criteria (those of the exact-angle acceptance, test_monitoring_acceptance.py): run-out within
15 %, the dominant order exact, the alert level right, no WARN/ERROR on a healthy wheel; and the
effective rolling radius within 0.05 % of the truth on every axle where it is reported, NaN
(never a guess) elsewhere. A search locked onto the sleeper-passing line or a wrong order would
miss the radius by several per cent and fail.

Run with ``-s`` to see the table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
from conftest import ROOT

from polywear_ros.physics.oor.profile import runout
from polywear_ros.programs.monitoring.alerts import AlertLevel
from polywear_ros.programs.monitoring.config import MonitorConfig
from polywear_ros.programs.monitoring.frf import FrfProvider, build_frf_provider
from polywear_ros.programs.monitoring.pipeline import MonitorPipeline, WheelUpdate
from polywear_ros.programs.studies.demo_data import (
    DemoBagConfig,
    SimulatedRun,
    acquisition_chain,
    axle_radius_offsets,
    encoder_samples,
    rolling_profiles,
    simulate_channels,
    wheel_profiles,
)

FloatArray = npt.NDArray[np.float64]

MODEL = ROOT / "config" / "locomotive.yaml"
R_NOMINAL_M = 0.625
BLOCK_S = 0.1
RUNOUT_TOL = 0.15
RADIUS_TOL = 5e-4
LIMIT_M = 0.2e-3
SPEED_NOISE = 0.002


@dataclass(frozen=True)
class Scenario:
    """A vehicle the monitor knows only by its nominal radius and a biased speed signal."""

    name: str
    speed_kmh: float
    radius_offsets: tuple[float, float, float, float]  # relative, axles 1..4
    speed_bias: float  # relative error of the speed signal
    polygon_wheels: tuple[str, ...]
    dominant: int
    orders: tuple[float, float]
    runout_m: float
    seed: int
    duration_s: float
    profile_kmh: tuple[str, ...] = ()  # "t_s:v_kmh" points (empty: constant speed_kmh)


SCENARIOS = (
    Scenario("low_speed", 40.0, (-0.040, -0.037, 0.010, 0.007), 0.02, ("2L", "2R"), 19,
             (15.0, 23.0), 2.5e-4, 101, 9.0),
    Scenario("mid", 90.0, (-0.011, -0.033, 0.004, -0.021), -0.02, ("3L", "3R"), 12,
             (9.0, 15.0), 1.8e-4, 202, 6.0),
    Scenario("fast", 140.0, (0.0, -0.026, -0.031, 0.009), 0.012, ("1L", "1R"), 27,
             (23.0, 31.0), 2.2e-4, 303, 4.0),
    Scenario("low_order", 65.0, (-0.02, -0.018, 0.005, -0.001), -0.008, ("4L", "4R"), 9,
             (7.0, 11.0), 1.2e-4, 404, 6.0),
)  # fmt: skip


@dataclass(frozen=True)
class Record:
    scenario: Scenario
    cfg: DemoBagConfig
    channels: tuple[str, ...]
    data: npt.NDArray[np.float32]
    profiles: dict[str, FloatArray]  # the true OOR (mean-free)
    effective_radius_m: dict[int, float]  # true distance / angle per axle (the simulation's)
    run: SimulatedRun  # the true kinematics


def _generate(model: Any, sc: Scenario) -> Record:
    cfg = replace(
        DemoBagConfig(),
        duration_s=sc.duration_s,
        speed_kmh=sc.speed_kmh,
        model_config=str(MODEL),
        polygon_wheels=sc.polygon_wheels,
        polygon_dominant_order=sc.dominant,
        polygon_orders=sc.orders,
        polygon_runout_m=sc.runout_m,
        seed=sc.seed,
        track_seed=sc.seed + 1,
        axle_radius_offsets=sc.radius_offsets,
        speed_profile_kmh=sc.profile_kmh,
    )
    wheel_ids = tuple(model.wheel_ids)
    profiles = wheel_profiles(cfg, wheel_ids)
    offsets = axle_radius_offsets(cfg, wheel_ids)
    worn = rolling_profiles(profiles, offsets, R_NOMINAL_M)
    run = simulate_channels(cfg, model, worn, progress=False)
    assert not run.contact_lost, "contact lost in the generated run"
    data = acquisition_chain(run.data, cfg, np.random.default_rng([sc.seed, 1]))
    return Record(sc, cfg, run.channels, data, profiles, run.effective_radius_m(), run)


def _feed(pipe: MonitorPipeline, rec: Record, encoder_pulses: int = 0) -> list[WheelUpdate]:
    """Blocks with the biased, noisy speed signal (the true distance is not given).

    With ``encoder_pulses`` > 0, every axle's pulse-wheel encoder is read at 100 Hz
    (quantised to whole pulses) and fed before the block that follows its stamp.
    """
    fs = rec.cfg.sample_rate_hz
    per = round(BLOCK_S * fs)
    n_blocks = rec.data.shape[1] // per
    rng = np.random.default_rng([rec.scenario.seed, 7])
    reads: list[tuple[float, list[str], FloatArray]] = []
    if encoder_pulses:
        axles = sorted(rec.run.rolling_angle_rad)
        samples = [
            encoder_samples(
                rec.run.time_s,
                rec.run.rolling_angle_rad[a],
                encoder_pulses,
                100.0,
                n_blocks * per / fs,
            )
            for a in axles
        ]
        names = [f"axle{a}" for a in axles]
        position = np.stack([x[1] for x in samples], axis=1)
        reads = [(float(t), names, position[j]) for j, t in enumerate(samples[0][0])]
    updates: list[WheelUpdate] = []
    j = 0
    for k in range(n_blocks):
        t0 = k * per / fs
        while j < len(reads) and reads[j][0] <= t0 + per / fs:
            pipe.process_encoder(reads[j][1], reads[j][0], reads[j][2])
            j += 1
        x = rec.cfg.distance_at
        v_true = (x(t0 + per / fs) - x(t0)) / (per / fs)  # the block's mean speed
        v_signal = v_true * (1.0 + rec.scenario.speed_bias) * (1.0 + SPEED_NOISE * rng.normal())
        res = pipe.process_block(rec.channels, rec.data[:, k * per : (k + 1) * per], fs, t0,
                                 v_signal)  # fmt: skip
        updates.extend(res.updates)
    return updates


def _true_radius(rec: Record, axle: int, start_s: float, end_s: float) -> float:
    """The simulation's distance / angle of an axle over a window."""
    run = rec.run
    d = np.interp([start_s, end_s], run.time_s, run.distance_m)
    a = np.interp([start_s, end_s], run.time_s, run.rolling_angle_rad[axle])
    return float((d[1] - d[0]) / (a[1] - a[0]))


@pytest.fixture(scope="module")
def provider() -> FrfProvider:
    return build_frf_provider(MonitorConfig(), ROOT)


@pytest.fixture(scope="module")
def results(provider: FrfProvider) -> dict[str, tuple[Record, dict[str, WheelUpdate]]]:
    from polywear_ros.physics.dynamics import load_model

    model = load_model(MODEL)
    out = {}
    for sc in SCENARIOS:
        rec = _generate(model, sc)
        pipe = MonitorPipeline(MonitorConfig(), frf_provider=provider)
        _feed(pipe, rec)
        out[sc.name] = (rec, dict(pipe.latest))
    return out


def _level(runout_m: float) -> int:
    return 2 if runout_m >= LIMIT_M else (1 if runout_m >= 0.8 * LIMIT_M else 0)


@pytest.mark.parametrize("name", [s.name for s in SCENARIOS])
def test_polygon_found_without_exact_radius_or_speed(
    name: str, results: dict[str, tuple[Record, dict[str, WheelUpdate]]]
) -> None:
    rec, latest = results[name]
    sc = rec.scenario
    for wheel in sc.polygon_wheels:
        upd = latest[wheel]
        true_runout = runout(rec.profiles[wheel])
        err = upd.runout_m / true_runout - 1.0
        print(
            f"\n[{name}] {wheel}: run-out {upd.runout_m * 1e3:.3f} mm (true "
            f"{true_runout * 1e3:.3f}, {err * 100:+.1f} %), dominant {upd.dominant_order} "
            f"(true {sc.dominant}), level {AlertLevel(upd.alert.level).name}, rotation "
            f"{upd.rotation.source if upd.rotation else '-'}"
        )
        assert upd.rotation is not None
        assert upd.rotation.source == "search"
        assert abs(err) <= RUNOUT_TOL
        assert upd.dominant_order == sc.dominant
        # the default alert policy (upper_warn, D45): never below the true run-out's level;
        # one level higher only as WARN, when the interval's upper bound reaches the WARN line
        truth = _level(true_runout)
        assert upd.alert.level >= truth
        if upd.alert.level > truth:
            assert (truth, upd.alert.level) == (0, 1)
            assert upd.alert.runout_upper_m >= 0.8 * LIMIT_M


@pytest.mark.parametrize("name", [s.name for s in SCENARIOS])
def test_no_false_alarm_on_healthy_wheels(
    name: str, results: dict[str, tuple[Record, dict[str, WheelUpdate]]]
) -> None:
    rec, latest = results[name]
    healthy = [w for w in latest if w not in rec.scenario.polygon_wheels]
    assert len(healthy) == 6
    worst = max(latest[w].runout_m for w in healthy)
    print(f"\n[{name}] healthy wheels: largest run-out {worst * 1e3:.4f} mm")
    for w in healthy:
        assert latest[w].alert.level == int(AlertLevel.OK), (w, latest[w].alert.reason)


@pytest.mark.parametrize("name", [s.name for s in SCENARIOS])
def test_effective_radius_within_half_a_per_mille_or_unknown(
    name: str, results: dict[str, tuple[Record, dict[str, WheelUpdate]]]
) -> None:
    rec, latest = results[name]
    sc = rec.scenario
    reported = 0
    for wheel, upd in sorted(latest.items()):
        rot = upd.rotation
        assert rot is not None
        truth = _true_radius(rec, int(wheel[:-1]), rot.window_start_s, rot.window_end_s)
        if math.isnan(rot.effective_radius_m):
            assert rot.source == "prior"
            assert rot.reason
            print(f"\n[{name}] {wheel}: effective radius unknown ({rot.reason})")
            continue
        reported += 1
        err = rot.effective_radius_m / truth - 1.0
        print(
            f"\n[{name}] {wheel}: effective radius {rot.effective_radius_m * 1e3:.2f} mm +- "
            f"{rot.effective_radius_std_m * 1e3:.3f} (true {truth * 1e3:.2f}, {err * 100:+.4f} "
            f"%), distance from {rot.distance_source}, speed {rot.speed_mps * 3.6:.2f} km/h "
            f"(true {sc.speed_kmh:g})"
        )
        assert abs(err) <= RADIUS_TOL
        assert rot.distance_source == "sleeper passing"
        # the reported uncertainty is honest: the error is within 4 sigma
        assert abs(err) <= 4.0 * rot.effective_radius_std_m / truth
        # the window's speed is the true one, not the biased signal
        assert rot.speed_mps == pytest.approx(sc.speed_kmh / 3.6, rel=1e-3)
    # the healthy wheels' small OOR (20 um) is enough for every axle here
    assert reported == 8


# --- varying speed: a traction ramp and a brake application, with a biased speed signal --------

RAMPS = (
    Scenario("traction_ramp", 40.0, (-0.035, -0.033, 0.002, 0.008), 0.015, ("2L", "2R"), 18,
             (14.0, 22.0), 2.4e-4, 505, 68.0, ("0:40", "7:40", "67:100", "68:100")),
    Scenario("braking", 100.0, (-0.006, -0.009, -0.028, -0.026), -0.017, ("3L", "3R"), 13,
             (9.0, 17.0), 1.7e-4, 606, 36.0, ("0:100", "6:100", "34:30", "36:30")),
)  # fmt: skip


@pytest.fixture(scope="module")
def ramp_results(provider: FrfProvider) -> dict[str, tuple[Record, list[WheelUpdate]]]:
    from polywear_ros.physics.dynamics import load_model

    model = load_model(MODEL)
    out = {}
    for sc in RAMPS:
        rec = _generate(model, sc)
        pipe = MonitorPipeline(MonitorConfig(), frf_provider=provider)
        out[sc.name] = (rec, _feed(pipe, rec))
    return out


@pytest.mark.parametrize("name", [s.name for s in RAMPS])
def test_speed_ramps_every_window(
    name: str, ramp_results: dict[str, tuple[Record, list[WheelUpdate]]]
) -> None:
    """Every estimate while the speed changes meets the criteria; the alert carries the range."""
    rec, updates = ramp_results[name]
    sc = rec.scenario
    assert len(updates) > 50
    worst_runout = worst_radius = worst_sigma = 0.0
    widest = 0.0
    for upd in updates:
        rot = upd.rotation
        assert rot is not None
        if upd.wheel_id in sc.polygon_wheels:
            true_runout = runout(rec.profiles[upd.wheel_id])
            err = upd.runout_m / true_runout - 1.0
            worst_runout = max(worst_runout, abs(err))
            assert abs(err) <= RUNOUT_TOL, (upd.time_s, err)
            assert upd.dominant_order == sc.dominant, upd.time_s
            assert upd.alert.level == _level(true_runout), upd.time_s
        else:
            assert upd.alert.level == int(AlertLevel.OK), (upd.wheel_id, upd.alert.reason)
        # the window's speed range: the true speeds at its ends (monotonic ramps), not the
        # biased signal's
        ends = sorted((rec.cfg.speed_at(rot.window_start_s), rec.cfg.speed_at(rot.window_end_s)))
        # (1 %: the speed signal's quadratic fit rounds a window's kink off)
        assert upd.alert.speed_min_mps == pytest.approx(ends[0], rel=1e-2)
        assert upd.alert.speed_max_mps == pytest.approx(ends[1], rel=1e-2)
        widest = max(widest, upd.speed_max_mps / upd.speed_min_mps - 1.0)
        if not math.isnan(rot.effective_radius_m):
            truth = _true_radius(rec, int(upd.wheel_id[:-1]), rot.window_start_s, rot.window_end_s)
            rel = rot.effective_radius_m / truth - 1.0
            sigma = rot.effective_radius_std_m / truth
            worst_radius = max(worst_radius, abs(rel))
            worst_sigma = max(worst_sigma, sigma)
            # while the speed changes the distance is the calibrated speed signal's integral,
            # as noisy as its mean over the window (0.2 % / sqrt(25) here): the radius is then
            # within 4 reported sigma; in the steady windows within 0.05 %
            if rot.distance_source == "sleeper passing":
                assert abs(rel) <= RADIUS_TOL, (upd.wheel_id, upd.time_s, rel)
            else:
                assert rot.distance_source == "sleeper passing (calibrated before)"
                assert abs(rel) <= 4.0 * sigma, (upd.wheel_id, upd.time_s, rel, sigma)
                assert sigma < 4e-3  # the group-delay bound dominates: 50 ms x |dV/dt| / V
    print(
        f"\n[{name}] {len(updates)} estimates, worst run-out error {worst_runout * 100:.1f} %, "
        f"worst effective-radius error {worst_radius * 100:.4f} % (largest 1-sigma "
        f"{worst_sigma * 100:.4f} %), widest speed range in a "
        f"window {widest * 100:.1f} %"
    )
    assert widest > 0.03  # the windows really saw the speed change


# --- an axle encoder (100 pulses per revolution) ------------------------------------------------


def test_encoder_gives_the_same_alerts_and_radius_as_the_search(
    results: dict[str, tuple[Record, dict[str, WheelUpdate]]], provider: FrfProvider
) -> None:
    rec, searched = results["mid"]
    pipe = MonitorPipeline(MonitorConfig(), frf_provider=provider)
    _feed(pipe, rec, encoder_pulses=100)
    for wheel, upd in sorted(pipe.latest.items()):
        ref = searched[wheel]
        rot = upd.rotation
        assert rot is not None
        assert rot.source == "encoder"
        assert upd.alert.level == ref.alert.level
        if wheel in rec.scenario.polygon_wheels:  # a healthy wheel's dominant order is noise
            assert upd.dominant_order == ref.dominant_order
            true_runout = runout(rec.profiles[wheel])
            assert abs(upd.runout_m / true_runout - 1.0) <= RUNOUT_TOL
        truth = _true_radius(rec, int(wheel[:-1]), rot.window_start_s, rot.window_end_s)
        err = rot.effective_radius_m / truth - 1.0
        agree = rot.effective_radius_m / ref.rotation.effective_radius_m - 1.0  # type: ignore[union-attr]
        print(
            f"\n[encoder] {wheel}: run-out {upd.runout_m * 1e3:.3f} mm (search "
            f"{ref.runout_m * 1e3:.3f}), radius {rot.effective_radius_m * 1e3:.3f} mm "
            f"({err * 100:+.4f} %, search {agree * 100:+.4f} % apart)"
        )
        assert abs(err) <= RADIUS_TOL
        assert abs(agree) <= RADIUS_TOL
