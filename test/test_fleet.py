"""Issue 13 acceptance: a synthetic fleet ingested on Dask into SQLite and PostgreSQL (D33-D35).

The fleet (test/fleet_synth.py): wheels whose run-out grows by a documented power law (not the
forecast's exponential), re-profilings recorded and unrecorded, sensor faults. Checked against
the generator's truth: both stores hold the same rows; re-ingesting adds none; the odometer at
which each growing wheel truly reaches the 0.2 mm limit lies inside the forecast interval made
from the runs before it for >= 90 % of the wheels; the unrecorded re-profiling is detected
between the two runs around it; the recorded one restarts the forecast; the frozen channel gives
no estimate. The make-test fleet is 10 vehicles x 20 runs with the axle boxes of axles 1 and 2
only (fleet_synth.REDUCED: every growing wheel, re-profiling and fault); the full one (all
four axles) runs with POLYWEAR_SLOW=1 (and in bench/bench_ingest.py).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import fleet_synth as fs
import monitor_synth as ms
import pytest
from store_fixtures import drop_pg_database, fresh_pg_database

from polywear_ros.cli.fleet import ingest, reprofile
from polywear_ros.io.store import open_store
from polywear_ros.programs.fleet.history import forecast_wheel, since_last_reprofiling
from polywear_ros.programs.studies.sweep import local_cluster


@pytest.fixture(scope="module")
def cluster() -> Iterator[str]:
    """One local Dask cluster of 2 workers for the module."""
    with local_cluster(2) as c:
        yield c.scheduler_address


def _ingest_fleet(
    root: Path, spec: fs.FleetSpec, url: str, scheduler: str, config: Path
) -> list[Any]:
    outcomes = []
    for v in spec.vehicles:
        vid = fs.vehicle_id(v)
        bags = sorted((root / vid).iterdir())
        if v + 1 != fs.REPROFILED_RECORDED:
            outcomes += ingest(bags, vid, store_url=url, scheduler=scheduler, config=str(config))
            continue
        # the depot records the re-profiling between the runs before and after it
        kw: dict[str, Any] = {"store_url": url, "scheduler": scheduler, "config": str(config)}
        outcomes += ingest(bags[: fs.REPROFILE_RUN], vid, **kw)
        km = fs.reprofile_km(v, "2L")
        assert km is not None
        reprofile(vid, "2L", km, store_url=url, date="2026-06-01")
        outcomes += ingest(bags[fs.REPROFILE_RUN :], vid, **kw)
    return outcomes


def _content(url: str) -> tuple[list[Any], list[Any]]:
    with open_store(url) as store:
        est = [
            (
                r.vehicle_id,
                r.wheel_id,
                r.source,
                r.window_ns,
                round(r.odometer_km, 6),
                r.runout_m,
                r.dominant_order,
                r.level,
            )
            for r in store.estimates()
        ]
        ev = [
            (e.vehicle_id, e.wheel_id, e.kind, round(e.odometer_km, 6), e.source, e.level)
            for e in store.events()
        ]
    return est, ev


@pytest.fixture(scope="module")
def fleet(tmp_path_factory: pytest.TempPathFactory, cluster: str) -> Iterator[dict[str, Any]]:
    """The reduced fleet written, ingested into SQLite and into a PostgreSQL database."""
    yield from _fleet(tmp_path_factory, cluster, fs.REDUCED)


def _fleet(
    tmp_path_factory: pytest.TempPathFactory, cluster: str, spec: fs.FleetSpec
) -> Iterator[dict[str, Any]]:
    root = tmp_path_factory.mktemp("fleet")
    fs.write_fleet(root, spec)
    # the bags' speed and radius are exact: the rolling angle from them (rotation_source speed)
    config = ms.monitor_config(root / "monitor.yaml", rotation_source="speed")
    sqlite_url = f"sqlite:///{root / 'fleet.sqlite'}"
    pg_url, pg_name = fresh_pg_database()
    try:
        out_sqlite = _ingest_fleet(root, spec, sqlite_url, cluster, config)
        out_pg = _ingest_fleet(root, spec, pg_url, cluster, config)
        yield {
            "root": root,
            "spec": spec,
            "config": config,
            "sqlite": sqlite_url,
            "pg": pg_url,
            "outcomes": (out_sqlite, out_pg),
        }
    finally:
        drop_pg_database(pg_name)


def test_every_bag_ingested_and_both_stores_equal(fleet: dict[str, Any]) -> None:
    spec = fleet["spec"]
    for outcomes in fleet["outcomes"]:
        assert len(outcomes) == len(spec.vehicles) * spec.runs
        assert all(o.ok for o in outcomes), [o.reason for o in outcomes if not o.ok]
    est_sqlite, ev_sqlite = _content(fleet["sqlite"])
    est_pg, ev_pg = _content(fleet["pg"])
    assert est_sqlite == est_pg
    assert ev_sqlite == ev_pg
    # every wheel of every run, less the frozen channel's three runs
    frozen = 3 if fs.FROZEN_VEHICLE - 1 in spec.vehicles else 0
    assert len(est_sqlite) == len(spec.vehicles) * spec.runs * 2 * spec.axles - frozen


def test_reingest_adds_no_rows(fleet: dict[str, Any], cluster: str) -> None:
    for url in (fleet["sqlite"], fleet["pg"]):
        with open_store(url) as store:
            before = store.counts()
        v = fleet["spec"].vehicles[0]
        again = ingest(
            [fleet["root"] / fs.vehicle_id(v)],
            fs.vehicle_id(v),
            store_url=url,
            scheduler=cluster,
            config=str(fleet["config"]),
        )
        assert all(o.ok and o.estimates > 0 and o.added == 0 for o in again)
        with open_store(url) as store:
            assert store.counts() == before


def test_forecast_interval_holds_the_true_limit(fleet: dict[str, Any]) -> None:
    covered, wheels = _coverage(fleet)
    assert len(wheels) >= 16
    assert covered / len(wheels) >= 0.9, wheels


def _coverage(fleet: dict[str, Any]) -> tuple[int, list[tuple[str, str, float, float, float]]]:
    wheels = []
    covered = 0
    with open_store(fleet["sqlite"]) as store:
        for v in fleet["spec"].vehicles:
            for wheel in ms.POLYGON_WHEELS:
                truth = fs.true_limit_odometer_km(v, wheel)
                rp = fs.reprofile_km(v, wheel)
                if rp is not None and rp < truth:
                    continue  # re-profiled before it reached the limit
                est = store.estimates(fs.vehicle_id(v), wheel)
                before = [r for r in est if r.odometer_km < truth]
                if len(before) == len(est):
                    continue  # does not reach the limit within the fleet's runs
                fc = forecast_wheel(before, store.events(fs.vehicle_id(v), wheel), fs.LIMIT_M)
                lo, hi = fc.last_km + fc.lower_km, fc.last_km + fc.upper_km
                covered += bool(lo <= truth <= hi)
                wheels.append((fs.vehicle_id(v), wheel, truth, lo, hi))
    return covered, wheels


def test_reprofilings_recorded_and_detected(fleet: dict[str, Any]) -> None:
    with open_store(fleet["sqlite"]) as store:
        # recorded: the forecast restarts there
        v = fs.REPROFILED_RECORDED - 1
        vid = fs.vehicle_id(v)
        km = fs.reprofile_km(v, "2L")
        assert km is not None
        events = store.events(vid, "2L")
        assert [e.odometer_km for e in events if e.kind == "reprofile"] == [km]
        assert not [e for e in events if e.kind == "detected"]  # explained by the record
        estimates = store.estimates(vid, "2L")
        fc = forecast_wheel(estimates, events, fs.LIMIT_M)
        assert fc.since_km == km
        after = since_last_reprofiling(estimates, events)
        assert len(after) == fleet["spec"].runs - fs.REPROFILE_RUN
        assert fc.n_points == 5  # the last 10,000 km: runs 2,500 km apart
        # the new profile's run-out (within 5 % of the truth), not the worn one
        truth0 = fs.true_runout_m(v, "2L", after[0].odometer_km)
        assert abs(after[0].runout_m / truth0 - 1.0) < 0.05
        assert 0.0 < fc.distance_to_limit_km < math.inf
        # not recorded: detected at the first run after it
        v = fs.REPROFILED_DETECTED - 1
        vid = fs.vehicle_id(v)
        km = fs.reprofile_km(v, "2L")
        assert km is not None
        detected = store.events(vid, "2L", kinds=("detected",))
        assert len(detected) == 1
        assert km < detected[0].odometer_km < km + fs.RUN_KM
        # other wheels: no re-profiling detected from their scatter
        assert len(store.events(kinds=("detected",))) == 1
        # alert changes are stored: the growing wheels leave OK
        alerts = store.events(vid, "2R", kinds=("alert",))
        assert alerts[0].level == "OK"
        assert len(alerts) >= 2


def test_frozen_channel_gives_no_estimate(fleet: dict[str, Any]) -> None:
    v = fs.FROZEN_VEHICLE - 1
    with open_store(fleet["sqlite"]) as store:
        sources = {r.source for r in store.estimates(fs.vehicle_id(v), "1L")}
        spiky = store.estimates(fs.vehicle_id(fs.SPIKY_VEHICLE - 1), "2R")
    assert sources == {f"bag:run{k:02d}" for k in range(20) if not 4 <= k <= 6}
    # the spikes are repaired: the run-out stays within 5 % of the truth in those runs
    for r in spiky:
        truth = fs.true_runout_m(fs.SPIKY_VEHICLE - 1, "2R", r.odometer_km)
        assert abs(r.runout_m / truth - 1.0) < 0.05


@pytest.mark.slow
def test_full_fleet(tmp_path_factory: pytest.TempPathFactory, cluster: str) -> None:
    """The full 10 x 20 fleet: the same checks (POLYWEAR_SLOW=1)."""
    gen = _fleet(tmp_path_factory, cluster, fs.FleetSpec())
    fleet = next(gen)
    try:
        test_every_bag_ingested_and_both_stores_equal(fleet)
        covered, wheels = _coverage(fleet)
        assert covered / len(wheels) >= 0.9, wheels
        assert not math.isnan(covered)
    finally:
        gen.close()


def test_kill_minus_nine_of_an_ingest_worker(
    fleet: dict[str, Any], cluster: str, tmp_path: Path
) -> None:
    """SIGKILL of a Dask worker mid-ingest: the bags it held run again, nothing is doubled."""
    import os
    import signal
    import threading
    import time

    from distributed import Client

    url = f"sqlite:///{tmp_path / 'killed.sqlite'}"
    vid = fs.vehicle_id(fleet["spec"].vehicles[0])
    bags = sorted((fleet["root"] / vid).iterdir())
    result: dict[str, Any] = {}

    def run() -> None:
        result["outcomes"] = ingest(
            bags, vid, store_url=url, scheduler=cluster, config=str(fleet["config"])
        )

    with Client(cluster, set_as_default=False) as client:
        pids = client.run(os.getpid)
    thread = threading.Thread(target=run)
    thread.start()
    deadline = time.monotonic() + 60
    while True:  # kill a worker once some bags are stored and others are not yet
        assert time.monotonic() < deadline
        if Path(url.removeprefix("sqlite:///")).exists():
            with open_store(url) as store:
                if len(store.sources()) >= 3:
                    break
        time.sleep(0.02)
    with open_store(url) as store:
        stored_before = store.sources()
    os.kill(next(iter(pids.values())), signal.SIGKILL)
    thread.join(timeout=120)
    assert not thread.is_alive()
    assert all(o.ok for o in result["outcomes"]), [o.reason for o in result["outcomes"]]
    with open_store(url) as store:
        after = store.sources()
        got = store.estimates(vid)
    # nothing committed before the kill is lost; every bag whole; the same rows as a clean run
    assert all(after[s] == n for s, n in stored_before.items())
    with open_store(fleet["sqlite"]) as store:
        clean = store.estimates(vid)
    assert [(r.source, r.wheel_id, r.window_ns, r.runout_m) for r in got] == [
        (r.source, r.wheel_id, r.window_ns, r.runout_m) for r in clean
    ]
