"""Benchmark of ``polywear ingest`` (issue 13): bags and hours of recording per minute.

Plain script (``source tools/env.sh && python bench/bench_ingest.py [--runs N] [--bag-s S]``):
a vehicle of the synthetic fleet (test/fleet_synth.py: 8 channels at 2 kHz, 70 km/h, the
analytic FRF, rotation from the exact speed) with ``--runs`` bags of ``--bag-s`` s, ingested into
a fresh SQLite store on a local Dask cluster of 1 and of 2 workers (the cluster started and
warmed up with one bag first, not timed), and serially in this process for reference. Prints
bags per minute and hours of recording per minute.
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

import fleet_synth as fs  # noqa: E402
import monitor_synth as ms  # noqa: E402

from polywear_ros.cli.fleet import ingest  # noqa: E402
from polywear_ros.programs.studies.sweep import local_cluster  # noqa: E402


def _rate(label: str, outcomes: list, seconds: float) -> None:
    ok = [o for o in outcomes if o.ok]
    assert len(ok) == len(outcomes), [o.reason for o in outcomes if not o.ok]
    hours = sum(o.duration_s for o in ok) / 3600.0
    print(
        f"{label}: {len(ok)} bags in {seconds:.1f} s: {len(ok) / seconds * 60:.0f} bags/min, "
        f"{hours / seconds * 60:.3f} h of recording/min"
    )


def main() -> None:
    """Run the benchmark (module docstring)."""
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=40)
    parser.add_argument("--bag-s", type=float, default=20.0)
    args = parser.parse_args()
    spec = fs.FleetSpec(vehicles=(0,), runs=args.runs + 1, bag_s=args.bag_s)
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        bags = fs.write_fleet(root, spec)["V01"]
        warm, timed = bags[:1], bags[1:]
        config = str(ms.monitor_config(root / "monitor.yaml", rotation_source="speed"))
        t = time.perf_counter()
        ingest(warm, "V01", store_url=root / "serial.sqlite", serial=True, config=config)
        t = time.perf_counter()
        out = ingest(timed, "V01", store_url=root / "serial.sqlite", serial=True, config=config)
        _rate("serial (this process)", out, time.perf_counter() - t)
        for workers in (1, 2):
            url = root / f"w{workers}.sqlite"
            with local_cluster(workers) as cluster:
                address = cluster.scheduler_address
                ingest(warm, "V01", store_url=url, scheduler=address, config=config)
                t = time.perf_counter()
                out = ingest(timed, "V01", store_url=url, scheduler=address, config=config)
                _rate(f"Dask, {workers} worker(s)", out, time.perf_counter() - t)


if __name__ == "__main__":
    main()
