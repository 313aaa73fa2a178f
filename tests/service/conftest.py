"""Fixtures for the REST API tests: settings on a temporary store, and clients of fresh apps."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from typing import Any

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from service.app import create_app
from service.problems.handlers import install_problem_handlers
from service.settings import Settings
from service.store import PlanStore

#: The plan store's backends; a test taking ``database`` runs once on each.
BACKENDS = ("sqlite", "postgres")


@pytest.fixture(autouse=True)
def _no_operator_settings(monkeypatch: pytest.MonkeyPatch) -> None:
    # Tests state every setting they depend on; a CURVEPLAN_* variable in the shell that runs
    # the suite must not turn auth on or move the store.
    for name in list(os.environ):
        if name.startswith("CURVEPLAN_"):
            monkeypatch.delenv(name)


@pytest.fixture
def settings(tmp_path) -> Settings:
    # Plans in a thread: an app per test starts in milliseconds. The worker processes have
    # tests of their own (test_plan_workers.py).
    return Settings(
        database=tmp_path / "plans.sqlite3", autopilot_embedded=False, planning_workers=0
    )


@pytest.fixture(params=BACKENDS)
def database(request: pytest.FixtureRequest, tmp_path) -> str:
    """Where the test's plan store lives, once per backend: a new SQLite file, or a new, empty
    PostgreSQL database on the session's throwaway server (skipped, or failed under CI, when
    PostgreSQL is missing)."""
    if request.param == "sqlite":
        return str(tmp_path / "plans.sqlite3")
    return request.getfixturevalue("postgres_database")


@pytest.fixture
def store(database: str) -> Iterator[PlanStore]:
    """An open plan store on ``database`` (each backend in turn)."""
    with PlanStore(database) as opened:
        yield opened


@pytest.fixture
def make_client(settings: Settings) -> Iterator[Callable[..., TestClient]]:
    """``make_client(**setting_overrides)``: a started app on the test's store."""
    started: list[TestClient] = []

    def make(**overrides: Any) -> TestClient:
        client = TestClient(create_app(Settings(**(settings.model_dump() | overrides))))
        client.__enter__()  # runs the lifespan: opens the store
        started.append(client)
        return client

    yield make
    for client in reversed(started):
        client.__exit__(None, None, None)


@pytest.fixture
def embedded(make_client):
    """A client of an app whose embedded autopilot listens on a port the OS chose."""
    return make_client(autopilot_embedded=True, autopilot_address="udpin:127.0.0.1:0")


@pytest.fixture
def allowing(make_client):
    """``allowing(*urls)``: a client of an app that may upload to the vehicles at ``urls``."""
    return lambda *urls: make_client(autopilot_targets=list(urls))


@pytest.fixture
def client(make_client: Callable[..., TestClient]) -> TestClient:
    return make_client()


@pytest.fixture
def raising_client() -> Callable[[Exception], TestClient]:
    """``raising_client(error)``: a client of a bare app with the problem handlers whose one
    route, ``POST /fail``, raises ``error`` (a server error is answered, not raised)."""

    def make(error: Exception) -> TestClient:
        app = FastAPI()
        install_problem_handlers(app)

        @app.post("/fail")
        def fail() -> None:
            raise error

        return TestClient(app, raise_server_exceptions=False)

    return make


def _assert_problem(response, status: int, field: str | None = None, where: str = "body") -> dict:
    assert response.status_code == status, response.text
    assert response.headers["content-type"] == "application/problem+json"
    problem = response.json()
    assert problem["status"] == status
    assert set(problem) == {"type", "title", "status", "detail", "instance", "errors"}
    if field is not None:
        assert {"field": field, "in": where} in [
            {"field": e["field"], "in": e["in"]} for e in problem["errors"]
        ], problem
    return problem


@pytest.fixture
def assert_problem() -> Callable[..., dict]:
    """``assert_problem(response, status, field=None, where="body")``: the answer is a problem
    document with ``status`` (naming ``field`` in ``where`` when given); returns it."""
    return _assert_problem
