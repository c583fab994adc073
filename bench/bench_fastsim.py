"""Benchmark of FASTSIM at 50 x 50: patches per second on one core and batched on two cores.

Run: python bench/bench_fastsim.py. Prints us per patch and patches per second for the numba
kernel on one thread (numba.set_num_threads(1)) and solve_batch on one and two threads, for
three creepage regimes (mostly adhesion, partial sliding as on a tread, full sliding).
Target (issue): at most 50 us per 50 x 50 patch on one core.
"""

from __future__ import annotations

import os
import platform
import time

import numba
import numpy as np

from polywear_ros.physics.contact import fastsim, kalker

NX = NY = 50
G = 8.1e10
NU = 0.3
MU = 0.3
A_M, B_M, N_N = 8.4e-3, 6.5e-3, 1.0e5
REGIMES = {
    "adhesion   (xi 1e-4, phi 0.01)": (1e-4, 5e-5, 0.01),
    "partial    (xi 1e-3, phi 0.08)": (1e-3, 5e-4, 0.08),
    "full slide (xi 2e-2, phi 0.5) ": (2e-2, 1e-2, 0.5),
}
N_BATCH = 20000


def _best_of(fn, repeats: int = 5) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def bench_kernel(cx: float, cy: float, phi: float, n: int = 20000) -> float:
    c11, c22, c23 = (float(c) for c in kalker.creepage_coefficients(A_M, B_M, NU))
    grid = [np.empty((NY, NX)) for _ in range(8)]
    x, y, pr, tx, ty, sx, sy = grid[:7]
    dx = np.empty(NY)
    sl = np.empty((NY, NX), dtype=np.bool_)

    def run() -> None:
        for _ in range(n):
            fastsim.fastsim_kernel(
                A_M, B_M, N_N, cx, cy, phi, MU, G, c11, c22, c23, NX, NY, False,
                x, y, dx, pr, tx, ty, sx, sy, sl,
            )  # fmt: skip

    run()  # compile / load the cache
    return _best_of(run) / n


def bench_batch(cx: float, cy: float, phi: float, threads: int) -> float:
    numba.set_num_threads(threads)
    rng = np.random.default_rng(0)
    jitter = 1.0 + 0.05 * rng.standard_normal(N_BATCH)
    a = np.full(N_BATCH, A_M) * jitter
    b = np.full(N_BATCH, B_M) * jitter
    n = np.full(N_BATCH, N_N) * jitter**3
    args = (a, b, n, cx * jitter, cy * jitter, phi * jitter, MU, G, NU)
    fastsim.solve_batch(*args, nx=NX, ny=NY)
    return _best_of(lambda: fastsim.solve_batch(*args, nx=NX, ny=NY), repeats=3) / N_BATCH


def main() -> None:
    print(f"FASTSIM {NX} x {NY}, a = {A_M * 1e3} mm, b = {B_M * 1e3} mm, N = {N_N / 1e3} kN")
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
          f"numba {numba.__version__}, numpy {np.__version__}")  # fmt: skip
    print(f"{'regime':32s} {'1 core kernel':>22s} {'batch 1 thread':>22s} {'batch 2 threads':>22s}")
    for name, (cx, cy, phi) in REGIMES.items():
        numba.set_num_threads(1)
        t_kernel = bench_kernel(cx, cy, phi)
        t_b1 = bench_batch(cx, cy, phi, 1)
        t_b2 = bench_batch(cx, cy, phi, min(2, int(getattr(numba.config, "NUMBA_NUM_THREADS", 1))))
        cells = [f"{t * 1e6:6.1f} us {1.0 / t:9.0f}/s" for t in (t_kernel, t_b1, t_b2)]
        print(f"{name:32s} " + " ".join(f"{c:>22s}" for c in cells))
    print("target: <= 50 us per 50 x 50 patch on one core")


if __name__ == "__main__":
    main()
