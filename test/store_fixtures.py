"""Fixtures of the condition-store tests: a fresh PostgreSQL database per test, a store URL.

The PostgreSQL server is the one ``tools/test_services.sh`` starts for ``make test`` (its URL in
POLYWEAR_TEST_PG_URL). Without it the PostgreSQL cases are skipped with the reason, except under
POLYWEAR_REQUIRE_PG=1 (make test, CI), where a missing server is a failure.

Import the fixtures into a test module: ``from store_fixtures import pg_url, store_url``.
"""

from __future__ import annotations

import os
import uuid
from collections.abc import Iterator
from pathlib import Path

import pytest
from sqlalchemy import create_engine, text
from sqlalchemy.engine import make_url


def pg_server_url() -> str:
    """The test server's URL, or skip/fail (module docstring)."""
    url = os.environ.get("POLYWEAR_TEST_PG_URL", "")
    if not url:
        reason = "no PostgreSQL test server (POLYWEAR_TEST_PG_URL unset; make test starts one)"
        if os.environ.get("POLYWEAR_REQUIRE_PG") == "1":
            pytest.fail(f"PostgreSQL is required here: {reason}")
        pytest.skip(reason)
    return url


def fresh_pg_database() -> tuple[str, str]:
    """Create an empty database on the test server; (its URL, its name)."""
    server = pg_server_url()
    name = f"t_{uuid.uuid4().hex[:12]}"
    admin = create_engine(server, isolation_level="AUTOCOMMIT")
    with admin.connect() as conn:
        conn.execute(text(f'CREATE DATABASE "{name}"'))
    admin.dispose()
    url = make_url(server).set(database=name).render_as_string(hide_password=False)
    return url, name


def drop_pg_database(name: str) -> None:
    """Drop a database made by :func:`fresh_pg_database` (its sessions ended first)."""
    admin = create_engine(pg_server_url(), isolation_level="AUTOCOMMIT")
    with admin.connect() as conn:
        conn.execute(
            text("SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE datname = :n"),
            {"n": name},
        )
        conn.execute(text(f'DROP DATABASE IF EXISTS "{name}"'))
    admin.dispose()


@pytest.fixture
def pg_url() -> Iterator[str]:
    """A fresh, empty PostgreSQL database on the test server."""
    url, name = fresh_pg_database()
    yield url
    drop_pg_database(name)


@pytest.fixture(params=["sqlite", "postgresql"])
def store_url(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[str]:
    """A fresh store URL of each dialect."""
    if request.param == "sqlite":
        yield f"sqlite:///{tmp_path / 'store.sqlite'}"
        return
    url, name = fresh_pg_database()
    yield url
    drop_pg_database(name)
