"""The shared backend: the plan store in a PostgreSQL database that replicas open at once.

Access is psycopg 3 through a :class:`psycopg_pool.ConnectionPool`: the driver's own pool (each
request borrows a connection, checked before it is lent, so a restarted server costs no failed
request), parameters bound by the server, and statements it prepares once they repeat; no ORM
between the service and a few small tables.

Order and cursors
    ``seq`` comes from an identity sequence, which never hands a value out twice. A sequence
    alone would number plans in the order their inserts *began*, not committed, so a listing
    could find an older-numbered plan appearing behind its cursor. Each insert therefore takes
    a transaction-scoped advisory lock first: plans commit one at a time, in ``seq`` order,
    exactly as SQLite's single writer does, and a listing's later pages never gain a plan
    created after it started. An insert holds the lock for a few statements (well under a
    millisecond on loopback); planning, which is the cost, runs outside it.

Schema
    Migrations run on one connection of their own, under ``pg_advisory_xact_lock``, before the
    pool opens: replicas starting at once migrate once, one after the other (without the lock
    even ``CREATE TABLE IF NOT EXISTS`` can fail in the replica that loses the race).

Advisory locks
    The store's locks use the two-key form with :data:`LOCK_CLASS` as the first key; other
    components (the MAVLink links) take theirs under a class of their own, so no key collides.

Failures
    Every driver or pool error during a request is raised as
    :class:`~service.store.base.StoreUnavailableError` naming the database (never its password),
    which the service answers with a 503 asking the client to retry.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from datetime import datetime
from pathlib import Path

import psycopg
from psycopg.conninfo import conninfo_to_dict, make_conninfo
from psycopg_pool import ConnectionPool

from service.store.base import (
    BUSY_TIMEOUT_S,
    NewPlan,
    PlanStore,
    StoreError,
    StoreUnavailableError,
    SummaryRow,
    iso_utc,
    new_plan_id,
    utc_now,
)
from service.store.batch_records import BatchLine, BatchRecord, BatchState
from service.store.location import PostgresDatabase, parse_location
from service.store.migrations import to_apply

#: First key of every advisory lock the store takes ("cpln" as a 32-bit integer).
LOCK_CLASS = 0x63706C6E
#: Second keys under :data:`LOCK_CLASS`.
MIGRATION_LOCK = 1
INSERT_LOCK = 2

#: Connections a store's pool keeps at most (FastAPI's thread pool has 40 threads; a
#: statement here takes well under a millisecond, so a few connections serve them all).
POOL_SIZE = 10

#: How long opening a connection may take, unless the URL says (libpq waits for ever).
CONNECT_TIMEOUT_S = 10

_SCHEMA_VERSION_TABLE = """CREATE TABLE IF NOT EXISTS schema_version (
    version integer PRIMARY KEY,
    description text NOT NULL,
    applied_at timestamptz NOT NULL DEFAULT now()
)"""

_PAGE = """SELECT p.seq, p.id, p.created_at, p.summary::text, t.total
FROM (SELECT count(*) AS total FROM plans) AS t
LEFT JOIN LATERAL (
    SELECT seq, id, created_at, summary FROM plans {where} ORDER BY seq DESC LIMIT %(limit)s
) AS p ON true"""
# Two statements rather than "%s IS NULL OR seq < %s": a prepared statement's generic plan
# could not then start its index scan at the cursor.
_FIRST_PAGE = _PAGE.format(where="")
_LATER_PAGE = _PAGE.format(where="WHERE seq < %(before)s")


def _conninfo(url: str) -> str:
    """``url`` with curveplan's defaults for what it leaves unsaid."""
    given = conninfo_to_dict(url)
    defaults: dict[str, str | int] = {}
    if "connect_timeout" not in given:
        defaults["connect_timeout"] = CONNECT_TIMEOUT_S
    if "application_name" not in given:
        defaults["application_name"] = "curveplan"
    return make_conninfo(url, **defaults)


class PostgresStore(PlanStore):
    """Plans in the PostgreSQL database the ``postgresql://`` URL ``database`` names; its
    tables are created (or migrated) on opening."""

    def __init__(
        self,
        database: str | Path,
        *,
        clock: Callable[[], datetime] = utc_now,
        new_id: Callable[[], str] = new_plan_id,
        pool_size: int = POOL_SIZE,
    ) -> None:
        super().__init__(database, clock=clock, new_id=new_id)
        location = parse_location(database)
        if not isinstance(location, PostgresDatabase):
            raise StoreError(f"{location}: not a postgresql:// URL")
        self.location = location.shown
        self._conninfo = _conninfo(location.url)
        try:
            with self.connect() as connection:
                self._migrate(connection)
        except psycopg.Error as exc:
            raise StoreError(f"{self.location}: cannot open the plan store: {exc}") from exc
        self._pool = ConnectionPool(
            self._conninfo,
            min_size=1,
            max_size=pool_size,
            kwargs={"autocommit": True},
            timeout=BUSY_TIMEOUT_S,
            check=ConnectionPool.check_connection,
            name="curveplan-store",
            open=False,
        )
        try:
            self._pool.open(wait=True, timeout=CONNECT_TIMEOUT_S)
        except psycopg.Error as exc:
            self._pool.close()
            raise StoreError(f"{self.location}: cannot open the plan store: {exc}") from exc

    def connect(self) -> psycopg.Connection:
        """A new connection of its own (autocommit, outside the pool) to the store's database:
        for what must live as long as a connection, such as a session advisory lock that the
        server releases when the process holding it dies."""
        return psycopg.connect(self._conninfo, autocommit=True)

    def _migrate(self, connection: psycopg.Connection) -> None:
        with connection.transaction():
            connection.execute(
                "SELECT pg_advisory_xact_lock(%s, %s)", (LOCK_CLASS, MIGRATION_LOCK)
            )
            connection.execute(_SCHEMA_VERSION_TABLE)
            row = connection.execute("SELECT coalesce(max(version), 0) FROM schema_version")
            for step in to_apply(row.fetchone()[0], self.location):
                for statement in step.postgres:
                    connection.execute(statement)
                connection.execute(
                    "INSERT INTO schema_version (version, description) VALUES (%s, %s)",
                    (step.version, step.description),
                )

    @contextmanager
    def _connection(self) -> Iterator[psycopg.Connection]:
        """A pooled connection; a driver or pool error becomes :class:`StoreUnavailableError`."""
        try:
            with self._pool.connection() as connection:
                yield connection
        except psycopg.Error as exc:
            raise StoreUnavailableError(f"{self.location}: {exc}") from exc

    def _one(self, sql: str, parameters: tuple[object, ...]) -> tuple | None:
        with self._connection() as connection:
            return connection.execute(sql, parameters).fetchone()

    def close(self) -> None:
        self._pool.close()

    def _insert(self, plan: NewPlan) -> None:
        with self._connection() as connection, connection.transaction():
            connection.execute("SELECT pg_advisory_xact_lock(%s, %s)", (LOCK_CLASS, INSERT_LOCK))
            seq = connection.execute(
                "INSERT INTO plans (id, created_at, summary, document) "
                "VALUES (%s, %s::timestamptz, %s::json, %s::json) RETURNING seq",
                (plan.id, plan.created_at, plan.summary, plan.document),
            ).fetchone()[0]
            connection.execute(
                "INSERT INTO plan_requests (plan_seq, request) VALUES (%s, %s::json)",
                (seq, plan.request),
            )

    def get_json(self, plan_id: str) -> str | None:
        row = self._one("SELECT document::text FROM plans WHERE id = %s", (plan_id,))
        return row[0] if row else None

    def exists(self, plan_id: str) -> bool:
        return self._one("SELECT 1 FROM plans WHERE id = %s", (plan_id,)) is not None

    def get_request_json(self, plan_id: str) -> str | None:
        row = self._one(
            "SELECT r.request::text FROM plans p JOIN plan_requests r ON r.plan_seq = p.seq "
            "WHERE p.id = %s",
            (plan_id,),
        )
        return row[0] if row else None

    def delete(self, plan_id: str) -> bool:
        with self._connection() as connection:
            return connection.execute("DELETE FROM plans WHERE id = %s", (plan_id,)).rowcount > 0

    def count(self) -> int:
        row = self._one("SELECT count(*) FROM plans", ())
        assert row is not None
        return row[0]

    def _page(self, before: int | None, limit: int) -> tuple[list[SummaryRow], int]:
        # One statement: the page and the total come from one snapshot.
        sql, parameters = (
            (_FIRST_PAGE, {"limit": limit})
            if before is None
            else (_LATER_PAGE, {"limit": limit, "before": before})
        )
        with self._connection() as connection:
            rows = connection.execute(sql, parameters).fetchall()
        total = rows[0][4]
        summaries = [
            SummaryRow(seq, plan_id, iso_utc(created), summary)
            for seq, plan_id, created, summary, _ in rows
            if seq is not None
        ]
        return summaries, total

    def _insert_batch(self, record: BatchRecord) -> None:
        with self._connection() as connection:
            connection.execute(
                "INSERT INTO batches (id, created_at, updated_at, total, state, owner) "
                "VALUES (%s, %s::timestamptz, %s::timestamptz, %s, %s, %s)",
                (record.id, record.created_at, record.updated_at, record.total, record.state,
                 record.owner),
            )

    def _record_batch_lines(
        self, batch_id: str, lines: Sequence[BatchLine], updated_at: str
    ) -> None:
        with self._connection() as connection, connection.transaction():
            with connection.cursor() as cursor:
                cursor.executemany(
                    "INSERT INTO batch_lines (batch_id, line, plan_id, field, reason) "
                    "VALUES (%s, %s, %s, %s, %s) ON CONFLICT DO NOTHING",
                    [(batch_id, x.line, x.plan_id, x.field, x.reason) for x in lines],
                )
            connection.execute(
                "UPDATE batches SET updated_at = %s::timestamptz WHERE id = %s",
                (updated_at, batch_id),
            )

    def _set_batch_state(self, batch_id: str, state: BatchState, updated_at: str) -> None:
        with self._connection() as connection:
            connection.execute(
                "UPDATE batches SET state = %s, updated_at = %s::timestamptz WHERE id = %s",
                (state, updated_at, batch_id),
            )

    def _touch_batches(self, batch_ids: Sequence[str], updated_at: str) -> int:
        with self._connection() as connection:
            return connection.execute(
                "UPDATE batches SET updated_at = %s::timestamptz "
                "WHERE state = 'running' AND id = ANY(%s)",
                (updated_at, list(batch_ids)),
            ).rowcount

    def _read_batch(self, batch_id: str) -> BatchRecord | None:
        # One statement: the row and its lines come from one snapshot.
        row = self._one(
            "SELECT b.id, b.created_at, b.updated_at, b.total, b.state, b.owner, "
            "coalesce((SELECT json_agg(json_build_array(l.line, l.plan_id, l.field, l.reason) "
            "ORDER BY l.line) FROM batch_lines l WHERE l.batch_id = b.id), '[]') "
            "FROM batches b WHERE b.id = %s",
            (batch_id,),
        )
        if row is None:
            return None
        batch, created, updated, total, state, owner, lines = row
        return BatchRecord(batch, iso_utc(created), iso_utc(updated), total, state, owner,
                           lines=tuple(BatchLine(*line) for line in lines))
