"""Time `polywear study order19`: the coarse CI sweeps by default, the fine ones with --full.

Prints the wall time and the summary table. ``--full`` is the benchmark (about 2 min on this
2-core machine at load: 21-36 points per sweep, 7 x 7 and 15 x 17 grids, 10 flexible-track
points at about 4 s each); the default is the CI run.

Usage: ``python bench/bench_order19.py [--full] [--out out/order19]``.
"""

from __future__ import annotations

import argparse
import time

from polywear_ros.programs.studies.order19 import order19_study, write_order19_study


def main() -> None:
    """Run the study and print the times and the summary."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--full", action="store_true", help="fine sweeps")
    parser.add_argument("--out", default="out/order19", help="output folder")
    args = parser.parse_args()
    start = time.perf_counter()
    study = order19_study(full=args.full)
    computed = time.perf_counter() - start
    paths = write_order19_study(study, args.out)
    total = time.perf_counter() - start
    for row in study.summary_rows():
        print(" | ".join(row[:4]))
    version = "full" if args.full else "short"
    print(f"study order19 ({version}): {computed:.1f} s sweeps, {total:.1f} s with the files")
    print(f"-> {paths['html']}")


if __name__ == "__main__":
    main()
