"""Benchmark of the prediction loop (seed 3.2.2), with operating profiles and the locomotive.

Plain script::

    python bench/bench_predict.py [revolutions] [fmax_hz] [locomotive_revolutions] [--only LIST]

(``--only`` takes a comma list of ``wheelset``, ``operating``, ``locomotive``, ``sweep``):

1. ``wheelset``: one iteration of ``revolutions`` (default 1000: 3925 m at 70 km/h, seed
   3.3.4.2 / 3.3.7) with the Table 3-1 wheelset, perfect track, the measured-like OOR, local KTH
   50 x 50 on every output sample (5 kHz, both wheels), 0.3 s lead-in; target: <= 60 s, issue
   16: half of 49 s, using both cores;
2. ``operating``: the same iteration with the operating profile of
   config/operating_profile_example.yaml (speed change, Davis resistance, a curve, hardness
   variation; docs/decisions.md D52): its cost over the constant-speed loop;
3. ``locomotive``: one iteration of ``locomotive_revolutions`` (default 20) of
   config/locomotive.yaml (eight wheels), extrapolated to the issue's 10 iterations x 1000
   revolutions (the cost is linear in the samples; the lead-in is counted once per
   iteration); target <= 30 min on this 2-core machine;
4. ``sweep``: the OOR wear FRF by speed sweep to ``fmax_hz`` (default 500 Hz, 179 frequencies,
   C/5, 10 um); target: <= 2 min.

Every timing is given as wall time and as the process's CPU time (all threads), with the load
average (``os.getloadavg``) before and after: on the shared 2-core machine other jobs take CPU,
so the wall time is an upper bound and CPU / 2 the bound with both cores to ourselves. The
numba kernels are compiled (or loaded from the cache) by a short warm-up first.
"""

from __future__ import annotations

import os
import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numba

from polywear_ros.physics.dynamics import load_model
from polywear_ros.physics.oor.profile import load_oor_csv
from polywear_ros.programs.prediction.config import load_predict_config
from polywear_ros.programs.prediction.predict import run_prediction
from polywear_ros.programs.prediction.studies import default_sweep_frequencies, wear_frf_sweep

ROOT = Path(__file__).resolve().parents[1]
V70 = 70.0 / 3.6


def _timed(run: Callable[[], Any]) -> tuple[Any, float, float, str]:
    load0 = os.getloadavg()[0]
    t0, c0 = time.perf_counter(), time.process_time()
    out = run()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return out, wall, cpu, f"load {load0:.1f} -> {os.getloadavg()[0]:.1f}"


def _iteration(model: Any, oor: Any, revolutions: int, **options: Any) -> Any:
    return run_prediction(
        model,
        oor,
        iterations=1,
        speed_mps=V70,
        revolutions_per_iteration=revolutions,
        progress=False,
        **options,
    )


def main(argv: list[str]) -> int:
    only = {"wheelset", "operating", "locomotive", "sweep"}
    args = list(argv[1:])
    if "--only" in args:
        k = args.index("--only")
        only = set(args[k + 1].split(","))
        del args[k : k + 2]
    revolutions = int(args[0]) if len(args) > 0 else 1000
    fmax = float(args[1]) if len(args) > 1 else 500.0
    loco_revolutions = int(args[2]) if len(args) > 2 else 20
    model = load_model(ROOT / "config" / "wheelset_table3_1.yaml")
    oor = load_oor_csv(
        ROOT / "data" / "measured_oor_example.csv", spikes="remove", circumference_m=3.927
    )
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"numba threads {numba.get_num_threads()} ({numba.config.THREADING_LAYER}), "
        f"Python {platform.python_version()}"
    )
    _iteration(model, oor, 1, settling_s=0.05)  # warm-up
    samples = (revolutions * 3.927 / V70 + 0.3) * 5000.0
    if "wheelset" in only:
        res, wall, cpu, load = _timed(lambda: _iteration(model, oor, revolutions))
        print(
            f"wheelset: one iteration of {revolutions} revolutions "
            f"({revolutions * res.circumference_m:.0f} m at 70 km/h, {samples:.3g} samples x 2 "
            f"wheels, local KTH 50x50): wall {wall:.1f} s, CPU {cpu:.1f} s ({load}); "
            f"{2 * samples / cpu / 1e3:.1f} k contact samples per CPU s"
        )
    if "operating" in only:
        cfg = load_predict_config(ROOT / "config" / "operating_profile_example.yaml")
        _iteration(model, oor, 1, settling_s=0.05, operating=cfg.operating)  # warm-up
        res, wall, cpu, load = _timed(
            lambda: _iteration(model, oor, revolutions, operating=cfg.operating)
        )
        print(
            f"wheelset with config/operating_profile_example.yaml's profile, {revolutions} "
            f"revolutions: wall {wall:.1f} s, CPU {cpu:.1f} s ({load})"
        )
    if "locomotive" in only:
        loco = load_model(ROOT / "config" / "locomotive.yaml")
        _iteration(loco, oor, 1, settling_s=0.05)  # warm-up
        res, wall, cpu, load = _timed(lambda: _iteration(loco, oor, loco_revolutions))
        lead = 0.3 / (loco_revolutions * 3.927 / V70 + 0.3)
        per_rev = (1.0 - lead) / loco_revolutions
        full = 10 * (lead + 1000 * per_rev)  # in units of this run
        print(
            f"locomotive (8 wheels): one iteration of {loco_revolutions} revolutions: wall "
            f"{wall:.1f} s, CPU {cpu:.1f} s ({load}); extrapolated to 10 x 1000 revolutions: "
            f"wall {wall * full / 60:.1f} min, CPU {cpu * full / 60:.1f} min "
            f"(CPU / 2 = {cpu * full / 120:.1f} min with both cores free; target <= 30 min)"
        )
    if "sweep" in only:
        f = default_sweep_frequencies(fmax)
        wear_frf_sweep(model, "oor", f[:2], progress=False)  # warm-up
        _, wall, cpu, load = _timed(lambda: wear_frf_sweep(model, "oor", f, progress=None))
        print(
            f"wear FRF sweep to {fmax:g} Hz ({f.size} frequencies, OOR C/5, 10 um): "
            f"wall {wall:.1f} s, CPU {cpu:.1f} s ({load}) (target <= 120 s)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
