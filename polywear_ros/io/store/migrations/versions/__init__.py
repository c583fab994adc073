"""Alembic revision scripts of the condition store, oldest first."""
