"""The monitor's kernel warm-up covers what the pipeline calls (programs/monitoring/warmup.py).

Independent check: a fresh interpreter warms the kernels, then runs the whole pipeline
(``analyze_bag`` on the demo bag); any kernel that had to compile another signature during
the run is a gap in the warm-up, which would have cost the node its compile time on its
first block. A fresh process, because kernels already used by other tests in this process
would hide the gap.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

_SCRIPT = r"""
import json, numba
from polywear_ros.programs.monitoring.warmup import BLOCK_PATH_SIGNATURES, warm_up_kernels
from polywear_ros.programs.monitoring import estimate, faults, rotation

def signatures():
    out = {}
    for mod in (estimate, faults, rotation):
        short = mod.__name__.rsplit(".", 1)[-1]
        for name, obj in vars(mod).items():
            if isinstance(obj, numba.core.registry.CPUDispatcher):
                out[f"{short}.{name}"] = sorted(str(s) for s in obj.signatures)
    return out

before = signatures()
count = warm_up_kernels()
warm = signatures()
from polywear_ros.cli.analyze import analyze_bag, load_monitor_config
result = analyze_bag(BAG, load_monitor_config(None))
after = signatures()
listed = [f"{m}.{n}" for m, n in BLOCK_PATH_SIGNATURES]
print(json.dumps({"count": count, "before": before, "warm": warm, "after": after,
                  "updates": len(result.updates), "listed": listed}))
"""


@pytest.mark.timeout(600)
def test_warm_up_leaves_nothing_to_compile_in_a_pipeline_run() -> None:
    bag = ROOT / "data" / "demo_bag"
    script = _SCRIPT.replace("BAG", repr(str(bag)))
    proc = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=False, cwd=ROOT
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert out["count"] == len(out["listed"])
    assert out["updates"] > 0  # the pipeline did estimate, so the kernels ran
    assert all(not sigs for sigs in out["before"].values())  # a fresh process
    for name in out["listed"]:
        assert len(out["warm"][name]) == 1, (name, out["warm"][name])
    # nothing new was compiled by the run: every signature it needed was warmed
    assert out["after"] == out["warm"]
