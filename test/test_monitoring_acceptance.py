"""Acceptance of the condition monitoring (issue 6), offline: the pipeline on model-generated data.

The data come from the demo bag's generator (:mod:`polywear_ros.programs.studies.demo_data`: the
locomotive model
of config/locomotive.yaml over a random vertical FRA 5 track, sensor noise 0.05 m/s^2 RMS,
causal 2 kHz anti-alias low-pass, 5 kHz, float32) with other seeds and another OOR than the
demo bag:

- case ``poly12``: a 12th-order polygon, orders 8-16, 0.15 mm run-out on 3L/3R (seed 11, track
  seed 3);
- case ``poly21``: a 21st-order polygon, orders 17-25, 0.22 mm run-out on 1L/1R (seed 29, track
  seed 5).

Both at 50, 70 and 120 km/h, 8 s records. The blocks (0.1 s, as the demo bag's) go through
:class:`~polywear_ros.programs.monitoring.pipeline.MonitorPipeline` with the monitor's defaults
(model
FRF of config/locomotive.yaml, coupled over the vehicle, 16-revolution windows); the last
estimate of every wheel is compared with the OOR put into the generator.

Noise floor (the acceptance's "10 dB above the noise floor"): the estimator's own noise
estimate per order, i.e. the level of the noise of the synchronous mean,
``noise_level_db = level_db - 10 log10(1 + SNR)`` (:class:`~.estimate.OorEstimate`
``noise_level_db``). An order counts when its TRUE level (from the generator's profile) is at
least 10 dB above it.

Run with ``-s`` to see the tables (per-order errors, the 20 %-off model errors, the healthy
maxima, the alert latencies).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import pytest
import yaml
from conftest import ROOT

from polywear_ros.physics.oor.profile import runout
from polywear_ros.physics.oor.spectrum import order_levels_db
from polywear_ros.programs.monitoring.config import MonitorConfig
from polywear_ros.programs.monitoring.frf import FrfProvider, build_frf_provider
from polywear_ros.programs.monitoring.pipeline import BlockResult, MonitorPipeline, WheelUpdate
from polywear_ros.programs.studies.demo_data import (
    DemoBagConfig,
    acquisition_chain,
    simulate_channels,
    wheel_profiles,
)

FloatArray = npt.NDArray[np.float64]

MODEL = ROOT / "config" / "locomotive.yaml"
SPEEDS_KMH = (50.0, 70.0, 120.0)
DURATION_S = 8.0
BLOCK_S = 0.1
LEVEL_TOL_DB = 2.0
RUNOUT_TOL = 0.15
MARGIN_DB = 10.0
LIMIT_M = 0.2e-3  # depot limit, the monitor's default


@dataclass(frozen=True)
class Case:
    """A polygon put into the generator."""

    wheels: tuple[str, ...]
    dominant: int
    orders: tuple[float, float]
    runout_m: float
    seed: int
    track_seed: int


CASES = {
    "poly12": Case(("3L", "3R"), 12, (8.0, 16.0), 1.5e-4, 11, 3),
    "poly21": Case(("1L", "1R"), 21, (17.0, 25.0), 2.2e-4, 29, 5),
}


@dataclass(frozen=True)
class Record:
    """Generated data of one run: channels, samples (float32 as in a bag) and the true OOR."""

    cfg: DemoBagConfig
    channels: tuple[str, ...]
    data: npt.NDArray[np.float32]
    profiles: dict[str, FloatArray]


def _generate(model: Any, cfg: DemoBagConfig) -> Record:
    profiles = wheel_profiles(cfg, tuple(model.wheel_ids))
    run = simulate_channels(cfg, model, profiles, progress=False)
    assert not run.contact_lost, "contact lost in the generated run"
    data = acquisition_chain(run.data, cfg, np.random.default_rng([cfg.seed, 1]))
    return Record(cfg, run.channels, data, profiles)


def _config(case: Case, speed_kmh: float, **extra: Any) -> DemoBagConfig:
    return replace(
        DemoBagConfig(),
        duration_s=DURATION_S,
        speed_kmh=speed_kmh,
        model_config=str(MODEL),
        polygon_wheels=case.wheels,
        polygon_dominant_order=case.dominant,
        polygon_orders=case.orders,
        polygon_runout_m=case.runout_m,
        seed=case.seed,
        track_seed=case.track_seed,
        **extra,
    )


def feed(
    pipe: MonitorPipeline,
    rec: Record,
    t0_s: float = 0.0,
    on_block: Callable[[float, BlockResult], None] | None = None,
) -> None:
    """Feed a record block by block (bag time = ``t0_s`` + sample time; update at block end).

    Args:
        pipe: The pipeline.
        rec: The record.
        t0_s: Bag time of the first sample, s.
        on_block: Called with the block's end time and its result.
    """
    fs = rec.cfg.sample_rate_hz
    per = round(BLOCK_S * fs)
    v = rec.cfg.speed_mps
    for k in range(rec.data.shape[1] // per):
        t = t0_s + k * per / fs
        res = pipe.process_block(
            rec.channels, rec.data[:, k * per : (k + 1) * per], fs, t, v, v * (t - t0_s)
        )
        if on_block is not None:
            on_block(t + per / fs, res)


@pytest.fixture(scope="module")
def model() -> Any:
    from polywear_ros.physics.dynamics import load_model

    return load_model(MODEL)


@pytest.fixture(scope="module")
def provider() -> FrfProvider:
    """The monitor's default FRF provider (locomotive model), shared: its cache is per bin."""
    return build_frf_provider(MonitorConfig(), ROOT)


@pytest.fixture(scope="module")
def records(model: Any) -> dict[tuple[str, float], Record]:
    return {
        (name, v): _generate(model, _config(case, v))
        for name, case in CASES.items()
        for v in SPEEDS_KMH
    }


def _last_updates(rec: Record, provider: FrfProvider) -> dict[str, WheelUpdate]:
    pipe = MonitorPipeline(MonitorConfig(), frf_provider=provider)
    feed(pipe, rec)
    return dict(pipe.latest)


@dataclass(frozen=True)
class Errors:
    """Estimate against truth for one wheel."""

    orders: npt.NDArray[np.int64]  # orders counted (true level >= noise floor + 10 dB)
    level_error_db: FloatArray
    runout_error: float  # relative
    dominant: int
    true_dominant: int


def compare(upd: WheelUpdate, truth_m: FloatArray) -> Errors:
    """Levels, run-out and dominant order of an update against the true profile."""
    est = upd.estimate
    assert est is not None
    m = est.orders.size
    true_db = order_levels_db(truth_m, m)
    counted = np.isfinite(est.noise_level_db) & (true_db >= est.noise_level_db + MARGIN_DB)
    err = (est.order_level_db - true_db)[counted]
    true_dom = int(np.argmax(true_db)) + 1
    return Errors(
        est.orders[counted], err, est.runout_m / runout(truth_m) - 1.0, est.dominant_order, true_dom
    )


def _fmt(e: Errors) -> str:
    worst = float(np.max(np.abs(e.level_error_db))) if e.orders.size else 0.0
    per = " ".join(f"{o}:{d:+.1f}" for o, d in zip(e.orders, e.level_error_db, strict=True))
    return (
        f"run-out {e.runout_error * 100:+6.1f} %, dominant {e.dominant} (true "
        f"{e.true_dominant}), {e.orders.size} orders counted, worst {worst:.2f} dB [{per}]"
    )


@pytest.mark.parametrize("speed_kmh", SPEEDS_KMH)
@pytest.mark.parametrize("case_name", sorted(CASES))
def test_polygon_levels_runout_dominant(
    case_name: str,
    speed_kmh: float,
    records: dict[tuple[str, float], Record],
    provider: FrfProvider,
) -> None:
    case = CASES[case_name]
    rec = records[(case_name, speed_kmh)]
    latest = _last_updates(rec, provider)
    for wheel in case.wheels:
        e = compare(latest[wheel], rec.profiles[wheel])
        print(f"\n[levels] {case_name} {speed_kmh:g} km/h {wheel}: {_fmt(e)}")
        assert e.orders.size >= 3, "too few orders above the noise floor to test"
        assert np.all(np.abs(e.level_error_db) <= LEVEL_TOL_DB), _fmt(e)
        assert abs(e.runout_error) <= RUNOUT_TOL, _fmt(e)
        assert e.dominant == e.true_dominant == case.dominant, _fmt(e)


def test_healthy_wheel_levels_within_2_db(
    records: dict[tuple[str, float], Record], provider: FrfProvider
) -> None:
    worst: list[tuple[float, str]] = []
    for (name, v), rec in sorted(records.items()):
        latest = _last_updates(rec, provider)
        for wheel, upd in sorted(latest.items()):
            if wheel in CASES[name].wheels:
                continue
            e = compare(upd, rec.profiles[wheel])
            if e.orders.size:
                worst.append(
                    (
                        float(np.max(np.abs(e.level_error_db))),
                        f"{name} {v:g} km/h {wheel}: {_fmt(e)}",
                    )
                )
    worst.sort(reverse=True)
    print("\n[levels, healthy wheels] worst five:\n  " + "\n  ".join(w for _, w in worst[:5]))
    assert all(w <= LEVEL_TOL_DB for w, _ in worst)


def _model_off(tmp: Path, factor: float) -> Path:
    """config/locomotive.yaml with every track stiffness and damping times ``factor``."""
    doc = yaml.safe_load(MODEL.read_text())
    found = 0

    def walk(node: Any) -> None:
        nonlocal found
        if isinstance(node, dict):
            track = node.get("track")
            if isinstance(track, dict) and "kz_npm" in track:
                for key in ("kz_npm", "cz_nspm", "ky_npm", "cy_nspm"):
                    track[key] = float(track[key]) * factor
                found += 1
            for value in node.values():
                walk(value)
        elif isinstance(node, list):
            for value in node:
                walk(value)

    walk(doc)
    assert found == 1
    path = tmp / f"locomotive_track_x{factor:g}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


@pytest.mark.parametrize("factor", [1.2, 0.8])
def test_model_with_track_20_percent_off_is_reported(
    factor: float, records: dict[tuple[str, float], Record], tmp_path: Path
) -> None:
    """Not a pass criterion: the errors are printed (``-s``); the estimate must still run."""
    off = build_frf_provider(MonitorConfig(model_config=str(_model_off(tmp_path, factor))))
    for name in sorted(CASES):
        for v in SPEEDS_KMH:
            rec = records[(name, v)]
            latest = _last_updates(rec, off)
            for wheel in CASES[name].wheels:
                e = compare(latest[wheel], rec.profiles[wheel])
                print(f"\n[track k, c x {factor:g}] {name} {v:g} km/h {wheel}: {_fmt(e)}")
                assert math.isfinite(e.runout_error)


def test_healthy_wheels_raise_nothing(model: Any, provider: FrfProvider) -> None:
    rng = np.random.default_rng(2024)
    worst = 0.0
    for i in range(20):
        v = float(rng.uniform(50.0, 120.0))
        cfg = replace(
            DemoBagConfig(),
            duration_s=8.0,
            speed_kmh=v,
            model_config=str(MODEL),
            polygon_wheels=(),
            healthy_runout_m=float(rng.uniform(0.005e-3, 0.03e-3)),
            seed=1000 + i,
            track_seed=100 + i,
        )
        rec = _generate(model, cfg)
        pipe = MonitorPipeline(MonitorConfig(), frf_provider=provider)
        levels: list[tuple[str, int, float]] = []

        def collect(
            _t: float, res: BlockResult, out: list[tuple[str, int, float]] = levels
        ) -> None:
            out.extend((u.wheel_id, u.alert.level, u.runout_m) for u in res.updates)

        feed(pipe, rec, on_block=collect)
        assert len({w for w, _, _ in levels}) == 8, "every wheel estimated"
        high = max(r for _, _, r in levels)
        worst = max(worst, high / LIMIT_M)
        print(
            f"\n[healthy {i:2d}] {v:5.1f} km/h, true run-out "
            f"{cfg.healthy_runout_m * 1e3:.3f} mm: {len(levels)} updates, largest estimated "
            f"run-out {high * 1e3:.4f} mm, levels {sorted({lv for _, lv, _ in levels})}"
        )
        assert all(lv == 0 for _, lv, _ in levels), levels
    print(f"\n[healthy] largest run-out over 20 scenarios: {worst * 100:.1f} % of the limit")


def test_alert_latency_after_the_limit_is_crossed(model: Any, provider: FrfProvider) -> None:
    """Healthy 6 s, then 2L/2R carry a 0.30 mm polygon: ERROR within 1 s of bag time.

    The concatenation is continuous in time and speed (one window). Crossing time (truth): the
    bag time at which a sliding ``window_revolutions`` synchronous average of the data can first
    exceed the limit: the new polygon's share f of the window with f R_new = limit, i.e.
    ``T_jump + (limit / R_new) window_revolutions C / V`` (the healthy wheel's 0.02 mm left
    aside). Latency = bag time of the ERROR - that crossing time.
    """
    cfg = MonitorConfig()
    results = []
    for v in SPEEDS_KMH:
        healthy = _generate(
            model,
            replace(
                DemoBagConfig(),
                duration_s=6.0,
                speed_kmh=v,
                model_config=str(MODEL),
                polygon_wheels=(),
                seed=51,
                track_seed=7,
            ),
        )
        worn = _generate(
            model,
            replace(
                DemoBagConfig(),
                duration_s=6.0,
                speed_kmh=v,
                model_config=str(MODEL),
                polygon_runout_m=3.0e-4,
                seed=52,
                track_seed=8,
            ),
        )
        # the simulation's start transient (its first ~10 ms, second differences up to ~100
        # robust sigma) is no sensor's: at the jump the fault detection would leave that block
        # out as spikes (D24) and restart the windows; the worn record starts after it
        worn = replace(worn, data=worn.data[:, round(0.2 * worn.cfg.sample_rate_hz) :])
        r_new = runout(worn.profiles["2L"])
        pipe = MonitorPipeline(cfg, frf_provider=provider)
        alerts: list[tuple[float, str, int]] = []

        def collect(t: float, res: BlockResult, out: list[tuple[float, str, int]] = alerts) -> None:
            out.extend((t, u.wheel_id, u.alert.level) for u in res.updates)

        feed(pipe, healthy, 0.0, collect)
        t_jump = healthy.data.shape[1] / healthy.cfg.sample_rate_hz
        assert all(lv == 0 for _, _, lv in alerts), alerts
        feed(pipe, worn, t_jump, collect)
        circ = 2 * math.pi * cfg.nominal_radius_m
        t_cross = t_jump + LIMIT_M / r_new * cfg.window_revolutions * circ / worn.cfg.speed_mps
        t_err = min(t for t, w, lv in alerts if w == "2L" and lv == 2)
        results.append((v, t_err - t_cross, t_err - t_jump))
        print(
            f"\n[latency] {v:g} km/h: jump at {t_jump:.2f} s, crossing {t_cross:.2f} s, "
            f"ERROR at {t_err:.2f} s: {t_err - t_cross:.2f} s after the crossing "
            f"({t_err - t_jump:.2f} s after the jump)"
        )
    assert all(lat <= 1.0 for _, lat, _ in results), results


def test_stale_clock_runs_from_the_last_block_not_the_last_estimate() -> None:
    """No STALE while blocks keep coming, even with estimates further apart than the timeout.

    Estimates 1.6 s apart (8 revolutions at 70 km/h), 1 s timeout: STALE 1 s after the last
    block.
    """
    import monitor_synth as ms

    cfg = MonitorConfig(
        frf_kind="analytic_sdof", frf_f0_hz=ms.F0_HZ, frf_zeta=ms.ZETA, stale_timeout_s=1.0
    )
    pipe = MonitorPipeline(cfg)
    data = ms.acceleration(8.0)
    per = round(ms.BLOCK_S * ms.RATE_HZ)
    stale: list[tuple[float, str]] = []
    t_end = 0.0
    for k in range(data.shape[1] // per):
        t_end = (k + 1) * ms.BLOCK_S
        pipe.process_block(
            ms.CHANNELS, data[:, k * per : (k + 1) * per], ms.RATE_HZ, k * ms.BLOCK_S, ms.SPEED_MPS
        )
        stale += [(t_end, a.wheel_id) for a in pipe.check_stale(t_end)]
    assert stale == []
    assert pipe.check_stale(t_end + 0.99) == []
    assert {a.wheel_id for a in pipe.check_stale(t_end + 1.0)} == set(ms.WHEELS)
