"""FRF calibration acceptance table and calibration time per bag (issue 12 item 2, D40).

Runs the 20 acceptance scenarios of test/test_monitoring_calibration.py (seed 20261218:
track stiffness/damping and primary suspension each within +-30 % of config/locomotive.yaml,
ISO 3095 + 0..10 dB roughness, 50-120 km/h, polygons of orders 8-30 at 0.1-0.4 mm) and prints
the errors without calibration, with it and with the exact generating model, the identified
track stiffness's error and the calibration's wall time per bag.

Run: ``source tools/env.sh && python bench/bench_calibration.py [n_scenarios]``
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from polywear_ros.programs.studies.calibration_study import (
    draw_scenarios,
    format_outcomes,
    run_scenario,
)

ROOT = Path(__file__).resolve().parents[1]
ACCEPTANCE_SEED = 20261218


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 20
    t0 = time.perf_counter()
    model = ROOT / "config" / "locomotive.yaml"
    with tempfile.TemporaryDirectory() as work:
        outcomes = [
            run_scenario(sc, model_path=model, workdir=work)
            for sc in draw_scenarios(20, ACCEPTANCE_SEED, prefix="a")[:n]
        ]
    print(format_outcomes(outcomes))
    cal = np.array([o.calibration_s for o in outcomes])
    dur = np.array([o.scenario.duration_s for o in outcomes])
    run_c = np.array([o.calibrated.runout_error for o in outcomes])
    run_n = np.array([o.nominal.runout_error for o in outcomes])
    kz = np.array([abs(o.kz_error) for o in outcomes])
    print(
        f"calibration time per bag: median {np.median(cal):.1f} s (range {cal.min():.1f}-"
        f"{cal.max():.1f} s) for {dur.min():.1f}-{dur.max():.1f} s of 8-channel data"
    )
    print(
        f"run-out error: nominal median {np.median(run_n):.1%} max {run_n.max():.1%}; "
        f"calibrated median {np.median(run_c):.1%} max {run_c.max():.1%}; "
        f"|kz error| max {kz.max():.1%}; total {time.perf_counter() - t0:.0f} s"
    )


if __name__ == "__main__":
    main()
