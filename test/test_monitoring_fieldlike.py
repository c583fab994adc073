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
    acquisition_chain,
    axle_radius_offsets,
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


SCENARIOS = (
    Scenario("low_speed", 40.0, (-0.040, -0.037, 0.010, 0.007), 0.02, ("2L", "2R"), 19,
             (15.0, 23.0), 2.5e-4, 101, 9.0),
    Scenario("mid", 90.0, (-0.011, -0.033, 0.004, -0.021), -0.02, ("3L", "3R"), 12,
             (9.0, 15.0), 1.8e-4, 202, 6.0),
    Scenario("fast", 140.0, (0.0, -0.026, -0.031, 0.009), 0.012, ("1L", "1R"), 21,
             (17.0, 25.0), 2.2e-4, 303, 4.0),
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
    )
    wheel_ids = tuple(model.wheel_ids)
    profiles = wheel_profiles(cfg, wheel_ids)
    offsets = axle_radius_offsets(cfg, wheel_ids)
    worn = rolling_profiles(profiles, offsets, R_NOMINAL_M)
    run = simulate_channels(cfg, model, worn, progress=False)
    assert not run.contact_lost, "contact lost in the generated run"
    data = acquisition_chain(run.data, cfg, np.random.default_rng([sc.seed, 1]))
    return Record(sc, cfg, run.channels, data, profiles, run.effective_radius_m())


def _feed(pipe: MonitorPipeline, rec: Record) -> None:
    """Blocks with the biased, noisy speed signal; the true distance is not given."""
    fs = rec.cfg.sample_rate_hz
    per = round(BLOCK_S * fs)
    v_true = rec.cfg.speed_mps
    rng = np.random.default_rng([rec.scenario.seed, 7])
    for k in range(rec.data.shape[1] // per):
        v_signal = v_true * (1.0 + rec.scenario.speed_bias) * (1.0 + SPEED_NOISE * rng.normal())
        pipe.process_block(rec.channels, rec.data[:, k * per : (k + 1) * per], fs, k * per / fs,
                           v_signal)  # fmt: skip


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
        assert upd.alert.level == _level(true_runout)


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
        truth = rec.effective_radius_m[int(wheel[:-1])]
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
