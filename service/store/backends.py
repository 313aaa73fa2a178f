"""Which backend class serves a database setting: SQLite for a path, PostgreSQL for a URL."""

from __future__ import annotations

from pathlib import Path

from service.store.base import PlanStore
from service.store.location import PostgresDatabase, parse_location


def backend_for(database: str | Path) -> type[PlanStore]:
    """The :class:`PlanStore` subclass that opens ``database``; :class:`ValueError` when it
    names no store."""
    if isinstance(parse_location(database), PostgresDatabase):
        # Here, not at the top: a SQLite-only service never loads the PostgreSQL driver.
        from service.store.postgres import PostgresStore

        return PostgresStore
    from service.store.sqlite import SqliteStore

    return SqliteStore
