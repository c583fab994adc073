"""Benchmark of the frequency-domain OOR predictor (seed 3.3.5) and of the update loop.

Plain script (``python bench/bench_predictor.py [iterations] [orders]``); prints the best of
several runs of :func:`polywear_ros.programs.prediction.evolution.frequency_domain_predictor`
(target: at most
1 s for 10 iterations of 40 orders on the 4096 grid), the same evolution by repeated
``linear_wear`` + ``update_profile`` for comparison, and the wear accumulation kernel in samples
per second.
"""

from __future__ import annotations

import math
import platform
import sys
import time
from collections.abc import Callable

import numpy as np

from polywear_ros.physics.oor.profile import GRID_SIZE
from polywear_ros.programs.prediction.accumulate import accumulate_wear
from polywear_ros.programs.prediction.evolution import (
    frequency_domain_predictor,
    linear_wear,
    synthesize_orders,
    update_profile,
)


def best_of(fn: Callable[[], object], repeat: int = 7) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv: list[str]) -> int:
    iterations = int(argv[1]) if len(argv) > 1 else 10
    orders = int(argv[2]) if len(argv) > 2 else 40
    rng = np.random.default_rng(0)
    c = 1e-6 * (rng.normal(size=orders) + 1j * rng.normal(size=orders))
    profile = synthesize_orders(c, GRID_SIZE)
    h = 5e-9 * np.exp(1j * rng.uniform(0, 2 * math.pi, orders))
    k = 1e6

    def loop() -> None:
        current = profile
        for _ in range(iterations):
            current = update_profile(current, linear_wear(current, h), k, orders)

    frequency_domain_predictor(profile, h, k, iterations)  # warm up
    t_pred = best_of(lambda: frequency_domain_predictor(profile, h, k, iterations))
    t_loop = best_of(loop)
    per_rev = 800
    phi = np.linspace(0.0, 1000 * 2 * math.pi, 1000 * per_rev + 1)
    wear = 1e-9 * (2 + np.sin(11 * phi))
    accumulate_wear(phi[:10], wear[:10])  # compile / load the cache
    t_acc = best_of(lambda: accumulate_wear(phi, wear), repeat=3)
    print(
        f"machine: {platform.machine()} {platform.processor() or ''} python "
        f"{platform.python_version()}, numpy {np.__version__}"
    )
    print(
        f"frequency_domain_predictor: {iterations} iterations x {orders} orders x "
        f"{GRID_SIZE} points: {t_pred * 1e3:.3f} ms (target <= 1000 ms)"
    )
    print(f"repeated linear_wear + update_profile: {t_loop * 1e3:.3f} ms")
    print(
        f"accumulate_wear: {phi.size} samples ({per_rev}/rev, 1000 rev): {t_acc * 1e3:.1f} ms "
        f"= {phi.size / t_acc / 1e6:.1f} M samples/s"
    )
    return 0 if t_pred <= 1.0 else 1


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
