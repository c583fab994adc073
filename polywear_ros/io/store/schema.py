"""Tables of the condition store (SQLAlchemy Core, one schema for SQLite and PostgreSQL).

The migration scripts (``migrations/versions``) create exactly these tables; a test compares the
migrated database with this metadata (Alembic's autogenerate comparison must find nothing).

Units: odometer in km (the vehicle's, not the wheel's), run-outs and radii in m, speeds in m/s,
levels in dB re 1 um, times in s since 1970-01-01 UTC (the bag's or the node's clock), window
keys in ns of the same clock. NULL where a quantity is unknown (the library's NaN).
"""

from __future__ import annotations

from sqlalchemy import (
    JSON,
    BigInteger,
    Column,
    Float,
    ForeignKey,
    Integer,
    MetaData,
    String,
    Table,
    Text,
    UniqueConstraint,
)

__all__ = ["ESTIMATES", "EVENTS", "EVENT_KINDS", "METADATA", "VEHICLES"]

#: The kinds of :data:`EVENTS` rows.
EVENT_KINDS = ("reprofile", "detected", "alert")

METADATA = MetaData(
    naming_convention={
        "pk": "pk_%(table_name)s",
        "fk": "fk_%(table_name)s_%(column_0_name)s",
        "uq": "uq_%(table_name)s",
        "ix": "ix_%(table_name)s_%(column_0_name)s",
    }
)

#: Vehicles known to the store (an estimate or ``polywear ingest --vehicle`` adds one).
VEHICLES = Table(
    "vehicles",
    METADATA,
    Column("vehicle_id", String(64), primary_key=True),
    Column("created_s", Float, nullable=False),
)

#: One row per wheel estimate. Natural key: (vehicle, wheel, source, window_ns).
ESTIMATES = Table(
    "estimates",
    METADATA,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("vehicle_id", String(64), ForeignKey("vehicles.vehicle_id"), nullable=False, index=True),
    Column("wheel_id", String(32), nullable=False),
    Column("source", String(512), nullable=False),
    Column("window_ns", BigInteger, nullable=False),
    Column("time_s", Float, nullable=False),
    Column("odometer_km", Float, nullable=False),
    Column("speed_mps", Float),
    Column("speed_min_mps", Float),
    Column("speed_max_mps", Float),
    Column("runout_m", Float, nullable=False),
    Column("runout_low_m", Float),
    Column("runout_high_m", Float),
    Column("order_levels_db", JSON, nullable=False),
    Column("dominant_order", Integer, nullable=False),
    Column("dominant_order_level_db", Float),
    Column("effective_radius_m", Float),
    Column("effective_radius_std_m", Float),
    Column("level", String(16), nullable=False),
    UniqueConstraint("vehicle_id", "wheel_id", "source", "window_ns"),
)

#: Re-profilings (recorded or detected) and alert changes. Natural key: (vehicle, wheel, kind,
#: odometer, source).
EVENTS = Table(
    "events",
    METADATA,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("vehicle_id", String(64), ForeignKey("vehicles.vehicle_id"), nullable=False, index=True),
    Column("wheel_id", String(32), nullable=False),
    Column("kind", String(16), nullable=False),
    Column("odometer_km", Float, nullable=False),
    Column("time_s", Float, nullable=False),
    Column("source", String(512), nullable=False),
    Column("measured_runout_m", Float),
    Column("measured_levels_db", JSON),
    Column("level", String(16)),
    Column("detail", Text, nullable=False),
    UniqueConstraint("vehicle_id", "wheel_id", "kind", "odometer_km", "source"),
)
