"""Sweep throughput of the effects study (issue 7 benchmark): simulations per minute.

Runs the same small effects map (locomotive, harmonic OOR on all wheels, 1 s settling + 1 s
measured per task) serially in this process (one worker) and on a local Dask cluster of two
workers, and prints the throughput of each and whether the results are identical. Run with the
project environment: ``make bench``, or ``source tools/env.sh`` and then
``python bench/bench_effects_sweep.py``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from polywear_ros.programs.studies.effects import effects_map


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--orders", type=int, default=6, help="orders 1..N")
    parser.add_argument("--runouts", type=int, default=3, help="run-outs from 0.1 mm up")
    args = parser.parse_args()
    orders = list(range(1, args.orders + 1))
    runouts = [1e-4 * (k + 1) for k in range(args.runouts)]
    speeds = [70 / 3.6]
    n = len(orders) * len(runouts) * len(speeds)
    # Warm the numba cache and the model in this process first (not counted).
    effects_map(orders[:1], runouts[:1], speeds, serial=True, progress=False)
    results = {}
    for label, serial in (("1 worker (serial)", True), ("2 workers (Dask LocalCluster)", False)):
        start = time.perf_counter()
        results[label] = effects_map(
            orders, runouts, speeds, serial=serial, n_workers=2, progress=False
        )
        wall = time.perf_counter() - start
        print(
            f"{label:32s} {n} simulations in {wall:6.1f} s = {60 * n / wall:6.1f} per minute"
            + (" (includes cluster start-up)" if not serial else "")
        )
    a, b = results.values()
    same = np.array_equal(a.values, b.values, equal_nan=True)
    print(f"results identical: {same}")


if __name__ == "__main__":  # Dask workers re-import this script: keep the guard
    main()
