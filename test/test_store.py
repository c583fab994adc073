"""The condition store (polywear_ros/io/store, D33) on SQLite and on a real PostgreSQL server.

Against independent facts: the migrated database against the schema metadata (Alembic's own
comparison), row counts against what was written, values read back against the records, the
atomicity of a transaction killed with SIGKILL (every batch all or nothing; every batch the writer
reported committed present), two processes writing one SQLite file at once.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from alembic.autogenerate import compare_metadata
from alembic.runtime.migration import MigrationContext
from sqlalchemy import create_engine
from store_fixtures import pg_url, store_url  # noqa: F401 - fixtures
from store_writer import batch

from polywear_ros.core.errors import InputError, StoreError
from polywear_ros.io.store import EstimateRecord, EventRecord, open_store
from polywear_ros.io.store.schema import METADATA

HERE = Path(__file__).resolve().parent


def _record(i: int, source: str = "bag:a", odometer_km: float | None = None) -> EstimateRecord:
    return EstimateRecord(
        vehicle_id="V1",
        wheel_id="2L",
        source=source,
        window_ns=i * 1_000_000_000,
        time_s=1.7e9 + i,
        odometer_km=1000.0 + 0.1 * i if odometer_km is None else odometer_km,
        runout_m=1e-4 + 1e-6 * i,
        dominant_order=19,
        dominant_order_level_db=20.0 + i,
        order_levels_db=(1.0, math.nan, 3.0),
        level="OK",
        speed_mps=19.4,
        speed_min_mps=19.0,
        speed_max_mps=19.8,
        effective_radius_m=0.6251,
        effective_radius_std_m=2e-5,
    )


def test_migrations_create_the_schema(store_url: str) -> None:  # noqa: F811
    open_store(store_url).close()
    engine = create_engine(store_url)
    with engine.connect() as conn:
        ctx = MigrationContext.configure(conn)
        assert ctx.get_current_revision() == "0001"
        assert compare_metadata(ctx, METADATA) == []
    engine.dispose()
    open_store(store_url).close()  # at head: opens again without migrating


def test_roundtrip_and_idempotent(store_url: str) -> None:  # noqa: F811
    records = [_record(i) for i in range(20)]
    with open_store(store_url) as store:
        assert store.write_estimates(records[:12]) == 12
        assert store.write_estimates(records) == 8
        assert store.write_estimates(records) == 0
        assert store.counts() == {"vehicles": 1, "estimates": 20, "events": 0}
        back = store.estimates("V1", "2L")
    assert [r.window_ns for r in back] == [r.window_ns for r in records]
    for got, want in zip(back, records, strict=True):
        for name in ("runout_m", "odometer_km", "effective_radius_m", "speed_min_mps"):
            assert getattr(got, name) == getattr(want, name)
        assert got.order_levels_db[0] == 1.0
        assert math.isnan(got.order_levels_db[1])
        assert math.isnan(got.runout_low_m)


def test_events_idempotent_and_unknown_vehicle(store_url: str) -> None:  # noqa: F811
    with open_store(store_url) as store:
        store.write_estimates([_record(0)])
        ev = EventRecord("V1", "2L", "reprofile", 1000.5, 1.7e9 + 1, measured_runout_m=2e-5)
        assert store.add_event(ev, known_vehicle=True)
        assert not store.add_event(ev, known_vehicle=True)
        with pytest.raises(InputError, match="vehicle: got 'V9'"):
            store.add_event(EventRecord("V9", "2L", "reprofile", 1.0, 1.0), known_vehicle=True)
        with pytest.raises(InputError, match="kind"):
            store.add_event(EventRecord("V1", "2L", "oops", 1.0, 1.0))
        got = store.events("V1")
        assert len(got) == 1
        assert got[0].measured_runout_m == 2e-5
        assert store.vehicles() == ["V1"]


def test_odometer_going_backwards_writes_nothing(store_url: str) -> None:  # noqa: F811
    with open_store(store_url) as store:
        assert store.write_estimates([_record(i) for i in range(10)]) == 10
        # a later bag whose odometer starts below the stored one
        late = [_record(20 + i, "bag:b", odometer_km=500.0 + i) for i in range(5)]
        with pytest.raises(InputError, match="odometer goes backwards"):
            store.write_estimates(late)
        # within one batch
        bad = [_record(30, "bag:c", 2000.0), _record(31, "bag:c", 1999.0)]
        with pytest.raises(InputError, match="odometer goes backwards"):
            store.write_estimates(bad)
        assert store.counts()["estimates"] == 10
        assert set(store.sources()) == {"bag:a"}


def test_unreachable_and_bad_urls(tmp_path: Path) -> None:
    with pytest.raises(StoreError, match=r"127\.0\.0\.1:1/x: cannot be opened") as err:
        open_store("postgresql://u:secret@127.0.0.1:1/x")
    assert "secret" not in str(err.value)
    assert "\n" not in str(err.value)
    with pytest.raises(StoreError, match="expected sqlite or postgresql"):
        open_store("mysql://h/db")
    with pytest.raises(StoreError, match="does not exist"):
        open_store(tmp_path / "missing" / "s.sqlite")


def _kill_writer(url: str, prefix: str, rows: int, after_s: float) -> int:
    """Start store_writer.py, SIGKILL it after ``after_s``; the last batch reported committed."""
    env = dict(os.environ, PYTHONPATH=f"{HERE}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    proc = subprocess.Popen(
        [sys.executable, str(HERE / "store_writer.py"), url, prefix, str(rows)],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    assert proc.stdout is not None
    first = proc.stdout.readline()  # the first commit: the writer is in its loop
    assert first.startswith("committed"), first
    time.sleep(after_s)
    proc.send_signal(signal.SIGKILL)
    out, _ = proc.communicate(timeout=30)
    lines = [first, *out.splitlines()]
    return max(int(line.split()[1]) for line in lines if line.startswith("committed"))


def test_kill_minus_nine_mid_write(store_url: str) -> None:  # noqa: F811
    rows = 400
    last = _kill_writer(store_url, "K1", rows, 0.7)
    with open_store(store_url) as store:
        per_source = store.sources("K1")
        # a batch is all or nothing; every batch reported committed is there
        assert all(n == rows for n in per_source.values()), per_source
        assert {f"bag:K1-{k}" for k in range(last + 1)} <= set(per_source)
        assert len(per_source) <= last + 2
        # the store is usable after the crash and the writer's rows are intact
        assert store.write_estimates(batch("K1", last + 5, rows)) == rows


def test_two_processes_write_one_sqlite_file(tmp_path: Path) -> None:
    url = f"sqlite:///{tmp_path / 'shared.sqlite'}"
    env = dict(os.environ, PYTHONPATH=f"{HERE}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    code = (
        "import sys; from store_writer import batch; from polywear_ros.io.store import open_store\n"
        "s = open_store(sys.argv[1])\n"
        "print(sum(s.write_estimates(batch(sys.argv[2], k, 50)) for k in range(20)))\n"
    )
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", code, url, prefix], stdout=subprocess.PIPE, text=True, env=env
        )
        for prefix in ("A", "B")
    ]
    outs = [p.communicate(timeout=120)[0].strip() for p in procs]
    assert [p.returncode for p in procs] == [0, 0]
    assert outs == ["1000", "1000"]
    with open_store(url) as store:
        assert store.counts()["estimates"] == 2000
        assert store.vehicles() == ["A", "B"]
