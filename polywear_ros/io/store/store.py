"""The condition store: every wheel estimate and event, in SQLite or PostgreSQL (D33).

One schema (:mod:`~polywear_ros.io.store.schema`) behind SQLAlchemy 2 Core; the database is
chosen by a URL:

- ``sqlite:///path/file.sqlite`` or a plain path (the default: one file, zero set-up). Opened in
  WAL mode with a 30 s busy timeout, every write transaction ``BEGIN IMMEDIATE`` (writers queue
  for the single write lock instead of failing with "database is locked" on upgrade), foreign
  keys on, ``synchronous=NORMAL`` (in WAL mode a committed transaction survives the death of the
  process; only a power loss can drop the last ones).
- ``postgresql+psycopg://user@host:port/db`` (``postgresql://`` is read as psycopg 3).

:func:`open_store` upgrades the database to the newest Alembic revision (the scripts ship in
``polywear_ros/io/store/migrations``), under a lock (SQLite's write lock, PostgreSQL's advisory
lock), so several processes may open a new store at once.

Writes are transactional and idempotent: :meth:`ConditionStore.write_estimates` writes all the
rows it is given (e.g. one bag) in one transaction, each ``INSERT ... ON CONFLICT DO NOTHING`` on
the natural key (vehicle, wheel, source, window_ns), so a re-ingested bag adds no row and a
writer killed mid-transaction leaves nothing of it. Events have the natural key (vehicle, wheel,
kind, odometer, source).

Unknown values are NaN in the records and NULL in the database.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy import Connection, Engine, create_engine, event, func, select, text
from sqlalchemy.dialects.postgresql import insert as pg_insert
from sqlalchemy.dialects.sqlite import insert as sqlite_insert
from sqlalchemy.engine import make_url
from sqlalchemy.exc import ArgumentError, DBAPIError, SQLAlchemyError

from polywear_ros.core.errors import InputError, StoreError
from polywear_ros.io.store.schema import ESTIMATES, EVENT_KINDS, EVENTS, VEHICLES

__all__ = [
    "DEFAULT_STORE_URL",
    "ConditionStore",
    "EstimateRecord",
    "EventRecord",
    "normalise_url",
    "open_store",
]

#: The default store: one SQLite file in the working directory.
DEFAULT_STORE_URL = "sqlite:///polywear_store.sqlite"
MIGRATIONS_DIR = Path(__file__).resolve().parent / "migrations"
_PG_LOCK_KEY = 0x504F4C59  # "POLY": the advisory lock of the migrations
_ODOMETER_TOLERANCE_KM = 1e-3
_BUSY_TIMEOUT_S = 30.0


def _null(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _nan(x: float | None) -> float:
    return math.nan if x is None else float(x)


@dataclass(frozen=True)
class EstimateRecord:
    """One wheel estimate as stored.

    Attributes:
        vehicle_id: The vehicle.
        wheel_id: The wheel (``2L``).
        source: Where it came from: ``bag:<name>`` or ``live:<node>``.
        window_ns: The estimate's window key, ns (the time of its last block, the bag's clock).
        time_s: Time of the estimate, s since 1970 UTC.
        odometer_km: The vehicle's odometer at the estimate, km.
        runout_m: Run-out, m.
        dominant_order: Dominant order (0 unknown).
        dominant_order_level_db: Its level, dB re 1 um.
        order_levels_db: Levels of orders 1..m, dB re 1 um (NaN entries stored as null).
        level: Alert level name (``OK``, ``WATCH``, ``ALARM``, ...).
        speed_mps: Mean speed of the window, m/s.
        speed_min_mps: Lowest speed, m/s.
        speed_max_mps: Highest speed, m/s.
        runout_low_m: Lower bound of the run-out's interval, m (NaN when none).
        runout_high_m: Upper bound, m (NaN when none).
        effective_radius_m: The axle's effective rolling radius, m (NaN unknown).
        effective_radius_std_m: Its 1-sigma, m (NaN unknown).
    """

    vehicle_id: str
    wheel_id: str
    source: str
    window_ns: int
    time_s: float
    odometer_km: float
    runout_m: float
    dominant_order: int
    dominant_order_level_db: float
    order_levels_db: tuple[float, ...] = ()
    level: str = ""
    speed_mps: float = math.nan
    speed_min_mps: float = math.nan
    speed_max_mps: float = math.nan
    runout_low_m: float = math.nan
    runout_high_m: float = math.nan
    effective_radius_m: float = math.nan
    effective_radius_std_m: float = math.nan

    def row(self) -> dict[str, Any]:
        """The database row (NaN -> NULL)."""
        return {
            "vehicle_id": self.vehicle_id,
            "wheel_id": self.wheel_id,
            "source": self.source,
            "window_ns": int(self.window_ns),
            "time_s": float(self.time_s),
            "odometer_km": float(self.odometer_km),
            "speed_mps": _null(self.speed_mps),
            "speed_min_mps": _null(self.speed_min_mps),
            "speed_max_mps": _null(self.speed_max_mps),
            "runout_m": float(self.runout_m),
            "runout_low_m": _null(self.runout_low_m),
            "runout_high_m": _null(self.runout_high_m),
            "order_levels_db": [_null(x) for x in self.order_levels_db],
            "dominant_order": int(self.dominant_order),
            "dominant_order_level_db": _null(self.dominant_order_level_db),
            "effective_radius_m": _null(self.effective_radius_m),
            "effective_radius_std_m": _null(self.effective_radius_std_m),
            "level": self.level,
        }

    @classmethod
    def from_row(cls, row: Any) -> EstimateRecord:
        """A record from a database row (NULL -> NaN)."""
        m = row._mapping
        return cls(
            vehicle_id=m["vehicle_id"],
            wheel_id=m["wheel_id"],
            source=m["source"],
            window_ns=int(m["window_ns"]),
            time_s=float(m["time_s"]),
            odometer_km=float(m["odometer_km"]),
            runout_m=float(m["runout_m"]),
            dominant_order=int(m["dominant_order"]),
            dominant_order_level_db=_nan(m["dominant_order_level_db"]),
            order_levels_db=tuple(_nan(x) for x in m["order_levels_db"]),
            level=m["level"],
            speed_mps=_nan(m["speed_mps"]),
            speed_min_mps=_nan(m["speed_min_mps"]),
            speed_max_mps=_nan(m["speed_max_mps"]),
            runout_low_m=_nan(m["runout_low_m"]),
            runout_high_m=_nan(m["runout_high_m"]),
            effective_radius_m=_nan(m["effective_radius_m"]),
            effective_radius_std_m=_nan(m["effective_radius_std_m"]),
        )


@dataclass(frozen=True)
class EventRecord:
    """A re-profiling (``reprofile``: recorded; ``detected``: from the run-out drop) or an alert.

    Attributes:
        vehicle_id: The vehicle.
        wheel_id: The wheel.
        kind: One of :data:`~polywear_ros.io.store.schema.EVENT_KINDS`.
        odometer_km: The vehicle's odometer at the event, km.
        time_s: Time of the event, s since 1970 UTC.
        source: Who recorded it (``cli``, ``bag:<name>``, ``live:<node>``).
        measured_runout_m: Run-out measured after a re-profiling, m (NaN when not given).
        measured_levels_db: Measured order levels 1..m after it, dB re 1 um (empty when none).
        level: The new alert level of an ``alert`` event ("" otherwise).
        detail: Free text (the measured file, the drop that was detected, the alert reason).
    """

    vehicle_id: str
    wheel_id: str
    kind: str
    odometer_km: float
    time_s: float
    source: str = "cli"
    measured_runout_m: float = math.nan
    measured_levels_db: tuple[float, ...] = ()
    level: str = ""
    detail: str = ""

    def row(self) -> dict[str, Any]:
        """The database row (NaN -> NULL)."""
        return {
            "vehicle_id": self.vehicle_id,
            "wheel_id": self.wheel_id,
            "kind": self.kind,
            "odometer_km": float(self.odometer_km),
            "time_s": float(self.time_s),
            "source": self.source,
            "measured_runout_m": _null(self.measured_runout_m),
            "measured_levels_db": (
                [_null(x) for x in self.measured_levels_db] if self.measured_levels_db else None
            ),
            "level": self.level or None,
            "detail": self.detail,
        }

    @classmethod
    def from_row(cls, row: Any) -> EventRecord:
        """A record from a database row (NULL -> NaN)."""
        m = row._mapping
        levels = m["measured_levels_db"]
        return cls(
            vehicle_id=m["vehicle_id"],
            wheel_id=m["wheel_id"],
            kind=m["kind"],
            odometer_km=float(m["odometer_km"]),
            time_s=float(m["time_s"]),
            source=m["source"],
            measured_runout_m=_nan(m["measured_runout_m"]),
            measured_levels_db=tuple(_nan(x) for x in levels) if levels else (),
            level=m["level"] or "",
            detail=m["detail"],
        )


def normalise_url(url: str | Path | None) -> str:
    """The SQLAlchemy URL of a store argument.

    Args:
        url: A URL (``sqlite:///...``, ``postgresql://...``, ``postgresql+psycopg://...``), a plain
            file path (SQLite), or None (:data:`DEFAULT_STORE_URL`).

    Returns:
        The URL, ``postgresql://`` made ``postgresql+psycopg://``.

    Raises:
        StoreError: A URL of another database or an unparseable one.
    """
    if url is None or str(url) == "":
        return DEFAULT_STORE_URL
    s = str(url)
    if "://" not in s:
        return f"sqlite:///{Path(s).expanduser().resolve()}"
    try:
        parsed = make_url(s)
    except ArgumentError as exc:
        raise StoreError(f"store URL {s!r}: not a database URL ({exc})") from exc
    if parsed.drivername in {"postgresql", "postgres"}:
        parsed = parsed.set(drivername="postgresql+psycopg")
    if parsed.get_backend_name() not in {"sqlite", "postgresql"}:
        raise StoreError(
            f"store URL {s!r}: database {parsed.get_backend_name()!r}, expected sqlite or "
            "postgresql"
        )
    return parsed.render_as_string(hide_password=False)


def _redacted(url: str) -> str:
    return make_url(url).render_as_string(hide_password=True)


def _sqlite_engine(url: str) -> Engine:
    db = make_url(url).database
    if db and db != ":memory:":
        parent = Path(db).expanduser().resolve().parent
        if not parent.is_dir():
            raise StoreError(f"store URL {url!r}: folder {parent} does not exist")
    engine = create_engine(url, connect_args={"timeout": _BUSY_TIMEOUT_S})

    @event.listens_for(engine, "connect")
    def _on_connect(dbapi_connection: Any, _record: Any) -> None:
        dbapi_connection.isolation_level = None  # SQLAlchemy emits BEGIN itself (below)
        cur = dbapi_connection.cursor()
        cur.execute("PRAGMA journal_mode=WAL")
        cur.execute(f"PRAGMA busy_timeout={int(_BUSY_TIMEOUT_S * 1000)}")
        cur.execute("PRAGMA foreign_keys=ON")
        cur.execute("PRAGMA synchronous=NORMAL")
        cur.close()

    @event.listens_for(engine, "begin")
    def _on_begin(conn: Connection) -> None:
        # writers take the write lock at once (no deadlock on a read->write upgrade); readers
        # see a snapshot and never wait in WAL mode
        conn.exec_driver_sql("BEGIN IMMEDIATE" if conn.info.pop("write", False) else "BEGIN")

    return engine


@contextmanager
def _write_connection(engine: Engine) -> Iterator[Connection]:
    """A connection in a write transaction (SQLite: ``BEGIN IMMEDIATE``), committed at the end."""
    with engine.connect() as conn:
        conn.info["write"] = True
        with conn.begin():
            yield conn


def _insert(dialect: str, table: Any) -> Any:
    return pg_insert(table) if dialect == "postgresql" else sqlite_insert(table)


class ConditionStore:
    """An open condition store (module docstring); use :func:`open_store`.

    Args:
        engine: The SQLAlchemy engine (already migrated).
        url: Its URL (shown in messages without the password).
    """

    def __init__(self, engine: Engine, url: str) -> None:
        self.engine = engine
        self.url = url
        self.dialect = engine.dialect.name

    def __enter__(self) -> ConditionStore:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close every connection of the store."""
        self.engine.dispose()

    @contextmanager
    def transaction(self) -> Iterator[Connection]:
        """One write transaction (committed at the end, rolled back on an error).

        Raises:
            StoreError: The database fails (connection lost, disk full, lock timeout).
        """
        try:
            with _write_connection(self.engine) as conn:
                yield conn
        except DBAPIError as exc:
            raise StoreError(
                f"store {_redacted(self.url)}: write failed ({exc.orig.__class__.__name__}: "
                f"{str(exc.orig).splitlines()[0] if str(exc.orig) else ''})"
            ) from exc

    # -- writing -------------------------------------------------------------------------------

    def add_vehicle(self, vehicle_id: str, conn: Connection | None = None) -> bool:
        """Register a vehicle (nothing when it is known); True when it was new."""
        _check_id("vehicle_id", vehicle_id)
        if conn is None:
            with self.transaction() as c:
                return self.add_vehicle(vehicle_id, c)
        stmt = (
            _insert(self.dialect, VEHICLES)
            .values(vehicle_id=vehicle_id, created_s=time.time())
            .on_conflict_do_nothing(index_elements=["vehicle_id"])
            .returning(VEHICLES.c.vehicle_id)
        )
        return bool(conn.execute(stmt).all())

    def write_estimates(self, records: Sequence[EstimateRecord]) -> int:
        """Write estimates in one transaction; rows already stored are skipped (idempotent).

        The vehicles are registered; the odometer must not go backwards: within the records
        (ordered by time) and against the vehicle's estimates from other sources before and
        after them in time (a tolerance of 1 m).

        Args:
            records: The estimates (any number of vehicles and wheels; typically one bag).

        Returns:
            Rows added.

        Raises:
            InputError: An odometer going backwards, a non-finite run-out or odometer, an empty
                id (nothing of ``records`` is written).
            StoreError: The database fails (nothing of ``records`` is written).
        """
        if not records:
            return 0
        for r in records:
            _check_id("vehicle_id", r.vehicle_id)
            _check_id("wheel_id", r.wheel_id)
            if not math.isfinite(r.odometer_km) or r.odometer_km < 0.0:
                raise InputError(f"{r.source}: odometer_km", r.odometer_km, "a finite km >= 0")
            if not math.isfinite(r.runout_m) or r.runout_m < 0.0:
                raise InputError(f"{r.source}: runout_m", r.runout_m, "a finite run-out >= 0 m")
        rows = [r.row() for r in records]
        with self.transaction() as conn:
            for vehicle in sorted({r.vehicle_id for r in records}):
                self.add_vehicle(vehicle, conn)
                self._check_odometer(conn, [r for r in records if r.vehicle_id == vehicle])
            stmt = (
                _insert(self.dialect, ESTIMATES)
                .on_conflict_do_nothing(
                    index_elements=["vehicle_id", "wheel_id", "source", "window_ns"]
                )
                .returning(ESTIMATES.c.id)
            )
            added = 0
            for k in range(0, len(rows), 500):
                added += len(conn.execute(stmt, rows[k : k + 500]).all())
        return added

    def _check_odometer(self, conn: Connection, records: Sequence[EstimateRecord]) -> None:
        ordered = sorted(records, key=lambda r: (r.window_ns, r.odometer_km))
        for a, b in itertools.pairwise(ordered):
            if b.odometer_km < a.odometer_km - _ODOMETER_TOLERANCE_KM:
                raise InputError(
                    f"{b.source}: odometer_km at {b.time_s:.3f} s",
                    round(b.odometer_km, 6),
                    f">= {a.odometer_km:.6f} km, the odometer at {a.time_s:.3f} s "
                    "(the odometer goes backwards)",
                )
        vehicle = ordered[0].vehicle_id
        sources = sorted({r.source for r in ordered})
        t0, t1 = ordered[0].window_ns, ordered[-1].window_ns
        others = (ESTIMATES.c.vehicle_id == vehicle) & ESTIMATES.c.source.not_in(sources)
        before = conn.execute(
            select(func.max(ESTIMATES.c.odometer_km)).where(others & (ESTIMATES.c.window_ns < t0))
        ).scalar()
        if before is not None and ordered[0].odometer_km < before - _ODOMETER_TOLERANCE_KM:
            raise InputError(
                f"{ordered[0].source}: odometer_km",
                round(ordered[0].odometer_km, 6),
                f">= {before:.6f} km, vehicle {vehicle}'s odometer stored before that time "
                "(the odometer goes backwards)",
            )
        after = conn.execute(
            select(func.min(ESTIMATES.c.odometer_km)).where(others & (ESTIMATES.c.window_ns > t1))
        ).scalar()
        if after is not None and ordered[-1].odometer_km > after + _ODOMETER_TOLERANCE_KM:
            raise InputError(
                f"{ordered[-1].source}: odometer_km",
                round(ordered[-1].odometer_km, 6),
                f"<= {after:.6f} km, vehicle {vehicle}'s odometer stored after that time "
                "(the odometer goes backwards)",
            )

    def add_event(self, record: EventRecord, *, known_vehicle: bool = False) -> bool:
        """Store an event (idempotent on its natural key).

        Args:
            record: The event.
            known_vehicle: Require the vehicle to be in the store already (``reprofile``).

        Returns:
            True when it was new.

        Raises:
            InputError: An unknown kind, a non-finite odometer, an unknown vehicle (with
                ``known_vehicle``).
            StoreError: The database fails.
        """
        _check_id("vehicle_id", record.vehicle_id)
        _check_id("wheel_id", record.wheel_id)
        if record.kind not in EVENT_KINDS:
            raise InputError("kind", record.kind, f"one of {', '.join(EVENT_KINDS)}")
        if not math.isfinite(record.odometer_km) or record.odometer_km < 0.0:
            raise InputError("odometer_km", record.odometer_km, "a finite km >= 0")
        with self.transaction() as conn:
            if known_vehicle:
                known = conn.execute(
                    select(VEHICLES.c.vehicle_id).where(VEHICLES.c.vehicle_id == record.vehicle_id)
                ).first()
                if known is None:
                    names = [r[0] for r in conn.execute(select(VEHICLES.c.vehicle_id))]
                    raise InputError(
                        "vehicle",
                        record.vehicle_id,
                        f"a vehicle of the store ({', '.join(sorted(names)) or 'none yet'})",
                    )
            else:
                self.add_vehicle(record.vehicle_id, conn)
            stmt = (
                _insert(self.dialect, EVENTS)
                .values(**record.row())
                .on_conflict_do_nothing(
                    index_elements=["vehicle_id", "wheel_id", "kind", "odometer_km", "source"]
                )
                .returning(EVENTS.c.id)
            )
            return bool(conn.execute(stmt).all())

    # -- reading -------------------------------------------------------------------------------

    def _read(self, stmt: Any) -> list[Any]:
        try:
            with self.engine.connect() as conn:
                return list(conn.execute(stmt))
        except DBAPIError as exc:
            raise StoreError(
                f"store {_redacted(self.url)}: read failed ({str(exc.orig).splitlines()[0]})"
            ) from exc

    def vehicles(self) -> list[str]:
        """The vehicle ids, sorted."""
        rows = self._read(select(VEHICLES.c.vehicle_id).order_by(VEHICLES.c.vehicle_id))
        return [r[0] for r in rows]

    def wheels(self, vehicle_id: str) -> list[str]:
        """The wheel ids of a vehicle's estimates and events, sorted."""
        a = select(ESTIMATES.c.wheel_id).where(ESTIMATES.c.vehicle_id == vehicle_id)
        b = select(EVENTS.c.wheel_id).where(EVENTS.c.vehicle_id == vehicle_id)
        return sorted({r[0] for r in self._read(a.union(b))})

    def estimates(
        self, vehicle_id: str | None = None, wheel_id: str | None = None
    ) -> list[EstimateRecord]:
        """Estimates, ordered by vehicle, wheel, odometer and window."""
        stmt = select(ESTIMATES)
        if vehicle_id is not None:
            stmt = stmt.where(ESTIMATES.c.vehicle_id == vehicle_id)
        if wheel_id is not None:
            stmt = stmt.where(ESTIMATES.c.wheel_id == wheel_id)
        stmt = stmt.order_by(
            ESTIMATES.c.vehicle_id,
            ESTIMATES.c.wheel_id,
            ESTIMATES.c.odometer_km,
            ESTIMATES.c.window_ns,
            ESTIMATES.c.source,
        )
        return [EstimateRecord.from_row(r) for r in self._read(stmt)]

    def events(
        self,
        vehicle_id: str | None = None,
        wheel_id: str | None = None,
        kinds: Iterable[str] | None = None,
    ) -> list[EventRecord]:
        """Events, ordered by vehicle, wheel, odometer, kind and source."""
        stmt = select(EVENTS)
        if vehicle_id is not None:
            stmt = stmt.where(EVENTS.c.vehicle_id == vehicle_id)
        if wheel_id is not None:
            stmt = stmt.where(EVENTS.c.wheel_id == wheel_id)
        if kinds is not None:
            stmt = stmt.where(EVENTS.c.kind.in_(list(kinds)))
        stmt = stmt.order_by(
            EVENTS.c.vehicle_id,
            EVENTS.c.wheel_id,
            EVENTS.c.odometer_km,
            EVENTS.c.kind,
            EVENTS.c.source,
        )
        return [EventRecord.from_row(r) for r in self._read(stmt)]

    def counts(self) -> dict[str, int]:
        """Rows per table."""
        out = {}
        for table in (VEHICLES, ESTIMATES, EVENTS):
            out[table.name] = int(self._read(select(func.count()).select_from(table))[0][0])
        return out

    def sources(self, vehicle_id: str | None = None) -> dict[str, int]:
        """Estimate rows per source."""
        stmt = select(ESTIMATES.c.source, func.count()).group_by(ESTIMATES.c.source)
        if vehicle_id is not None:
            stmt = stmt.where(ESTIMATES.c.vehicle_id == vehicle_id)
        return {r[0]: int(r[1]) for r in self._read(stmt)}


def _check_id(name: str, value: str) -> None:
    if not isinstance(value, str) or not value.strip() or len(value) > 64:
        raise InputError(name, value, "a non-empty id of at most 64 characters")


def _upgrade(engine: Engine) -> None:
    cfg = Config()
    cfg.set_main_option("script_location", str(MIGRATIONS_DIR))
    head = ScriptDirectory.from_config(cfg).get_current_head()
    with engine.connect() as conn:
        current = MigrationContext.configure(conn).get_current_revision()
        conn.rollback()
    if current == head:
        return
    with _write_connection(engine) as conn:  # SQLite's write lock: one migrating process
        if engine.dialect.name == "postgresql":
            conn.execute(text("SELECT pg_advisory_xact_lock(:k)"), {"k": _PG_LOCK_KEY})
        cfg.attributes["connection"] = conn
        command.upgrade(cfg, "head")


def open_store(url: str | Path | None = None, *, upgrade: bool = True) -> ConditionStore:
    """Open (and create or migrate to the newest revision) a condition store.

    Args:
        url: The store URL or SQLite file (:func:`normalise_url`; default
            :data:`DEFAULT_STORE_URL`).
        upgrade: Run the Alembic migrations up to head (default True).

    Returns:
        The open :class:`ConditionStore`.

    Raises:
        StoreError: The URL is not a supported database, or it cannot be reached or migrated
            (one line naming the URL without its password and the reason).
    """
    full = normalise_url(url)
    backend = make_url(full).get_backend_name()
    try:
        if backend == "sqlite":
            engine = _sqlite_engine(full)
        else:
            engine = create_engine(full, pool_pre_ping=True, connect_args={"connect_timeout": 10})
        if upgrade:
            _upgrade(engine)
        else:
            with engine.connect():
                pass
    except StoreError:
        raise
    except (SQLAlchemyError, OSError) as exc:
        orig = getattr(exc, "orig", None) or exc
        reason = str(orig).strip().splitlines()[0] if str(orig).strip() else type(orig).__name__
        raise StoreError(f"store URL {_redacted(full)}: cannot be opened ({reason})") from exc
    except ModuleNotFoundError as exc:
        raise StoreError(f"store URL {_redacted(full)}: driver missing ({exc})") from exc
    return ConditionStore(engine, full)
