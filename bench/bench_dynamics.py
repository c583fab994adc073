"""Benchmark of the dynamics: simulated seconds per wall-clock second (real-time factor).

Run: python bench/bench_dynamics.py. Models wheelset_cosleeper (config/wheelset_table3_1.yaml)
at 120 km/h and locomotive (config/locomotive.yaml, sleeper passing on) at 70 km/h, on one core,
dt = 1e-4 s (RK4), 5 kHz output, with an FRA 5 track irregularity (all four channels; the
vertical ones only for the locomotive) and a
10 um 8th-order OOR on every wheel, 10 s simulated per run (after a warm-up run that compiles or
loads the numba cache). Targets (issues): wheelset >= 20x, locomotive >= 5x real time.
"""

from __future__ import annotations

import os
import platform
import time
from pathlib import Path

import numba
import numpy as np

from polywear_ros.physics.dynamics import load_model, simulate
from polywear_ros.physics.excitation.track import TrackIrregularity, track_irregularity
from polywear_ros.physics.oor.profile import theta_grid

ROOT = Path(__file__).resolve().parents[1]
SPEED = 120 / 3.6
SIMULATED_S = 10.0
REPEATS = 3


def _bench(config: str, speed: float, target: float, *, lateral: bool = True) -> None:
    model = load_model(ROOT / "config" / config)
    # the locomotive's last axle runs 13.8 m behind the first: start it on the track
    start = 20.0
    track = track_irregularity("fra5", start + speed * SIMULATED_S + 10.0, 0.01, seed=1)
    if not lateral:  # vertical channels only (see the locomotive line below)
        x = track.distance_m
        track = TrackIrregularity(
            x,
            track.vertical_left_m,
            track.vertical_right_m,
            0 * x,
            0 * x,
            spacing_m=float(x[1] - x[0]),
        )
    profile = 1e-5 * np.sin(8 * theta_grid(4096))
    oor = dict.fromkeys(model.wheel_ids, profile)
    simulate(
        model, speed, speed * 0.1, irregularity=track, oor=oor, start_distance_m=start
    )  # warm-up / compile
    best = np.inf
    for _ in range(REPEATS):
        begin = time.perf_counter()
        result = simulate(
            model,
            speed,
            speed * SIMULATED_S,
            irregularity=track,
            oor=oor,
            dt_s=1e-4,
            output_rate_hz=5000.0,
            start_distance_m=start,
        )
        best = min(best, time.perf_counter() - begin)
    steps = SIMULATED_S / result.dt_s
    print(
        f"{model.name} ({model.n_state} states), {speed * 3.6:.0f} km/h, dt = {result.dt_s:g} s "
        f"RK4, output 5 kHz, {SIMULATED_S:g} s simulated: {best:.3f} s wall (best of {REPEATS})"
    )
    print(
        f"  {SIMULATED_S / best:.1f} simulated s per wall s (target >= {target:g}), "
        f"{best / steps * 1e6:.2f} us per step"
    )


def main() -> None:
    numba.set_num_threads(1)
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
        f"numba {numba.__version__}, 1 thread"
    )
    _bench("wheelset_table3_1.yaml", SPEED, 20.0)
    # Locomotive with the FRA 5 vertical channels only: on this sample's lateral channels the
    # start equilibrium is not found (docs/decisions.md, locomotive entry).
    _bench("locomotive.yaml", 70 / 3.6, 5.0, lateral=False)


if __name__ == "__main__":
    main()
