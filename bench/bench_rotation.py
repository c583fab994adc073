"""Benchmark of the rotation search (issue 11): effective-radius precision against window length.

Plain script (``source tools/env.sh && python bench/bench_rotation.py``): a 40 s record of the
locomotive model at 70 km/h (the demo generator: FRA 5 track, sleeper passing, a 0.25 mm
polygon on 2L/2R, healthy wheels elsewhere) with worn axles (radius offsets -3.1/-2.9/+0.6/
+0.9 %) and a speed signal 2 % high with 0.2 % noise goes through the monitoring pipeline with
``window_revolutions`` 8, 16, 32 and 64. For every window length it prints, over all windows
and axles, the RMS and the largest error of the effective radius against the simulation's own
distance / angle over the window, the median reported 1-sigma, and the time the rotation
search takes per window (all axles, the sleeper line included).
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from polywear_ros.programs.monitoring.config import MonitorConfig  # noqa: E402
from polywear_ros.programs.monitoring.frf import build_frf_provider  # noqa: E402
from polywear_ros.programs.monitoring.pipeline import MonitorPipeline  # noqa: E402
from polywear_ros.programs.studies.demo_data import (  # noqa: E402
    DemoBagConfig,
    acquisition_chain,
    axle_radius_offsets,
    rolling_profiles,
    simulate_channels,
    wheel_profiles,
)

OFFSETS = (-0.031, -0.029, 0.006, 0.009)
BIAS, NOISE = 0.02, 0.002


def main(duration_s: float = 40.0) -> None:
    """The table of the module docstring."""
    from polywear_ros.physics.dynamics import load_model

    cfg = replace(
        DemoBagConfig(),
        duration_s=duration_s,
        model_config="config/locomotive.yaml",
        axle_radius_offsets=OFFSETS,
    )
    model = load_model(ROOT / "config" / "locomotive.yaml")
    ids = tuple(model.wheel_ids)
    profiles = wheel_profiles(cfg, ids)
    run = simulate_channels(
        cfg, model, rolling_profiles(profiles, axle_radius_offsets(cfg, ids), 0.625), False
    )
    data = acquisition_chain(run.data, cfg, np.random.default_rng([cfg.seed, 1]))[:8]
    channels = list(run.channels[:8])
    fs, v = cfg.sample_rate_hz, cfg.speed_mps
    per = round(0.1 * fs)
    signal = v * (1.0 + BIAS) * (1.0 + NOISE * np.random.default_rng(3).standard_normal(10**4))
    provider = build_frf_provider(MonitorConfig(), ROOT)
    print(f"{duration_s:g} s at 70 km/h, radius offsets {OFFSETS}, speed signal +2 % / 0.2 %")
    print("window rev | windows | radius error RMS / max | median 1-sigma | search per window")
    for revs in (8, 16, 32, 64):
        pipe = MonitorPipeline(
            MonitorConfig(window_revolutions=revs, hop_revolutions=max(1, revs // 2)),
            frf_provider=provider,
        )
        errors, sigmas, spent, calls = [], [], 0.0, 0
        original = pipe._rotations  # time the search alone

        def timed(members, _orig=original):  # type: ignore[no-untyped-def]
            nonlocal spent, calls
            t0 = time.perf_counter()
            out = _orig(members)
            spent += time.perf_counter() - t0
            calls += 1
            return out

        pipe._rotations = timed  # type: ignore[method-assign]
        for k in range(data.shape[1] // per):
            res = pipe.process_block(
                channels, data[:, k * per : (k + 1) * per], fs, k * 0.1, float(signal[k])
            )
            for u in res.updates:
                rot = u.rotation
                if rot is None or not np.isfinite(rot.effective_radius_m):
                    continue
                axle = int(u.wheel_id[:-1])
                d = np.interp([rot.window_start_s, rot.window_end_s], run.time_s, run.distance_m)
                a = np.interp(
                    [rot.window_start_s, rot.window_end_s], run.time_s, run.rolling_angle_rad[axle]
                )
                truth = (d[1] - d[0]) / (a[1] - a[0])
                errors.append(rot.effective_radius_m / truth - 1.0)
                sigmas.append(rot.effective_radius_std_m / truth)
        e = np.abs(np.asarray(errors))
        print(
            f"{revs:10d} | {len(errors) // 8:7d} | {np.sqrt(np.mean(e**2)) * 100:.4f} % / "
            f"{e.max() * 100:.4f} % | {np.median(sigmas) * 100:.4f} % | "
            f"{spent / max(calls, 1) * 1e3:.1f} ms"
        )


if __name__ == "__main__":
    main()
