"""Benchmark of the prediction loop (seed 3.2.2) and of the wear FRF sweep (seed 3.3.3).

Plain script (``python bench/bench_predict.py [revolutions] [fmax_hz]``):

1. one iteration of ``revolutions`` (default 1000: 3925 m at 70 km/h, seed 3.3.4.2 / 3.3.7)
   with the Table 3-1 wheelset, perfect track, the measured-like OOR, local KTH 50 x 50 on every
   output sample (5 kHz, both wheels), 0.3 s lead-in; target: <= 60 s (10 such iterations in
   <= 10 min);
2. the OOR wear FRF by speed sweep to ``fmax_hz`` (default 500 Hz, 179 frequencies, C/5,
   10 um); target: <= 2 min.

The numba kernels are compiled (or loaded from the cache) by a short warm-up first.
"""

from __future__ import annotations

import os
import platform
import sys
import time
from pathlib import Path

import numba

from polywear_ros.physics.dynamics import load_model
from polywear_ros.physics.oor.profile import load_oor_csv
from polywear_ros.programs.prediction.predict import run_prediction
from polywear_ros.programs.prediction.studies import default_sweep_frequencies, wear_frf_sweep

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str]) -> int:
    revolutions = int(argv[1]) if len(argv) > 1 else 1000
    fmax = float(argv[2]) if len(argv) > 2 else 500.0
    model = load_model(ROOT / "config" / "wheelset_table3_1.yaml")
    oor = load_oor_csv(
        ROOT / "data" / "measured_oor_example.csv", spikes="remove", circumference_m=3.927
    )
    v = 70.0 / 3.6
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"numba threads {numba.get_num_threads()}, Python {platform.python_version()}"
    )
    run_prediction(
        model,
        oor,
        iterations=1,
        speed_mps=v,
        revolutions_per_iteration=1,
        settling_s=0.05,
        progress=False,
    )  # warm-up
    t0 = time.perf_counter()
    res = run_prediction(
        model, oor, iterations=1, speed_mps=v, revolutions_per_iteration=revolutions, progress=None
    )
    t_iter = time.perf_counter() - t0
    samples = (revolutions * res.circumference_m / v + res.settling_s) * 5000.0
    print(
        f"one iteration of {revolutions} revolutions ({revolutions * res.circumference_m:.0f} m "
        f"at 70 km/h, {samples:.3g} output samples x 2 wheels, local KTH 50x50): "
        f"{t_iter:.1f} s (target <= 60 s for 1000); {2 * samples / t_iter / 1e3:.1f} k "
        "contact samples/s"
    )
    f = default_sweep_frequencies(fmax)
    wear_frf_sweep(model, "oor", f[:2], progress=False)  # warm-up
    t0 = time.perf_counter()
    wear_frf_sweep(model, "oor", f, progress=None)
    t_sweep = time.perf_counter() - t0
    print(
        f"wear FRF sweep to {fmax:g} Hz ({f.size} frequencies, OOR C/5, 10 um): "
        f"{t_sweep:.1f} s (target <= 120 s)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
