"""The embedded backend: the plan store in one SQLite file (the default, ``curveplan.sqlite3``).

Durability and atomicity
    The file is in WAL mode with ``synchronous=NORMAL``: a committed plan survives the process
    being killed, and a crash (or an error) between the two inserts of a plan leaves no half
    plan, because both run in one ``BEGIN IMMEDIATE ... COMMIT`` transaction. (A power cut may
    lose the last commits but never corrupts the file.)

Threads
    The store keeps one connection behind a lock rather than one per thread: SQLite admits one
    writer at a time anyway, every statement here is short, and JSON is encoded and decoded
    outside the lock.

Schema
    ``schema_version`` records the applied steps (:mod:`service.store.migrations`);
    ``PRAGMA user_version`` mirrors the latest, which is all curveplan read before that table
    existed, so an older curveplan still refuses a file a newer one migrated. A file of that
    time (user_version 1, no table) is adopted as version 1.
"""

from __future__ import annotations

import sqlite3
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from datetime import datetime
from pathlib import Path
from typing import Any

from service.store.base import (
    BUSY_TIMEOUT_S,
    NewPlan,
    PlanStore,
    StoreError,
    SummaryRow,
    new_plan_id,
    utc_now,
)
from service.store.batch_records import BatchLine, BatchRecord, BatchState
from service.store.location import SqliteFile, parse_location
from service.store.migrations import MIGRATIONS, SCHEMA_VERSION, to_apply

_WAL_RETRY_S = 0.01  # between tries to put a file another connection is converting in WAL mode
_SCHEMA_VERSION_TABLE = """CREATE TABLE IF NOT EXISTS schema_version (
    version INTEGER PRIMARY KEY,
    description TEXT NOT NULL,
    applied_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
)"""


class SqliteStore(PlanStore):
    """Plans in the SQLite file ``database`` names (created when missing)."""

    def __init__(
        self,
        database: str | Path,
        *,
        clock: Callable[[], datetime] = utc_now,
        new_id: Callable[[], str] = new_plan_id,
    ) -> None:
        super().__init__(database, clock=clock, new_id=new_id)
        location = parse_location(database)
        if not isinstance(location, SqliteFile):
            raise StoreError(f"{location}: not a SQLite file")
        self.path = location.path
        self.location = str(self.path)
        self._lock = threading.Lock()
        try:
            # isolation_level=None: no implicit transactions; every write says BEGIN itself.
            self._connection = sqlite3.connect(
                self.path, timeout=BUSY_TIMEOUT_S, isolation_level=None, check_same_thread=False
            )
        except sqlite3.Error as exc:
            raise StoreError(f"{self.path}: cannot open the plan store: {exc}") from exc
        try:
            self._prepare()
        except sqlite3.Error as exc:
            self._connection.close()
            raise StoreError(f"{self.path}: not a usable plan store: {exc}") from exc
        except StoreError:
            self._connection.close()
            raise

    def _prepare(self) -> None:
        connection = self._connection
        self._use_wal()
        connection.execute("PRAGMA synchronous = NORMAL")
        connection.execute("PRAGMA foreign_keys = ON")
        # BEGIN IMMEDIATE takes the file's write lock: two processes opening one new file
        # migrate it one after the other.
        with self._transaction() as c:
            legacy = c.execute("PRAGMA user_version").fetchone()[0]
            c.execute(_SCHEMA_VERSION_TABLE)
            recorded = c.execute("SELECT coalesce(max(version), 0) FROM schema_version")
            recorded = recorded.fetchone()[0]
            steps = to_apply(max(legacy, recorded), self.location)
            for adopted in MIGRATIONS:
                if recorded < adopted.version <= legacy:
                    c.execute(
                        "INSERT INTO schema_version (version, description) VALUES (?, ?)",
                        (adopted.version, adopted.description),
                    )
            for step in steps:
                for statement in step.sqlite:
                    c.execute(statement)
                c.execute(
                    "INSERT INTO schema_version (version, description) VALUES (?, ?)",
                    (step.version, step.description),
                )
            if legacy != SCHEMA_VERSION:
                c.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")

    def _use_wal(self) -> None:
        """Put the file in WAL mode (a no-op once it is: the mode is kept in the file).

        SQLite does not wait on a journal-mode change: its busy handler is not called where
        waiting could deadlock, so a replica opening a new file while another converts it gets
        "database is locked" at once. It tries again, as a busy handler would, for
        :data:`BUSY_TIMEOUT_S`."""
        deadline = time.monotonic() + BUSY_TIMEOUT_S
        while True:
            try:
                self._connection.execute("PRAGMA journal_mode = WAL")
                return
            except sqlite3.OperationalError as exc:
                if exc.sqlite_errorcode != sqlite3.SQLITE_BUSY or time.monotonic() > deadline:
                    raise
                time.sleep(_WAL_RETRY_S)

    @contextmanager
    def _transaction(self) -> Iterator[sqlite3.Connection]:
        """One write transaction: committed whole, or rolled back on any exception."""
        with self._lock:
            self._connection.execute("BEGIN IMMEDIATE")
            try:
                yield self._connection
                self._connection.execute("COMMIT")
            except BaseException:
                if self._connection.in_transaction:
                    self._connection.execute("ROLLBACK")
                raise

    @contextmanager
    def _snapshot(self) -> Iterator[sqlite3.Connection]:
        """One read transaction: every read in it sees the same moment of the file."""
        with self._lock:
            self._connection.execute("BEGIN")
            try:
                yield self._connection
            finally:
                self._connection.execute("COMMIT")

    def _read(self, sql: str, parameters: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
        with self._lock:
            return self._connection.execute(sql, parameters).fetchall()

    def close(self) -> None:
        with self._lock:
            self._connection.close()

    def _insert(self, plan: NewPlan) -> None:
        # One writer at a time (BEGIN IMMEDIATE): seq order is commit order.
        with self._transaction() as connection:
            cursor = connection.execute(
                "INSERT INTO plans (id, created_at, summary, document) VALUES (?, ?, ?, ?)",
                (plan.id, plan.created_at, plan.summary, plan.document),
            )
            connection.execute(
                "INSERT INTO plan_requests (plan_seq, request) VALUES (?, ?)",
                (cursor.lastrowid, plan.request),
            )

    def get_json(self, plan_id: str) -> str | None:
        rows = self._read("SELECT document FROM plans WHERE id = ?", (plan_id,))
        return rows[0][0] if rows else None

    def exists(self, plan_id: str) -> bool:
        return bool(self._read("SELECT 1 FROM plans WHERE id = ?", (plan_id,)))

    def get_request_json(self, plan_id: str) -> str | None:
        rows = self._read(
            "SELECT r.request FROM plans p JOIN plan_requests r ON r.plan_seq = p.seq "
            "WHERE p.id = ?",
            (plan_id,),
        )
        return rows[0][0] if rows else None

    def delete(self, plan_id: str) -> bool:
        with self._transaction() as connection:
            return connection.execute("DELETE FROM plans WHERE id = ?", (plan_id,)).rowcount > 0

    def count(self) -> int:
        return self._read("SELECT count(*) FROM plans")[0][0]

    def _page(self, before: int | None, limit: int) -> tuple[list[SummaryRow], int]:
        with self._snapshot() as connection:  # the page and the total of one moment
            rows = connection.execute(
                "SELECT seq, id, created_at, summary FROM plans "
                "WHERE ?1 IS NULL OR seq < ?1 ORDER BY seq DESC LIMIT ?2",
                (before, limit),
            ).fetchall()
            total = connection.execute("SELECT count(*) FROM plans").fetchone()[0]
        return [SummaryRow(*row) for row in rows], total

    def _insert_batch(self, record: BatchRecord) -> None:
        with self._transaction() as connection:
            connection.execute(
                "INSERT INTO batches (id, created_at, updated_at, total, state, owner) "
                "VALUES (?, ?, ?, ?, ?, ?)",
                (record.id, record.created_at, record.updated_at, record.total, record.state,
                 record.owner),
            )

    def _record_batch_lines(
        self, batch_id: str, lines: Sequence[BatchLine], updated_at: str
    ) -> None:
        with self._transaction() as connection:
            connection.executemany(
                "INSERT INTO batch_lines (batch_id, line, plan_id, field, reason) "
                "VALUES (?, ?, ?, ?, ?) ON CONFLICT DO NOTHING",
                [(batch_id, x.line, x.plan_id, x.field, x.reason) for x in lines],
            )
            connection.execute(
                "UPDATE batches SET updated_at = ? WHERE id = ?", (updated_at, batch_id)
            )

    def _set_batch_state(self, batch_id: str, state: BatchState, updated_at: str) -> None:
        with self._transaction() as connection:
            connection.execute(
                "UPDATE batches SET state = ?, updated_at = ? WHERE id = ?",
                (state, updated_at, batch_id),
            )

    def _touch_batches(self, batch_ids: Sequence[str], updated_at: str) -> int:
        with self._transaction() as connection:
            marks = ", ".join("?" * len(batch_ids))
            return connection.execute(
                f"UPDATE batches SET updated_at = ? WHERE state = 'running' AND id IN ({marks})",
                (updated_at, *batch_ids),
            ).rowcount

    def _read_batch(self, batch_id: str) -> BatchRecord | None:
        with self._snapshot() as connection:  # the lines of the row's moment
            row = connection.execute(
                "SELECT id, created_at, updated_at, total, state, owner FROM batches "
                "WHERE id = ?",
                (batch_id,),
            ).fetchone()
            lines = connection.execute(
                "SELECT line, plan_id, field, reason FROM batch_lines WHERE batch_id = ? "
                "ORDER BY line",
                (batch_id,),
            ).fetchall()
        if row is None:
            return None
        return BatchRecord(*row, lines=tuple(BatchLine(*line) for line in lines))
