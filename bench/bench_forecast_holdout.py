"""Held-out check of the distance-to-limit forecast interval (issue 13, D34, D47).

Plain script (``source tools/env.sh && python bench/bench_forecast_holdout.py``): the coverage
of the 90 % distance-to-limit interval on growth laws and seeds never used to choose the window
or to calibrate the growth-law interval (``polywear_ros/programs/studies/forecast_holdout.py``),
60 wheels per law, relative scatter 5 % and 10 %, the 10,000 km window: the interval of D47
(``growth_law``: calibrated on the training laws of ``programs/studies/forecast_training.py``)
against the one before it (``fit``: the exponential's parameter uncertainty); then the controls
(the forecast's own exponential and the acceptance fleet's law). ``--windows`` adds the window
sweep of D34 (``fit``). Prints the tables and the study's wall time.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from polywear_ros.programs.studies.forecast_holdout import (  # noqa: E402
    CONTROL_LAWS,
    coverage_table,
    format_table,
    pooled,
    table5_1_slowing_law,
)

WHEELS = 60


def _table(title: str, rows: list) -> None:  # type: ignore[type-arg]
    print(f"\n{title}")
    print(format_table(rows))
    keys = sorted({(r.noise, r.window_km) for r in rows})
    print("pooled:")
    print(format_table([pooled([r for r in rows if (r.noise, r.window_km) == k]) for k in keys]))


def main() -> None:
    """Print the held-out and control tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--windows", action="store_true", help="also the D34 window sweep")
    args = parser.parse_args()
    l0, rise, scale = table5_1_slowing_law()
    print(
        f"table5_1 law: L(x) = {l0:.2f} dB + {rise:.2f} dB (1 - exp(-x / {scale:,.0f} km)) "
        "(exact through Table 5-1: 12 dB at 0, 18.96 at 27,400, 49,800 km)"
    )
    for interval in ("fit", "growth_law"):
        t = time.perf_counter()
        rows = coverage_table(windows_km=(10_000.0,), wheels=WHEELS, interval=interval)
        dt = time.perf_counter() - t
        _table(f"held-out laws, {WHEELS} wheels each, 90 % interval '{interval}':", rows)
        print(f"held-out study ({interval}): {dt:.1f} s")
    if args.windows:
        windows = (5_000.0, 10_000.0, 20_000.0, math.inf)
        rows = coverage_table(windows_km=windows, wheels=WHEELS, interval="fit")
        _table("window sweep, interval 'fit' (D34):", rows)
    for interval in ("fit", "growth_law"):
        controls = coverage_table(
            laws=CONTROL_LAWS,
            windows_km=(10_000.0,),
            wheels=WHEELS,
            seed=13_500_013,
            interval=interval,
        )
        print(f"\ncontrols (not held out), 10,000 km window, '{interval}':")
        print(format_table(controls))


if __name__ == "__main__":
    main()
