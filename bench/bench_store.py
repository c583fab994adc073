"""Benchmark of the condition store (issue 13): write and query rates, fleet report time.

Plain script (``source tools/env.sh && python bench/bench_store.py``); PostgreSQL is measured
when POLYWEAR_TEST_PG_URL names a server (``tools/test_services.sh python bench/bench_store.py``
starts a throw-away one), else skipped with a note.

1. Write: 20,000 estimate rows (40 order levels each) in batches of 200 (a bag's worth), one
   transaction per batch, rows per second; then the same rows again (all conflicts, nothing
   added), rows per second.
2. Query: one wheel's whole history (200 rows) read back, queries per second; and the forecast
   of every wheel of 100 vehicles (800 wheels) from its stored history.
3. ``polywear fleet report`` for 100 vehicles x 8 wheels x 25 runs (20,000 estimates; 800 PNGs
   and 101 pages), wall time, with the load average before and after (``os.getloadavg``).

Options: ``--report-only`` (only 3), ``--vehicles N`` (the report's fleet with
``--report-only``; else the 100 vehicles written in 1), ``--workers N`` (the report's drawing
processes, default 1).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import time
import uuid
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sqlalchemy import create_engine, text  # noqa: E402
from sqlalchemy.engine import make_url  # noqa: E402

from polywear_ros.io.store import EstimateRecord, open_store  # noqa: E402
from polywear_ros.programs.fleet.report import rank_wheels, write_fleet_report  # noqa: E402

WHEELS = tuple(f"{a}{s}" for a in range(1, 5) for s in "LR")


def _records(vehicles: int, runs: int) -> list[list[EstimateRecord]]:
    """One batch per (vehicle, run): 8 wheels, growing run-out."""
    batches = []
    for v in range(vehicles):
        for k in range(runs):
            batch = []
            for w, wheel in enumerate(WHEELS):
                r = 0.05e-3 * math.exp(2e-5 * 2500 * k * (1 + 0.1 * w))
                batch.append(
                    EstimateRecord(
                        vehicle_id=f"V{v:03d}",
                        wheel_id=wheel,
                        source=f"bag:run{k:03d}",
                        window_ns=1_700_000_000_000_000_000 + k * 86_400_000_000_000,
                        time_s=1.7e9 + k * 86_400,
                        odometer_km=100_000.0 + 2_500.0 * k,
                        runout_m=r,
                        dominant_order=19,
                        dominant_order_level_db=20 * math.log10(r / 2e-6),
                        order_levels_db=tuple(float(o) for o in range(40)),
                        level="OK",
                    )
                )
            batches.append(batch)
    return batches


def _write_query(url: str, label: str) -> None:
    batches = _records(100, 25)
    rows = sum(len(b) for b in batches)
    flat = [r for b in batches for r in b]
    groups = [flat[j : j + 200] for j in range(0, len(flat), 200)]
    with open_store(url) as store:
        t = time.perf_counter()
        added = sum(store.write_estimates(g) for g in groups)
        dt = time.perf_counter() - t
        assert added == rows
        t = time.perf_counter()
        again = sum(store.write_estimates(g) for g in groups)
        dt2 = time.perf_counter() - t
        assert again == 0
        t = time.perf_counter()
        n = 200
        for k in range(n):
            store.estimates(f"V{k % 100:03d}", WHEELS[k % 8])
        dq = time.perf_counter() - t
        t = time.perf_counter()
        ranked = rank_wheels(store, 0.2e-3)
        df = time.perf_counter() - t
    print(
        f"{label}: write {rows / dt:,.0f} rows/s ({len(groups)} transactions of 200); "
        f"re-write (all conflicts) {rows / dt2:,.0f} rows/s; one wheel's history "
        f"{n / dq:,.0f} queries/s; forecasts of {len(ranked)} wheels from the store {df:.2f} s"
    )


def _fresh_pg(server: str) -> tuple[str, str]:
    name = f"bench_{uuid.uuid4().hex[:8]}"
    admin = create_engine(server, isolation_level="AUTOCOMMIT")
    with admin.connect() as conn:
        conn.execute(text(f'CREATE DATABASE "{name}"'))
    admin.dispose()
    return make_url(server).set(database=name).render_as_string(hide_password=False), name


def _drop_pg(server: str, name: str) -> None:
    admin = create_engine(server, isolation_level="AUTOCOMMIT")
    with admin.connect() as conn:
        conn.execute(text(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)'))
    admin.dispose()


def main() -> None:
    """Run the benchmark (module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--report-only", action="store_true", help="only the fleet report")
    parser.add_argument("--vehicles", type=int, default=100, help="vehicles of the report")
    parser.add_argument("--workers", type=int, default=1, help="the report's processes")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        url = f"sqlite:///{Path(tmp) / 'bench.sqlite'}"
        if args.report_only:
            with open_store(url) as store:
                for batch in _records(args.vehicles, 25):
                    store.write_estimates(batch)
        else:
            _write_query(url, "SQLite")
        server = os.environ.get("POLYWEAR_TEST_PG_URL", "")
        if args.report_only:
            pass
        elif server:
            pg, name = _fresh_pg(server)
            try:
                _write_query(pg, "PostgreSQL")
            finally:
                _drop_pg(server, name)
        else:
            print("PostgreSQL: skipped (POLYWEAR_TEST_PG_URL unset; tools/test_services.sh)")
        with open_store(url) as store:
            load0 = os.getloadavg()[0]
            t = time.perf_counter()
            write_fleet_report(store, Path(tmp) / "report", limit_m=0.2e-3, workers=args.workers)
            dt = time.perf_counter() - t
            load1 = os.getloadavg()[0]
        figures = len(list((Path(tmp) / "report" / "img").glob("*.png")))
        print(
            f"fleet report, {figures // 8} vehicles x 8 wheels x 25 runs ({figures} PNGs), "
            f"{args.workers} process(es): {dt:.1f} s ({dt / figures:.3f} s per figure; "
            f"load average {load0:.1f} before, {load1:.1f} after)"
        )


if __name__ == "__main__":
    main()
