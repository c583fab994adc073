"""Alembic environment of the condition store: runs on the connection the store passes in.

:func:`polywear_ros.io.store.store.open_store` calls ``alembic.command.upgrade`` with the open
connection in ``config.attributes["connection"]`` (inside its locked transaction), so there is no
alembic.ini and no URL here.
"""

from __future__ import annotations

from alembic import context

from polywear_ros.io.store.schema import METADATA

connection = context.config.attributes["connection"]
context.configure(connection=connection, target_metadata=METADATA, render_as_batch=True)
with context.begin_transaction():
    context.run_migrations()
