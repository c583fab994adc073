"""Alembic migrations of the condition store (``alembic`` script location)."""
