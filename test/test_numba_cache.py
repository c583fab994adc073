"""Numba on-disk cache: a second process loads the locomotive's kernels instead of compiling.

Two fresh interpreters share one new NUMBA_CACHE_DIR. The first compiles and saves the
locomotive's run entry point and right-hand side during its first ``simulate()``; the second
does the same run and must find both in the cache (dispatcher statistics: hits, no misses).
Each child also prints its time to the first ``simulate()`` (not asserted: wall-clock limits are
not tested here; the figure is for the reader of ``pytest -s``).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

CHILD = """
import json, time
begin = time.perf_counter()
from polywear_ros.physics.dynamics import load_model, simulate
from polywear_ros.physics.dynamics.models import locomotive
model = load_model({config!r})
result = simulate(model, 20.0, 1.0)
elapsed = time.perf_counter() - begin
stats = {{
    name: {{
        "hits": sum(kernel.stats.cache_hits.values()),
        "misses": sum(kernel.stats.cache_misses.values()),
    }}
    for name, kernel in (("run", model.run), ("rhs", model.rhs))
}}
print(json.dumps({{
    "stats": stats,
    "samples": len(result.time_s),
    "seconds": elapsed,
    "same_kernels": model.run is locomotive.run and model.rhs is locomotive.rhs,
}}))
"""


def _first_simulate(cache_dir: Path) -> dict[str, object]:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache_dir)}
    code = CHILD.format(config=str(ROOT / "config" / "locomotive.yaml"))
    command = [sys.executable, "-c", code]
    done = subprocess.run(command, env=env, capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.timeout(300)  # two interpreters, one compiling the locomotive (~5 s)
def test_second_process_loads_the_locomotive_kernels_from_the_cache(tmp_path: Path) -> None:
    cache = tmp_path / "numba"
    first = _first_simulate(cache)
    second = _first_simulate(cache)
    print(f"time to first simulate(): {first['seconds']:.2f} s, then {second['seconds']:.2f} s")
    assert first["same_kernels"]
    assert second["samples"] == first["samples"] == 251
    for name in ("run", "rhs"):
        assert first["stats"][name] == {"hits": 0, "misses": 1}, (name, first["stats"])
        assert second["stats"][name]["hits"] >= 1, (name, second["stats"])
        assert second["stats"][name]["misses"] == 0, (name, second["stats"])
    assert any(cache.rglob("*locomotive*.nbi")), "no index file of the locomotive module"
