"""Benchmark of the OOR estimate from axle-box acceleration (monitoring.estimate).

Plain script (``python bench/bench_estimate.py [duration_s]``): times ``estimate_oor`` on 40 s of
5000 Hz acceleration (the seed's vibration test, 5.3.2) for one channel, and 8 channels both as
8 calls and as one ``estimate_oor_batch`` call (shared rolling angle and resampling), with a
speed ramp of +-5 % so that the anti-alias filter and the angle resampling do real work.
Prints the best of 5 runs in ms and the real-time factor.
"""

from __future__ import annotations

import math
import os
import platform
import sys
import time
from collections.abc import Callable

import numpy as np

from polywear_ros.programs.monitoring.estimate import estimate_oor, estimate_oor_batch

R, FS, V = 0.625, 5000.0, 70.0 / 3.6
C = 2 * math.pi * R


def frf(orders: np.ndarray, speed_mps: float) -> np.ndarray:
    w = 2 * math.pi * orders * speed_mps / C
    wn, zeta = 2 * math.pi * 80.0, 0.2
    return -(w**2) * (wn**2 + 2j * zeta * wn * w) / (wn**2 - w**2 + 2j * zeta * wn * w)


def best_of(fn: Callable[[], object], repeat: int = 5) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    duration = float(sys.argv[1]) if len(sys.argv) > 1 else 40.0
    n = int(duration * FS)
    t = np.arange(n) / FS
    v = V * (0.95 + 0.1 * t / duration)
    phi = V * (0.95 * t + 0.05 * t**2 / duration) / R
    rng = np.random.default_rng(0)
    acc = np.stack(
        [20 * np.sin(19 * phi + k) + 5 * np.sin(16 * phi) + rng.normal(0, 5.0, n) for k in range(8)]
    )
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
        f"python {platform.python_version()}, numpy {np.__version__}"
    )
    print(f"data: {duration:g} s at {FS:g} Hz = {n} samples per channel, speed 70 km/h +-5 %")
    t1 = best_of(lambda: estimate_oor(t, acc[0], v, R, frf, 40))
    t8 = best_of(lambda: [estimate_oor(t, a, v, R, frf, 40) for a in acc])
    tb = best_of(lambda: estimate_oor_batch(t, acc, v, R, frf, 40))
    est = estimate_oor(t, acc[0], v, R, frf, 40)
    print(
        f"estimate_oor, 1 channel:         {t1 * 1e3:8.1f} ms  "
        f"({duration / t1:6.0f}x real time; {est.revolutions} revolutions, "
        f"dominant order {est.dominant_order})"
    )
    print(f"estimate_oor, 8 channels (loop): {t8 * 1e3:8.1f} ms  ({duration / t8:6.0f}x real time)")
    print(f"estimate_oor_batch, 8 channels:  {tb * 1e3:8.1f} ms  ({duration / tb:6.0f}x real time)")


if __name__ == "__main__":
    main()
