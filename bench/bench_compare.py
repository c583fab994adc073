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
- the generation and reference times (s, one core);
- per scenario and in total, the two decision rules: D41's (``z > k_sigma``) and D46's (the
  library's ``above``: cross-channel z > k_relative or track-class z > k_shared): whether a
  healthy axle box is flagged in any band (a false flag) and whether every polygon channel is
  flagged in one of the polygon's order bands (a detection).

``--seeds old`` runs the 20 seeds D41 developed on (D46's thresholds come from their healthy
channels), ``--seeds new`` the 30 fresh ones of D46 (test/compare_scenarios.py ``NEW_SEEDS``).

Run: ``source tools/env.sh && python bench/bench_compare.py [--seeds old|new] [--scenarios N]``.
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
    NEW_SEEDS,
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
    ap.add_argument("--seeds", choices=("old", "new"), default="old")
    ap.add_argument("--scenarios", type=int, default=None)
    args = ap.parse_args()
    seeds = SCENARIO_SEEDS if args.seeds == "old" else NEW_SEEDS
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
        f"{'healthy max z (band)':>30} {'rel':>5} {'poly z':>6} {'rel':>5} "
        f"{'dom z':>6} {'dom exc dB':>10} {'1/3 oct z':>9} {'gen s':>6} {'ref s':>6} "
        "D41 h/p  D46 h/p"
    )
    evs = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in seeds[: args.scenarios]:
            ev = evaluate(seed, Path(tmp), cache, model, timings=True)
            evs.append(ev)
            scn = ev.scenario
            print(
                f"{seed:>5} {scn.speed_kmh:6.1f} {scn.roughness_offset_db:6.1f} "
                f"{'+'.join(scn.polygon_wheels):>5} {scn.polygon_order:3d} "
                f"{scn.polygon_runout_m * 1e3:5.2f} "
                f"{ev.healthy_max_z:6.2f} ({ev.healthy_max_band:>21}) {ev.healthy_max_rel_z:5.2f} "
                f"{ev.polygon_orders_min_best_z:6.2f} {ev.polygon_orders_min_best_rel_z:5.2f} "
                f"{ev.polygon_dominant_min_z:6.2f} {ev.polygon_dominant_min_abs_excess_db:10.1f} "
                f"{ev.polygon_third_octave_min_z:9.2f} {ev.generate_s:6.1f} {ev.reference_s:6.1f} "
                f"{_flags(ev.healthy_flagged_old, ev.polygon_detected_old)}  "
                f"{_flags(ev.healthy_flagged_new, ev.polygon_detected_new)}",
                flush=True,
            )
    k = tc.k_sigma
    healthy = max(e.healthy_max_z for e in evs)
    poly = min(e.polygon_orders_min_best_z for e in evs)
    print(
        f"k = {k}: healthy channels, largest z {healthy:.2f} (cross-channel z "
        f"{max(e.healthy_max_rel_z for e in evs):.2f}); polygon channels, best of the polygon's "
        f"order bands: smallest z {poly:.2f} (cross-channel z "
        f"{min(e.polygon_orders_min_best_rel_z for e in evs):.2f}); dominant order band above in "
        f"{sum(e.polygon_dominant_min_z > k for e in evs)}/{len(evs)}; passed "
        f"{sum(e.passed for e in evs)}/{len(evs)}; reference bins simulated: {len(cache)}"
    )
    n = len(evs)
    for name, hf, pd in (
        (f"D41 (z > {k:g})", "healthy_flagged_old", "polygon_detected_old"),
        (f"D46 (z_rel > {tc.k_relative:g} or z > {tc.k_shared:g})", "healthy_flagged_new",
         "polygon_detected_new"),
    ):  # fmt: skip
        print(
            f"{args.seeds} seeds, rule {name}: healthy axle boxes flagged in "
            f"{sum(getattr(e, hf) for e in evs)}/{n} scenarios; polygons detected in "
            f"{sum(getattr(e, pd) for e in evs)}/{n}"
        )
    print("rules used: " + "; ".join(sorted({r for e in evs for r in e.rules})))
    ok = not any(e.healthy_flagged_new for e in evs) and all(e.polygon_detected_new for e in evs)
    return 0 if ok else 1


def _flags(healthy_flagged: bool, polygon_detected: bool) -> str:
    """``h`` when a healthy box was flagged (else ``.``), ``p`` when the polygon was found."""
    return ("h" if healthy_flagged else ".") + "/" + ("p" if polygon_detected else "-")


if __name__ == "__main__":
    raise SystemExit(main())
