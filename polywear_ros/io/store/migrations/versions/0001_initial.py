"""Initial schema: vehicles, estimates, events (issue 13, docs/decisions.md D33).

Revision ID: 0001
Revises:
Create Date: 2026-12-18
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0001"
down_revision = None
branch_labels = None
depends_on = None


def upgrade() -> None:
    """Create the three tables."""
    op.create_table(
        "vehicles",
        sa.Column("vehicle_id", sa.String(64), nullable=False),
        sa.Column("created_s", sa.Float, nullable=False),
        sa.PrimaryKeyConstraint("vehicle_id", name="pk_vehicles"),
    )
    op.create_table(
        "estimates",
        sa.Column("id", sa.Integer, autoincrement=True, nullable=False),
        sa.Column("vehicle_id", sa.String(64), nullable=False),
        sa.Column("wheel_id", sa.String(32), nullable=False),
        sa.Column("source", sa.String(512), nullable=False),
        sa.Column("window_ns", sa.BigInteger, nullable=False),
        sa.Column("time_s", sa.Float, nullable=False),
        sa.Column("odometer_km", sa.Float, nullable=False),
        sa.Column("speed_mps", sa.Float),
        sa.Column("speed_min_mps", sa.Float),
        sa.Column("speed_max_mps", sa.Float),
        sa.Column("runout_m", sa.Float, nullable=False),
        sa.Column("runout_low_m", sa.Float),
        sa.Column("runout_high_m", sa.Float),
        sa.Column("order_levels_db", sa.JSON, nullable=False),
        sa.Column("dominant_order", sa.Integer, nullable=False),
        sa.Column("dominant_order_level_db", sa.Float),
        sa.Column("effective_radius_m", sa.Float),
        sa.Column("effective_radius_std_m", sa.Float),
        sa.Column("level", sa.String(16), nullable=False),
        sa.PrimaryKeyConstraint("id", name="pk_estimates"),
        sa.ForeignKeyConstraint(
            ["vehicle_id"], ["vehicles.vehicle_id"], name="fk_estimates_vehicle_id"
        ),
        sa.UniqueConstraint("vehicle_id", "wheel_id", "source", "window_ns", name="uq_estimates"),
    )
    op.create_index("ix_estimates_vehicle_id", "estimates", ["vehicle_id"])
    op.create_table(
        "events",
        sa.Column("id", sa.Integer, autoincrement=True, nullable=False),
        sa.Column("vehicle_id", sa.String(64), nullable=False),
        sa.Column("wheel_id", sa.String(32), nullable=False),
        sa.Column("kind", sa.String(16), nullable=False),
        sa.Column("odometer_km", sa.Float, nullable=False),
        sa.Column("time_s", sa.Float, nullable=False),
        sa.Column("source", sa.String(512), nullable=False),
        sa.Column("measured_runout_m", sa.Float),
        sa.Column("measured_levels_db", sa.JSON),
        sa.Column("level", sa.String(16)),
        sa.Column("detail", sa.Text, nullable=False),
        sa.PrimaryKeyConstraint("id", name="pk_events"),
        sa.ForeignKeyConstraint(
            ["vehicle_id"], ["vehicles.vehicle_id"], name="fk_events_vehicle_id"
        ),
        sa.UniqueConstraint(
            "vehicle_id", "wheel_id", "kind", "odometer_km", "source", name="uq_events"
        ),
    )
    op.create_index("ix_events_vehicle_id", "events", ["vehicle_id"])


def downgrade() -> None:
    """Drop the three tables."""
    op.drop_index("ix_events_vehicle_id", "events")
    op.drop_table("events")
    op.drop_index("ix_estimates_vehicle_id", "estimates")
    op.drop_table("estimates")
    op.drop_table("vehicles")
