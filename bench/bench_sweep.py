"""Benchmark of run_sweep: 40 FASTSIM batch tasks, serial vs a 2-worker LocalCluster.

Run: python bench/bench_sweep.py. Each task solves 4000 patches at 50 x 50 with creepages drawn
from its seed (numba on one thread in both modes: numba.set_num_threads(1) here, and
NUMBA_NUM_THREADS=1 in the workers). Prints the wall time of the serial reference, of the
distributed run (including the cluster's start-up and shut-down, as a user sees it), of the
same sweep on an already running, warmed-up 2-worker cluster (``scheduler=``), the speed-ups,
and checks that the results are identical. Best of 3 runs of each (the machine may be
shared).
"""

from __future__ import annotations

import os
import platform
import time
from collections.abc import Callable
from typing import Any

import numba
import numpy as np

from polywear_ros.physics.contact import fastsim
from polywear_ros.programs.studies.sweep import grid, local_cluster, run_sweep

N_PATCHES = 4000
REPEATS = 3


def fastsim_task(parameters: dict[str, Any], seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    creep = parameters["creep"] * rng.standard_normal((2, N_PATCHES))
    spin = parameters["spin"] * rng.standard_normal(N_PATCHES)
    res = fastsim.solve_batch(
        np.full(N_PATCHES, 8.4e-3), np.full(N_PATCHES, 6.5e-3), np.full(N_PATCHES, 1.0e5),
        creep[0], creep[1], spin, 0.3, 8.1e10, 0.3, nx=50, ny=50,
    )  # fmt: skip
    return np.stack([res.fx_n, res.fy_n, res.mz_nm])


def _best_of(fn: Callable[[], list[np.ndarray]]) -> tuple[float, list[np.ndarray]]:
    best, out = float("inf"), []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    numba.set_num_threads(1)
    tasks = grid(2026, creep=[1e-4, 3e-4, 1e-3, 3e-3, 1e-2], spin=np.linspace(0.0, 0.7, 8))
    fastsim_task(dict(tasks[0].parameters), tasks[0].seed)  # load the numba cache first
    print(
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
        f"load average {os.getloadavg()[0]:.2f} at start"
    )
    print(f"{len(tasks)} tasks x {N_PATCHES} FASTSIM patches (50 x 50), best of {REPEATS}")

    t_serial, serial = _best_of(lambda: run_sweep(fastsim_task, tasks, serial=True, progress=False))
    t_dist, dist = _best_of(lambda: run_sweep(fastsim_task, tasks, n_workers=2, progress=False))
    with local_cluster(n_workers=2) as cluster:
        address = cluster.scheduler_address
        run_sweep(fastsim_task, grid(1, creep=[1e-3], spin=[0.0, 0.1]), scheduler=address)
        t_warm, warm = _best_of(
            lambda: run_sweep(fastsim_task, tasks, scheduler=address, progress=False)
        )
    same = all(
        np.array_equal(a, b) and np.array_equal(a, c)
        for a, b, c in zip(serial, dist, warm, strict=True)
    )

    print(f"serial                         {t_serial:7.2f} s")
    print(
        f"run_sweep, LocalCluster 2 x 1  {t_dist:7.2f} s (incl. cluster start and close), "
        f"speed-up {t_serial / t_dist:.2f}x"
    )
    print(
        f"run_sweep, running cluster     {t_warm:7.2f} s (workers warm), "
        f"speed-up {t_serial / t_warm:.2f}x"
    )
    print(f"results identical to serial: {same}")
    print(f"load average {os.getloadavg()[0]:.2f} at the end (this bench alone: about 2)")


if __name__ == "__main__":
    main()
