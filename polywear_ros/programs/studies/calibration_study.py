"""Acceptance study of the FRF calibration (issue 12 item 2, D40): random perturbed vehicles.

Each scenario's generating model is config/locomotive.yaml with the track's vertical stiffness
and damping and the primary suspension's vertical stiffness and damping each scaled by a factor
drawn uniformly in 0.7..1.3; the rails carry ISO 3095 + U(0, 10) dB roughness; the speed is
U(50, 120) km/h; both wheels of one random axle have a polygon (dominant order U{8..30}, orders
dominant-3..dominant+3, run-out U(0.1, 0.4) mm), the other wheels are healthy (20 um). The
monitor knows only the nominal model. It runs once with the nominal model and once with the
model :func:`~polywear_ros.programs.monitoring.calibrate.calibrate_frf` identified from the same
recording (rail roughness level unknown to it), and both are scored against the truth.
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from polywear_ros.physics.oor.profile import runout
from polywear_ros.physics.oor.spectrum import order_levels_db

__all__ = [
    "CalibrationScenario",
    "ScenarioOutcome",
    "Score",
    "draw_scenarios",
    "format_outcomes",
    "perturbed_model_document",
    "run_scenario",
]

R_NOMINAL_M = 0.625
BLOCK_S = 0.1
REVOLUTIONS = 34  # 16 per window + the rotation search's 12 prior turns + margin


@dataclass(frozen=True)
class CalibrationScenario:
    """One generated vehicle (module docstring); factors are relative to the nominal model."""

    name: str
    track_kz_factor: float
    track_cz_factor: float
    primary_kz_factor: float
    primary_cz_factor: float
    roughness_offset_db: float
    speed_kmh: float
    polygon_axle: int
    dominant_order: int
    runout_m: float
    seed: int

    @property
    def duration_s(self) -> float:
        """Enough data for the window and the rotation search, s."""
        rev_hz = self.speed_kmh / 3.6 / (2.0 * math.pi * R_NOMINAL_M)
        return math.ceil(10.0 * REVOLUTIONS / rev_hz) / 10.0


def draw_scenarios(n: int, seed: int, prefix: str = "s") -> tuple[CalibrationScenario, ...]:
    """``n`` scenarios drawn from one seed (module docstring for the ranges)."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        f = rng.uniform(0.7, 1.3, 4)
        out.append(
            CalibrationScenario(
                name=f"{prefix}{i:02d}",
                track_kz_factor=float(f[0]),
                track_cz_factor=float(f[1]),
                primary_kz_factor=float(f[2]),
                primary_cz_factor=float(f[3]),
                roughness_offset_db=float(rng.uniform(0.0, 10.0)),
                speed_kmh=float(rng.uniform(50.0, 120.0)),
                polygon_axle=int(rng.integers(1, 5)),
                dominant_order=int(rng.integers(8, 31)),
                runout_m=float(rng.uniform(1.0e-4, 4.0e-4)),
                seed=int(rng.integers(1, 2**31 - 1)),
            )
        )
    return tuple(out)


def perturbed_model_document(base: Mapping[str, Any], sc: CalibrationScenario) -> dict[str, Any]:
    """The nominal model file's content with the scenario's factors applied."""
    doc = copy.deepcopy(dict(base))
    dyn = next(iter(doc.values()))["ros__parameters"]["dynamics"]
    dyn["track"]["kz_npm"] = float(dyn["track"]["kz_npm"]) * sc.track_kz_factor
    dyn["track"]["cz_nspm"] = float(dyn["track"]["cz_nspm"]) * sc.track_cz_factor
    dyn["primary"]["kz_npm"] = float(dyn["primary"]["kz_npm"]) * sc.primary_kz_factor
    dyn["primary"]["cz_nspm"] = float(dyn["primary"]["cz_nspm"]) * sc.primary_cz_factor
    return doc


@dataclass(frozen=True)
class Score:
    """Errors of one monitor run against the truth.

    Attributes:
        runout_error: Largest |estimate / truth - 1| over the polygon wheels.
        level_error_db: Largest |level - true level| over the orders resolved at >= 10 dB SNR
            on the polygon wheels, dB.
        dominant_exact: The dominant order of every polygon wheel is the true one.
        healthy_alarm: A healthy wheel raised WARN or ERROR.
        intervals: Per polygon wheel (run-out lower bound, upper bound, true run-out), m
            (the pipeline's intervals, D44; empty when it gave none).
    """

    runout_error: float
    level_error_db: float
    dominant_exact: bool
    healthy_alarm: bool
    intervals: tuple[tuple[float, float, float], ...] = ()

    @property
    def covered(self) -> bool:
        """Every polygon wheel's true run-out lies in its interval."""
        return bool(self.intervals) and all(lo <= t <= hi for lo, hi, t in self.intervals)

    @property
    def relative_widths(self) -> tuple[float, ...]:
        """(upper - lower) / true run-out of each polygon wheel."""
        return tuple((hi - lo) / t for lo, hi, t in self.intervals)


@dataclass(frozen=True)
class ScenarioOutcome:
    """A scenario's scores without and with calibration, and the identification's errors.

    Attributes:
        scenario: The scenario.
        nominal: Score with the nominal model.
        calibrated: Score with the calibrated model.
        exact: Score with the generating model itself (the estimator's own floor: noise and
            roughness, no model error).
        kz_error: Identified track stiffness / generator's - 1.
        kz_sigma: Its reported 1-sigma, relative.
        cz_error: Identified track damping / generator's - 1.
        offset_error_db: Identified roughness offset - true offset, dB.
        calibration_s: Wall time of the calibration, s.
    """

    scenario: CalibrationScenario
    nominal: Score
    calibrated: Score
    exact: Score
    kz_error: float
    kz_sigma: float
    cz_error: float
    offset_error_db: float
    calibration_s: float


def _score(
    latest: Mapping[str, Any], profiles: Mapping[str, Any], polygon: tuple[str, ...]
) -> Score:
    from polywear_ros.programs.monitoring.alerts import AlertLevel  # noqa: PLC0415

    run_err = lvl_err = 0.0
    dominant = True
    alarm = False
    intervals = []
    for wheel, upd in latest.items():
        if wheel not in polygon:
            alarm |= upd.alert.level != int(AlertLevel.OK)
            continue
        truth = profiles[wheel]
        run_err = max(run_err, abs(upd.runout_m / runout(truth) - 1.0))
        if upd.interval is not None:
            iv = upd.interval
            intervals.append((iv.runout_lower_m, iv.runout_upper_m, float(runout(truth))))
        est = upd.estimate
        true_db = order_levels_db(truth, est.orders.size)
        ok = np.isfinite(est.order_level_db) & (est.snr_db >= 10.0)
        if np.any(ok):
            lvl_err = max(lvl_err, float(np.max(np.abs(est.order_level_db - true_db)[ok])))
        true_dominant = int(np.argmax(np.abs(np.fft.rfft(truth))[1 : est.orders.size + 1])) + 1
        dominant &= upd.dominant_order == true_dominant
    return Score(run_err, lvl_err, dominant, alarm, tuple(intervals))


def _monitor(model_path: Path, channels: Any, data: Any, fs: float, speed: float) -> dict[str, Any]:
    from polywear_ros.programs.monitoring.config import MonitorConfig  # noqa: PLC0415
    from polywear_ros.programs.monitoring.pipeline import MonitorPipeline  # noqa: PLC0415

    pipe = MonitorPipeline(MonitorConfig(model_config=str(model_path), online_calibration=False))
    per = round(BLOCK_S * fs)
    try:
        for k in range(data.shape[1] // per):
            pipe.process_block(channels, data[:, k * per : (k + 1) * per], fs, k * BLOCK_S, speed)
        return dict(pipe.latest)
    finally:
        pipe.close()


def run_scenario(
    sc: CalibrationScenario, *, model_path: str | Path, workdir: str | Path
) -> ScenarioOutcome:
    """Generate, calibrate, run the monitor twice and score (module docstring).

    Args:
        sc: The scenario.
        model_path: The nominal model file (the monitor's).
        workdir: Folder for the perturbed and calibrated model files.

    Returns:
        The outcome.
    """
    from polywear_ros.physics.dynamics import load_model  # noqa: PLC0415 - numba
    from polywear_ros.physics.excitation.roughness import iso3095_spectrum  # noqa: PLC0415
    from polywear_ros.programs.monitoring.calibrate import (  # noqa: PLC0415
        calibrate_frf,
        write_calibrated_model,
    )
    from polywear_ros.programs.monitoring.channels import default_wheel_of_channel  # noqa: PLC0415
    from polywear_ros.programs.studies.demo_data import (  # noqa: PLC0415
        DemoBagConfig,
        acquisition_chain,
        simulate_channels,
        wheel_profiles,
    )

    work = Path(workdir)
    work.mkdir(parents=True, exist_ok=True)
    base = yaml.safe_load(Path(model_path).read_text(encoding="utf-8"))
    gen_path = work / f"{sc.name}_generator.yaml"
    gen_path.write_text(yaml.safe_dump(perturbed_model_document(base, sc)), encoding="utf-8")
    gen_model = load_model(gen_path)
    polygon = (f"{sc.polygon_axle}L", f"{sc.polygon_axle}R")
    cfg = replace(
        DemoBagConfig(),
        model_config=str(gen_path),
        duration_s=sc.duration_s,
        speed_kmh=sc.speed_kmh,
        polygon_wheels=polygon,
        polygon_dominant_order=sc.dominant_order,
        polygon_orders=(float(max(2, sc.dominant_order - 3)), float(sc.dominant_order + 3)),
        polygon_runout_m=sc.runout_m,
        seed=sc.seed,
        track_seed=sc.seed + 1,
        rail_roughness="iso3095",
        rail_roughness_offset_db=sc.roughness_offset_db,
    )
    profiles = wheel_profiles(cfg, tuple(gen_model.wheel_ids))
    run = simulate_channels(cfg, gen_model, profiles, progress=False)
    data = acquisition_chain(run.data, cfg, np.random.default_rng([sc.seed, 1])).astype(np.float64)
    rows = [(i, w) for i, c in enumerate(run.channels) if (w := default_wheel_of_channel(c))]
    box = data[[i for i, _ in rows]]
    nominal = load_model(model_path)
    t0 = time.perf_counter()
    result = calibrate_frf(
        box, cfg.sample_rate_hz, cfg.speed_mps, [w for _, w in rows], nominal,
        spectrum=iso3095_spectrum(0.0),
    )  # fmt: skip
    seconds = time.perf_counter() - t0
    cal_path = write_calibrated_model(work / f"{sc.name}_calibrated.yaml", base, result)
    gen_items = gen_model.rebuild_items()
    kz = result.parameters[0]
    out_nominal = _monitor(Path(model_path), run.channels, data, cfg.sample_rate_hz, cfg.speed_mps)
    out_cal = _monitor(cal_path, run.channels, data, cfg.sample_rate_hz, cfg.speed_mps)
    out_exact = _monitor(gen_path, run.channels, data, cfg.sample_rate_hz, cfg.speed_mps)
    return ScenarioOutcome(
        scenario=sc,
        nominal=_score(out_nominal, profiles, polygon),
        calibrated=_score(out_cal, profiles, polygon),
        exact=_score(out_exact, profiles, polygon),
        kz_error=result.value("track.kz_npm") / float(gen_items["track.kz_npm"]) - 1.0,
        kz_sigma=kz.std / kz.value,
        cz_error=result.value("track.cz_nspm") / float(gen_items["track.cz_nspm"]) - 1.0,
        offset_error_db=result.roughness_offset.value - sc.roughness_offset_db,
        calibration_s=seconds,
    )


def format_outcomes(outcomes: tuple[ScenarioOutcome, ...] | list[ScenarioOutcome]) -> str:
    """A table: scenario, truth, errors without / with calibration."""
    head = (
        f"{'name':5s} {'km/h':>5s} {'kz':>5s} {'cz':>5s} {'pk':>5s} {'pc':>5s} {'dB':>4s} "
        f"{'ord':>3s} {'mm':>5s} | {'run-out %':>17s} {'level dB':>14s} {'dom':>5s} "
        f"{'alarm':>7s} | {'kz %':>6s} {'1s %':>5s} {'cz %':>6s} {'dB err':>6s} {'cal s':>5s}"
    )
    lines = [head, "-" * len(head)]
    for o in outcomes:
        s, n, c, e = o.scenario, o.nominal, o.calibrated, o.exact
        lines.append(
            f"{s.name:5s} {s.speed_kmh:5.0f} {s.track_kz_factor:5.2f} {s.track_cz_factor:5.2f} "
            f"{s.primary_kz_factor:5.2f} {s.primary_cz_factor:5.2f} {s.roughness_offset_db:4.1f} "
            f"{s.dominant_order:3d} {s.runout_m * 1e3:5.2f} | {n.runout_error * 100:5.1f}/"
            f"{c.runout_error * 100:5.1f}/{e.runout_error * 100:5.1f} {n.level_error_db:4.1f}/"
            f"{c.level_error_db:4.1f}/{e.level_error_db:4.1f} "
            f"{'y' if n.dominant_exact else 'n'}/{'y' if c.dominant_exact else 'n'}   "
            f"{'y' if n.healthy_alarm else 'n'}/{'y' if c.healthy_alarm else 'n'}   | "
            f"{o.kz_error * 100:+6.1f} {o.kz_sigma * 100:5.1f} {o.cz_error * 100:+6.1f} "
            f"{o.offset_error_db:+6.2f} {o.calibration_s:5.1f}"
        )
    lines.append(
        "(run-out, level: nominal/calibrated/generating model; dominant exact, healthy alarm: "
        "nominal/calibrated; kz, cz: identified vs generator, 1s: reported 1-sigma)"
    )
    if any(o.calibrated.intervals or o.nominal.intervals for o in outcomes):
        lines.append(
            "run-out intervals (lower..upper / true, mm; + covered), nominal | calibrated:"
        )
        for o in outcomes:

            def cell(sc: Score) -> str:
                return " ".join(
                    f"{lo * 1e3:.3f}..{hi * 1e3:.3f}/{t * 1e3:.3f}{'+' if lo <= t <= hi else '-'}"
                    for lo, hi, t in sc.intervals
                )

            lines.append(f"{o.scenario.name:5s} {cell(o.nominal)} | {cell(o.calibrated)}")
    return "\n".join(lines)
