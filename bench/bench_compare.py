"""Comparison with the track-class reference: cost per speed bin, margins (docs/decisions.md D41).

For each of the 20 random perturbed scenarios of test/compare_scenarios.py (the acceptance's;
seeds fixed, not tuned) it generates 4 s of data with the perturbed model, takes the reference
of the scenario's speed bin from a :class:`ReferenceCache` of the monitor's unperturbed model,
and prints per scenario:

- the largest z (and the band) over every band of the healthy axle-box channels (axles without a
  polygon wheel): must be <= k;
- for the polygon wheels' channels: the largest z over the polygon's order bands (orders
  dominant +- 3), smallest over the channels: must be > k (the pass criterion); the smallest z
  and excess over the spread's upper edge (dB) in the dominant order's band alone, and the z in
  the one-third octave band holding that order's frequency (reported);
- the generation and reference times (s, one core).

Run: ``source tools/env.sh && python bench/bench_compare.py [--scenarios N]``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "test"))

from compare_scenarios import (  # noqa: E402
    MODEL,
    SCENARIO_SEEDS,
    evaluate,
)

from polywear_ros.physics.dynamics import load_model  # noqa: E402
from polywear_ros.programs.monitoring.reference import (  # noqa: E402
    ReferenceCache,
    ReferenceTrackClass,
)


def main() -> int:
    """Print the table (module docstring)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", type=int, default=len(SCENARIO_SEEDS))
    args = ap.parse_args()
    model = load_model(MODEL)
    tc = ReferenceTrackClass()
    cache = ReferenceCache(model, tc)
    t0 = time.perf_counter()
    cache.get(70.0 / 3.6)  # warm the numba kernels
    print(
        f"reference, one speed bin ({tc.seeds} seeds x {tc.duration_s:g} s, first): "
        f"{time.perf_counter() - t0:.1f} s; bin width {100 * tc.bin_width:g} %, k = {tc.k_sigma}"
    )
    print(
        f"{'seed':>5} {'km/h':>6} {'dB>ISO':>6} {'poly':>5} {'O':>3} {'mm':>5} "
        f"{'healthy max z (band)':>26} {'poly min z':>10} {'excess dB':>9} "
        f"{'1/3 oct z':>9} {'orders z':>8} {'gen s':>6} {'ref s':>6}"
    )
    healthy_z, poly_z, poly_x, poly_best = [], [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in SCENARIO_SEEDS[: args.scenarios]:
            ev = evaluate(seed, Path(tmp), cache, model, timings=True)
            scn = ev.scenario
            healthy_z.append(ev.healthy_max_z)
            poly_z.append(ev.polygon_min_z)
            poly_x.append(ev.polygon_min_excess_db)
            poly_best.append(ev.polygon_orders_min_best_z)
            print(
                f"{seed:>5} {scn.speed_kmh:6.1f} {scn.roughness_offset_db:6.1f} "
                f"{'+'.join(scn.polygon_wheels):>5} {scn.polygon_order:3d} "
                f"{scn.polygon_runout_m * 1e3:5.2f} "
                f"{ev.healthy_max_z:8.2f} ({ev.healthy_max_band:>15}) "
                f"{ev.polygon_min_z:10.2f} {ev.polygon_min_excess_db:9.1f} "
                f"{ev.polygon_third_octave_min_z:9.2f} {ev.polygon_orders_min_best_z:8.2f} "
                f"{ev.generate_s:6.1f} {ev.reference_s:6.1f}" + ("" if ev.passed else "  FAIL")
            )
    k = tc.k_sigma
    dominant_ok = sum(p > k for p in poly_z)
    print(
        f"healthy channels: largest z {max(healthy_z):.2f} (limit {k}); polygon channels, best "
        f"of the polygon's order bands: smallest z {min(poly_best):.2f}; dominant order band "
        f"alone: smallest z {min(poly_z):.2f}, smallest excess {min(poly_x):.1f} dB, above in "
        f"{dominant_ok}/{len(poly_z)}; passed "
        f"{sum(h <= k < p for h, p in zip(healthy_z, poly_best, strict=True))}/{len(healthy_z)}; "
        f"reference bins simulated: {len(cache)}"
    )
    return 0 if max(healthy_z) <= k < min(poly_best) else 1


if __name__ == "__main__":
    raise SystemExit(main())
