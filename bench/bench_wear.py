"""Benchmark of the local wear hot path: FASTSIM (50 x 50) + local wear per contact patch.

Plain script (``python bench/bench_wear.py [n_samples]``); prints microseconds per patch for the
fused batch kernel on one and on two numba threads, against FASTSIM alone (batch) and the
per-sample Python path (fastsim.solve + local_wear_depth).
"""

from __future__ import annotations

import os
import platform
import sys
import time
from collections.abc import Callable

import numba
import numpy as np

from polywear_ros.physics.contact import fastsim
from polywear_ros.physics.wear.local import local_wear_depth, local_wear_depth_batch

G, NU, MU, V = 8.1e10, 0.3, 0.3, 70.0 / 3.6
NAMES = ("a_m", "b_m", "normal_force_n", "creepage_x", "creepage_y", "spin_1pm")


def samples(n: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(0)
    return (
        rng.uniform(0.007, 0.010, n),
        rng.uniform(0.005, 0.008, n),
        rng.uniform(80e3, 160e3, n),
        rng.normal(0.0, 1.5e-3, n),
        rng.normal(0.0, 0.5e-3, n),
        rng.normal(0.08, 0.02, n),
    )


def best_of(fn: Callable[[], object], repeat: int = 5) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def wear(s: tuple[np.ndarray, ...]) -> np.ndarray:
    a, b, n, cx, cy, phi = s
    return local_wear_depth_batch(
        a, b, n, cx, cy, phi, "usfd", V, friction=MU, shear_modulus_pa=G, poisson_ratio=NU
    )


def contact(s: tuple[np.ndarray, ...]) -> fastsim.FastsimBatchResult:
    a, b, n, cx, cy, phi = s
    return fastsim.solve_batch(a, b, n, cx, cy, phi, MU, G, NU)


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 4000
    s = samples(n)
    head = tuple(v[:8] for v in s)
    wear(head)  # compile or load the numba cache
    contact(head)
    max_threads = numba.config.NUMBA_NUM_THREADS  # type: ignore[attr-defined]
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} CPUs, numba {numba.__version__}, "
        f"n = {n} patches of 50 x 50, USFD, Method 1, average"
    )
    for threads in (1, 2):
        if threads > max_threads:
            print(f"{threads} threads: not available on this machine")
            continue
        numba.set_num_threads(threads)
        t_wear = best_of(lambda: wear(s))
        t_fs = best_of(lambda: contact(s))
        print(
            f"{threads} thread(s): FASTSIM + local wear (fused batch) {t_wear / n * 1e6:6.1f} "
            f"us/patch; FASTSIM alone {t_fs / n * 1e6:6.1f} us/patch"
        )
    numba.set_num_threads(max_threads)
    m = min(n, 500)

    def per_sample() -> None:
        for k in range(m):
            a, b, nf, cx, cy, phi = (float(v[k]) for v in s)
            r = fastsim.solve(a, b, nf, cx, cy, phi, MU, G, NU)
            local_wear_depth(r, "usfd", V)

    t_py = best_of(per_sample, repeat=2)
    print(f"per-sample Python path (solve + local_wear_depth): {t_py / m * 1e6:6.1f} us/patch")


if __name__ == "__main__":
    main()
