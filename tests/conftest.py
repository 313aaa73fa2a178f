"""Fixtures every test package may use: a throwaway PostgreSQL server for the whole run.

``postgres_url`` is a database on a server started once per test session (on demand: a run
that asks for no PostgreSQL starts none) and stopped at its end; ``postgres_database`` is a
fresh, empty database on it for one test. Without PostgreSQL's programs the tests that need
them skip, saying what to install, except under CI=true, where they fail: CI must run them.
"""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest

from tests.postgres_server import PostgresMissingError, PostgresServer, throwaway_postgres


@pytest.fixture(scope="session")
def postgres_server() -> Iterator[PostgresServer]:
    try:
        with throwaway_postgres() as server:
            yield server
    except PostgresMissingError as missing:
        if os.environ.get("CI") == "true":
            pytest.fail(f"CI runs the PostgreSQL tests: {missing}")
        pytest.skip(f"no PostgreSQL server here: {missing}")


@pytest.fixture(scope="session")
def postgres_url(postgres_server: PostgresServer) -> str:
    """A database of the session's server (``postgresql://curveplan@127.0.0.1:PORT/...``);
    tests that share it must not count on its being empty."""
    return postgres_server.url()


@pytest.fixture
def postgres_database(postgres_server: PostgresServer) -> Iterator[str]:
    """The URL of an empty database on the session's server, dropped after the test."""
    url = postgres_server.create_database()
    yield url
    postgres_server.drop_database(url)
