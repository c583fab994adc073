"""Time `polywear reproduce`: the short page (CI) by default, the seed-scale versions on request.

Prints the wall time of every entry and of the whole page. ``--full`` runs the seed-scale
versions (a benchmark, not a test; 889 s on this 2-core machine at load 15-20, 610 s of it the
520-run effects map, 155 s the 1200 FRA 5 revolutions); ``--only NAME`` one entry.

Usage: ``python bench/bench_reproduce.py [--full] [--only NAME] [--out out/reproduce]``.
"""

from __future__ import annotations

import argparse
import time

from polywear_ros.programs.reproduce.page import reproduce


def main() -> None:
    """Build the page and print the times."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--full", action="store_true", help="seed-scale versions")
    parser.add_argument("--only", default=None, help="one entry")
    parser.add_argument("--out", default="out/reproduce", help="output folder")
    args = parser.parse_args()
    start = time.perf_counter()
    path, results = reproduce(
        args.out, only=args.only, full=args.full, log=lambda s: print(s, flush=True)
    )
    total = time.perf_counter() - start
    for r in results:
        numbers = sum(row.ours is not None for row in r.rows)
        print(f"{r.entry.name:32s} {r.seconds:8.1f} s  {numbers}/{len(r.rows)} rows with a number")
    version = "full" if args.full else "short"
    print(f"reproduce ({version}): {total:.1f} s for {len(results)} entries -> {path}")


if __name__ == "__main__":
    main()
