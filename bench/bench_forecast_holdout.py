"""Held-out check of the forecast's 10,000 km window (issue 13, D34 "Held-out check").

Plain script (``source tools/env.sh && python bench/bench_forecast_holdout.py``): the coverage
of the 90 % distance-to-limit interval on growth laws and seeds never used to choose the window
(``polywear_ros/programs/studies/forecast_holdout.py``), 60 wheels per law, relative scatter 5 %
and 10 %, windows 5,000 / 10,000 / 20,000 km and the whole history; then the controls (the
forecast's own exponential and the acceptance fleet's law) at 10,000 km. Prints the tables and
the study's wall time.
"""

from __future__ import annotations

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

WINDOWS_KM = (5_000.0, 10_000.0, 20_000.0, math.inf)
WHEELS = 60


def main() -> None:
    """Print the held-out and control tables."""
    l0, rise, scale = table5_1_slowing_law()
    print(
        f"table5_1 law: L(x) = {l0:.2f} dB + {rise:.2f} dB (1 - exp(-x / {scale:,.0f} km)) "
        "(exact through Table 5-1: 12 dB at 0, 18.96 at 27,400, 22.74 at 49,800 km)"
    )
    t = time.perf_counter()
    rows = coverage_table(windows_km=WINDOWS_KM, wheels=WHEELS)
    dt = time.perf_counter() - t
    print(f"\nheld-out laws, {WHEELS} wheels each, 90 % interval, forecast_wheel:")
    print(format_table(rows))
    keys = sorted({(r.noise, r.window_km) for r in rows})
    overall = [pooled([r for r in rows if (r.noise, r.window_km) == k]) for k in keys]
    print("\nall held-out laws pooled:")
    print(format_table(overall))
    controls = coverage_table(
        laws=CONTROL_LAWS, windows_km=(10_000.0,), wheels=WHEELS, seed=13_500_013
    )
    print("\ncontrols (not held out), 10,000 km window:")
    print(format_table(controls))
    print(f"\nheld-out study: {dt:.1f} s")


if __name__ == "__main__":
    main()
