"""Sensitivity study of issue 12 item 2 (D39): inversion level error per +-30 % of a parameter.

Prints the largest level error (dB) and run-out error per parameter over orders 8-30 at
50, 70, 90 and 120 km/h, and writes docs/figures/frf_sensitivity.png.

Run: ``source tools/env.sh && python bench/bench_frf_sensitivity.py``
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from polywear_ros.physics.dynamics import load_model
from polywear_ros.programs.studies.frf_sensitivity import (
    SENSITIVITY_PARAMETERS,
    frf_sensitivity,
    plot_frf_sensitivity,
)

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    model = load_model(ROOT / "config" / "locomotive.yaml")
    t0 = time.perf_counter()
    res = frf_sensitivity(model)
    dt = time.perf_counter() - t0
    names = dict(SENSITIVITY_PARAMETERS)
    print(f"{'parameter':28s} {'max |e| dB':>10s} {'max run-out err':>15s}  per speed max|e| dB")
    for ip, key in enumerate(res.parameters):
        per_v = np.max(np.abs(res.error_db[ip]), axis=(0, 2))
        print(
            f"{key:28s} {res.max_abs_db()[ip]:10.2f} {res.max_runout_error()[ip] * 100:14.0f}%  "
            + " ".join(f"{x:5.2f}" for x in per_v)
            + f"   ({names[key]})"
        )
    print(f"speeds km/h: {np.round(res.speeds_mps * 3.6).tolist()}; {dt:.1f} s")
    out = plot_frf_sensitivity(res, ROOT / "docs" / "figures" / "frf_sensitivity.png")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
