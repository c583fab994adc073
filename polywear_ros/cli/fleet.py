"""``polywear ingest``, ``polywear reprofile`` and ``polywear fleet report`` (issue 13, D33-D36).

``ingest <bags or folders...> --vehicle V [--store URL] [--scheduler tcp://host:port]``: every
bag is analysed as ``polywear analyze`` does (:func:`~polywear_ros.cli.analyze.analyze_bag`,
every window's update kept) in a Dask task (a LocalCluster of ``--workers`` processes by
default, an existing scheduler with ``--scheduler``; :func:`~polywear_ros.programs.studies.
sweep.run_sweep`), and the task writes the bag's estimates to the store in one transaction
(idempotent: a bag ingested again adds nothing). The odometer of an estimate is the bag's
odometer start plus the blocks' ``distance_m``; the start is the bag's rosbag2 metadata
``custom_data`` key ``polywear.odometer_start_km`` (metadata.yaml), or ``--odometer-start-km``
for a single bag (it overrides the metadata). A folder argument that is not a bag is searched
for bags (folders with a metadata.yaml). A bag that fails is reported on stderr with its reason
(one line) and skipped; the others go on; the exit code is then 2. At the end: the re-profilings
that the run-out drop shows (``detected`` events) and the alert changes are stored, and a
summary table is printed.

``reprofile --vehicle V --wheel 2L --odometer-km X [--measured-oor file.csv] [--date ISO]``:
records a re-profiling (the forecast restarts there); the measured OOR after it (a CSV of one
turn, :func:`~polywear_ros.physics.oor.profile.load_oor_csv` in um over degrees) gives the
stored run-out and order levels. An unknown vehicle, or an odometer before the wheel's latest
re-profiling, is refused.

``fleet report [--store URL] --out DIR``: :func:`~polywear_ros.programs.fleet.report.
write_fleet_report`.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, TextIO

import numpy as np
import yaml

from polywear_ros.core.errors import InputError
from polywear_ros.core.paths import share_dir
from polywear_ros.io.bags import bag_info
from polywear_ros.io.store import EventRecord, open_store
from polywear_ros.programs.fleet.history import detect_reprofilings, last_reprofiling_km
from polywear_ros.programs.fleet.records import alert_events, estimate_record

__all__ = [
    "ODOMETER_KEY",
    "BagOutcome",
    "bag_odometer_start_km",
    "find_bags",
    "format_summary",
    "ingest",
    "ingest_task",
    "reprofile",
    "run_ingest",
]

#: The rosbag2 metadata ``custom_data`` key of a bag's odometer start, km.
ODOMETER_KEY = "polywear.odometer_start_km"


@dataclass(frozen=True)
class BagOutcome:
    """What ingesting one bag gave.

    Attributes:
        bag: The bag path.
        ok: Analysed and stored.
        reason: Why it failed ("" when ok).
        estimates: Estimates the analysis gave.
        added: Rows added to the store (0 when the bag was ingested before).
        wheels: Wheels with an estimate.
        duration_s: Recorded time of the bag, s.
        odometer_start_km: The bag's odometer start, km (NaN when unknown).
        odometer_end_km: Odometer of its last estimate, km (NaN when none).
        rejected: Blocks or channels the analysis rejected.
    """

    bag: str
    ok: bool
    reason: str = ""
    estimates: int = 0
    added: int = 0
    wheels: int = 0
    duration_s: float = 0.0
    odometer_start_km: float = math.nan
    odometer_end_km: float = math.nan
    rejected: int = 0


def _is_bag_folder(path: Path) -> bool:
    return path.is_dir() and (path / "metadata.yaml").is_file()


def find_bags(paths: Sequence[str | Path]) -> list[Path]:
    """The bags of the arguments: bag folders and files as given, other folders searched.

    Args:
        paths: Bags (folders or storage files) or folders holding bags.

    Returns:
        The bags, in argument order (a searched folder's bags sorted by path).

    Raises:
        InputError: A path that does not exist, or a folder without any bag.
    """
    out: list[Path] = []
    for p in map(Path, paths):
        if not p.exists():
            raise InputError("bags", str(p), "an existing bag, storage file or folder of bags")
        if p.is_dir() and not _is_bag_folder(p):
            found = sorted(m.parent for m in p.rglob("metadata.yaml"))
            if not found:
                raise InputError("bags", str(p), "a bag or a folder holding bags (metadata.yaml)")
            out.extend(found)
        else:
            out.append(p)
    return out


def bag_odometer_start_km(bag: str | Path, override_km: float | None = None) -> float:
    """The odometer at the bag's distance 0, km (module docstring).

    Args:
        bag: The bag.
        override_km: ``--odometer-start-km`` (wins over the metadata).

    Returns:
        The odometer start, km.

    Raises:
        InputError: Neither given, or not a number >= 0.
    """
    if override_km is not None:
        value: Any = override_km
    else:
        path = Path(bag)
        meta = (path if path.is_dir() else path.parent) / "metadata.yaml"
        custom: dict[str, Any] = {}
        if meta.is_file():
            try:
                doc = yaml.safe_load(meta.read_text()) or {}
            except (OSError, yaml.YAMLError) as exc:
                raise InputError(f"{bag}: metadata.yaml", str(exc), "readable YAML") from exc
            custom = (doc.get("rosbag2_bagfile_information") or {}).get("custom_data") or {}
        if ODOMETER_KEY not in custom:
            raise InputError(
                f"{bag}: odometer start",
                "none",
                f"metadata custom_data {ODOMETER_KEY!r} or --odometer-start-km",
            )
        value = custom[ODOMETER_KEY]
    try:
        km = float(value)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{bag}: odometer start", value, "a number of km >= 0") from exc
    if not (math.isfinite(km) and km >= 0.0):
        raise InputError(f"{bag}: odometer start", value, "a number of km >= 0")
    return km


def ingest_task(parameters: dict[str, Any], seed: int) -> BagOutcome:
    """Analyse one bag and store its estimates (the Dask task of :func:`ingest`).

    Args:
        parameters: ``bag``, ``vehicle``, ``store`` (URL), ``config`` (monitor parameter file or
            ""), ``limits`` ("" none), ``odometer_start_km`` (< 0: from the metadata).
        seed: Unused (the analysis is deterministic).

    Returns:
        :class:`BagOutcome` (a failure is an outcome with its reason, not an exception).
    """
    from polywear_ros.cli.analyze import analyze_bag, load_monitor_config

    del seed
    bag = str(parameters["bag"])
    start = float(parameters["odometer_start_km"])
    try:
        start_km = bag_odometer_start_km(bag, None if start < 0.0 else start)
        duration = bag_info(bag, verify=False).duration_s
        config = load_monitor_config(parameters["config"] or None, parameters["limits"] or None)
        result = analyze_bag(bag, config)
        source = f"bag:{Path(bag).name}"
        records = [
            estimate_record(u, str(parameters["vehicle"]), source, start_km)
            for u in result.updates
            if math.isfinite(u.distance_m)
        ]
        with open_store(parameters["store"], upgrade=False) as store:
            added = store.write_estimates(records)
    except Exception as exc:  # a failing bag is reported and skipped, never fatal
        text = str(exc).splitlines()[0] if str(exc) else ""
        return BagOutcome(bag, False, f"{type(exc).__name__}: {text}")
    return BagOutcome(
        bag,
        True,
        estimates=len(records),
        added=added,
        wheels=len({r.wheel_id for r in records}),
        duration_s=duration,
        odometer_start_km=start_km,
        odometer_end_km=max((r.odometer_km for r in records), default=math.nan),
        rejected=len(result.rejected),
    )


def ingest(
    bags: Sequence[str | Path],
    vehicle: str,
    *,
    store_url: str | None = None,
    scheduler: str | None = None,
    n_workers: int = 2,
    serial: bool = False,
    config: str | None = None,
    limits: str | None = None,
    odometer_start_km: float | None = None,
    drop_fraction: float = 0.5,
    progress: bool = True,
) -> list[BagOutcome]:
    """Ingest bags into the store on Dask (module docstring).

    Args:
        bags: Bags or folders of bags.
        vehicle: The vehicle id.
        store_url: The store (default :data:`~polywear_ros.io.store.DEFAULT_STORE_URL`).
        scheduler: An existing Dask scheduler (``tcp://host:port``), or None for a LocalCluster.
        n_workers: Worker processes of the LocalCluster.
        serial: Run in this process (no Dask).
        config: ``monitor`` parameter file (default: the defaults).
        limits: Order/speed limits file.
        odometer_start_km: The odometer start of a single bag (overrides its metadata).
        drop_fraction: The detected re-profiling rule (:func:`detect_reprofilings`).
        progress: Show the progress bar (on a terminal).

    Returns:
        One :class:`BagOutcome` per bag, in argument order.

    Raises:
        InputError: No bag, a missing path, ``--odometer-start-km`` with several bags.
        StoreError: The store cannot be opened (before anything is analysed).
        SweepError: The cluster cannot be started or reached.
    """
    from polywear_ros.programs.studies.sweep import make_tasks, run_sweep

    paths = find_bags(bags)
    if not paths:
        raise InputError("bags", "none", "at least one bag")
    if odometer_start_km is not None and len(paths) > 1:
        raise InputError(
            "--odometer-start-km", odometer_start_km, f"one bag (got {len(paths)}: use metadata)"
        )
    with open_store(store_url) as store:  # creates/migrates; fails here when unreachable
        store.add_vehicle(vehicle)
        url = store.url
    tasks = make_tasks(
        [
            {
                "bag": str(p.resolve()),
                "vehicle": vehicle,
                "store": url,
                "config": str(Path(config).resolve()) if config else "",
                "limits": str(Path(limits).resolve()) if limits else "",
                "odometer_start_km": (
                    -1.0 if odometer_start_km is None else float(odometer_start_km)
                ),
            }
            for p in paths
        ]
    )
    outcomes = run_sweep(
        ingest_task,
        tasks,
        scheduler=scheduler,
        n_workers=n_workers,
        serial=serial,
        progress=progress,
        label="ingest",
        unit="bag",
    )
    with open_store(url, upgrade=False) as store:
        update_events(store, vehicle, drop_fraction=drop_fraction)
    return list(outcomes)


def update_events(store: Any, vehicle: str, *, drop_fraction: float = 0.5) -> int:
    """Store the detected re-profilings and the alert changes of a vehicle's wheels.

    Args:
        store: The open store.
        vehicle: The vehicle.
        drop_fraction: The detected re-profiling rule.

    Returns:
        Events added.
    """
    added = 0
    for wheel in store.wheels(vehicle):
        estimates = store.estimates(vehicle, wheel)
        events = store.events(vehicle, wheel)
        for ev in detect_reprofilings(estimates, events, drop_fraction=drop_fraction):
            added += store.add_event(ev)
        for ev in alert_events(estimates):
            added += store.add_event(ev)
    return added


def format_summary(outcomes: Sequence[BagOutcome]) -> str:
    """The summary table of an ingest (km, h; failed bags with their reason)."""
    head = (
        f"{'bag':<28} {'status':<6} {'estimates':>9} {'added':>6} {'wheels':>6} "
        f"{'hours':>7} {'odometer km':>21}"
    )
    lines = [head, "-" * len(head)]
    for o in outcomes:
        name = Path(o.bag).name[:28]
        if o.ok:
            odo = f"{o.odometer_start_km:.1f}-{o.odometer_end_km:.1f}"
            lines.append(
                f"{name:<28} {'ok':<6} {o.estimates:>9d} {o.added:>6d} {o.wheels:>6d} "
                f"{o.duration_s / 3600:>7.4f} {odo:>21}"
            )
        else:
            lines.append(f"{name:<28} {'FAILED':<6} {o.reason}")
    ok = [o for o in outcomes if o.ok]
    lines.append(
        f"{len(ok)} of {len(outcomes)} bags ingested; {sum(o.estimates for o in ok)} estimates, "
        f"{sum(o.added for o in ok)} new rows; "
        f"{sum(o.duration_s for o in ok) / 3600:.3f} h of recording"
    )
    return "\n".join(lines)


def run_ingest(args: Any, out: TextIO | None = None, err: TextIO | None = None) -> int:
    """The ``ingest`` subcommand: 0, or 2 when a bag failed (the others are stored)."""
    out = out or sys.stdout
    err = err or sys.stderr
    outcomes = ingest(
        args.bags,
        args.vehicle,
        store_url=args.store,
        scheduler=args.scheduler,
        n_workers=args.workers,
        serial=args.serial,
        config=args.config,
        limits=args.limits,
        odometer_start_km=args.odometer_start_km,
    )
    for o in outcomes:
        if not o.ok:
            print(f"polywear: error: {o.bag}: {o.reason} (skipped)", file=err)
    print(format_summary(outcomes), file=out)
    return 0 if all(o.ok for o in outcomes) else 2


def _measured(path: str | None) -> tuple[float, tuple[float, ...], str]:
    if path is None:
        return math.nan, (), ""
    from polywear_ros.physics.oor.profile import load_oor_csv, runout
    from polywear_ros.physics.oor.spectrum import order_levels_db

    profile = load_oor_csv(path)
    levels = tuple(float(x) for x in order_levels_db(profile, 40))
    return runout(profile), levels, f"measured OOR {Path(path).name}"


def reprofile(
    vehicle: str,
    wheel: str,
    odometer_km: float,
    *,
    store_url: str | None = None,
    measured_oor: str | None = None,
    date: str | None = None,
) -> EventRecord:
    """Record a re-profiling (module docstring).

    Args:
        vehicle: A vehicle of the store.
        wheel: The wheel id (``2L``).
        odometer_km: The vehicle's odometer at the re-profiling, km.
        store_url: The store.
        measured_oor: CSV of the measured OOR after it (one turn, degrees and um).
        date: ISO date/time (default now, UTC).

    Returns:
        The stored event.

    Raises:
        InputError: An unknown vehicle, a bad wheel id, odometer or date, an odometer before
            the wheel's latest re-profiling, a bad measured file.
        StoreError: The store cannot be opened or written.
    """
    from polywear_ros.programs.monitoring.channels import parse_wheel_id

    if parse_wheel_id(wheel) is None:
        raise InputError("--wheel", wheel, "a wheel id <axle><L|R>, e.g. 2L")
    if not (math.isfinite(odometer_km) and odometer_km >= 0.0):
        raise InputError("--odometer-km", odometer_km, "a number of km >= 0")
    when = time.time()
    if date is not None:
        try:
            parsed = datetime.fromisoformat(date)
        except ValueError as exc:
            raise InputError(
                "--date", date, "an ISO date, e.g. 2026-12-18 or 2026-12-18T10:00"
            ) from exc
        when = (parsed if parsed.tzinfo else parsed.replace(tzinfo=UTC)).timestamp()
    runout_m, levels, detail = _measured(measured_oor)
    with open_store(store_url) as store:
        if vehicle not in store.vehicles():
            known = ", ".join(store.vehicles()) or "none yet"
            raise InputError("--vehicle", vehicle, f"a vehicle of the store ({known})")
        previous = last_reprofiling_km(store.events(vehicle, wheel, kinds=("reprofile",)))
        if math.isfinite(previous) and odometer_km < previous:
            raise InputError(
                "--odometer-km",
                odometer_km,
                f">= {previous:g} km, wheel {wheel}'s latest re-profiling (the odometer goes "
                "backwards)",
            )
        event = EventRecord(
            vehicle_id=vehicle,
            wheel_id=wheel,
            kind="reprofile",
            odometer_km=float(odometer_km),
            time_s=when,
            source="cli",
            measured_runout_m=runout_m,
            measured_levels_db=levels,
            detail=detail,
        )
        store.add_event(event, known_vehicle=True)
    return event


def run_reprofile(args: Any, out: TextIO | None = None) -> int:
    """The ``reprofile`` subcommand."""
    ev = reprofile(
        args.vehicle,
        args.wheel,
        args.odometer_km,
        store_url=args.store,
        measured_oor=args.measured_oor,
        date=args.date,
    )
    measured = (
        f", measured run-out {ev.measured_runout_m * 1e3:.3f} mm"
        if math.isfinite(ev.measured_runout_m)
        else ""
    )
    print(
        f"re-profiling of {ev.vehicle_id} {ev.wheel_id} at {ev.odometer_km:g} km stored{measured}",
        file=out or sys.stdout,
    )
    return 0


def run_fleet_report(args: Any, out: TextIO | None = None) -> int:
    """The ``fleet report`` subcommand."""
    from polywear_ros.cli.analyze import load_monitor_config
    from polywear_ros.programs.fleet.report import write_fleet_report

    config = load_monitor_config(args.config, args.limits)
    limit = config.limits(share_dir()).depot_runout_m
    if args.limit_mm is not None:
        if not (math.isfinite(args.limit_mm) and args.limit_mm > 0.0):
            raise InputError("--limit-mm", args.limit_mm, "a run-out limit > 0 mm")
        limit = args.limit_mm * 1e-3
    with open_store(args.store, upgrade=True) as store:
        index = write_fleet_report(
            store,
            args.out,
            limit_m=limit,
            model=config.forecast_model,
            min_points=config.forecast_min_points,
            workers=args.workers,
        )
    print(f"fleet report: {index}", file=out or sys.stdout)
    return 0


def run_fleet_example(args: Any, out: TextIO | None = None) -> int:
    """The ``fleet example`` subcommand: load the Table 5-1 history, print its forecasts."""
    from polywear_ros.programs.fleet.example import (
        example_limit_m,
        load_example,
        read_example,
    )
    from polywear_ros.programs.fleet.history import forecast_wheel, since_last_reprofiling

    out = out or sys.stdout
    doc = read_example()
    limit = example_limit_m()
    with open_store(args.store) as store:
        load_example(store)
        vehicle, wheel = str(doc["vehicle"]), str(doc["wheel"])
        estimates = store.estimates(vehicle, wheel)
        events = store.events(vehicle, wheel)
        url = store.url
    print(
        f"example history (seed 5.3, Table 5-1) in {url.split('@')[-1]}: vehicle {vehicle}, "
        f"wheel {wheel}, limit {limit * 1e6:.1f} um run-out ({doc['limit_level_db']} dB)",
        file=out,
    )
    events_rp = [e for e in events if e.kind == "reprofile"]
    new = since_last_reprofiling(estimates, events_rp)
    origin = events_rp[-1].odometer_km
    for n in range(2, len(new) + 1):
        fc = forecast_wheel(new[:n], events_rp, limit, min_points=2, window_km=math.inf)
        b_db = fc.forecast.slope * 1e6 * 20.0 / math.log(10.0)
        line = (
            f"from the {n} points up to {new[n - 1].odometer_km - origin:,.0f} km after the "
            f"re-profiling: growth {b_db:.3f} dB per 1000 km; "
        )
        if fc.distance_to_limit_km == 0.0:
            line += "at or above the limit"
        else:
            line += (
                f"limit at {fc.limit_odometer_km - origin:,.0f} km after it (interval "
                f"{_km_interval(fc, origin)})"
            )
        if n < len(new):
            nxt = new[n]
            predicted = float(fc.trend_runout_m(np.array([nxt.odometer_km]))[0])
            line += (
                f"; predicts {20 * math.log10(predicted / 2e-6):.2f} dB at "
                f"{nxt.odometer_km - origin:,.0f} km, measured {nxt.dominant_order_level_db:.2f} dB"
            )
        print(line, file=out)
    return 0


def _km_interval(fc: Any, origin: float) -> str:
    if not math.isfinite(fc.lower_km):
        return "none: needs 3 points"
    lo = fc.last_km + fc.lower_km - origin
    hi = fc.last_km + fc.upper_km - origin
    return f"{lo:,.0f} - {hi:,.0f} km"
