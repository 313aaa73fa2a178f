"""The plan store: every planned document, with the request that made it, in one SQLite file.

Layout (``PRAGMA user_version`` = :data:`SCHEMA_VERSION`)::

    plans          seq (monotone, never reused), id, created_at, summary JSON, document JSON
    plan_requests  plan_seq -> plans.seq (ON DELETE CASCADE), request JSON

The request sits in a table of its own because it can be megabytes (dense weight arrays of a big
grid) while listings and reads of a plan never need it; the figures, which redraw a plan, do.

Durability and atomicity
    The file is in WAL mode with ``synchronous=NORMAL``: a committed plan survives the process
    being killed, and a crash (or an error) between the two inserts of :meth:`PlanStore.add`
    leaves no half plan, because both run in one ``BEGIN IMMEDIATE ... COMMIT`` transaction.
    (A power cut may lose the last commits but never corrupts the file.)

Threads
    FastAPI runs synchronous routes in a thread pool, so the store is shared between threads. It
    keeps one connection behind a lock rather than one per thread: SQLite admits one writer at a
    time anyway, every statement here is short, and JSON is encoded and decoded outside the lock.
"""

from __future__ import annotations

import json
import sqlite3
import threading
import uuid
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import pydantic_core

from service.schemas import PlanRequest

SCHEMA_VERSION = 1

_SCHEMA = """
CREATE TABLE plans (
    -- AUTOINCREMENT: a deleted plan's seq is never handed out again, so "newest first" and the
    -- listing cursors stay true after deletes.
    seq INTEGER PRIMARY KEY AUTOINCREMENT,
    id TEXT NOT NULL UNIQUE,
    created_at TEXT NOT NULL,
    summary TEXT NOT NULL,
    document TEXT NOT NULL
);
CREATE TABLE plan_requests (
    plan_seq INTEGER PRIMARY KEY REFERENCES plans (seq) ON DELETE CASCADE,
    request TEXT NOT NULL
);
"""

_REQUEST_FIELDS = set(PlanRequest.model_fields)

#: How long a write waits for another process holding the file's write lock.
BUSY_TIMEOUT_S = 5.0


class StoreError(Exception):
    """The store's file cannot be opened or used; the message names the file."""


@dataclass(frozen=True)
class PlanPage:
    """One page of plan summaries, newest first.

    ``next_cursor`` continues the listing after the last item (``None`` on the last page); it is
    a position in the store, so plans created or deleted meanwhile neither repeat nor skip items.
    """

    items: list[dict[str, Any]]
    next_cursor: str | None
    total: int


def utc_now() -> datetime:
    return datetime.now(UTC)


def iso_utc(moment: datetime) -> str:
    """``2024-05-01T12:00:00.250000Z``: ISO 8601 in UTC, spelt as pydantic spells datetimes."""
    return moment.astimezone(UTC).isoformat().replace("+00:00", "Z")


def new_plan_id() -> str:
    return str(uuid.uuid4())


def summarise(request: PlanRequest, document: Mapping[str, Any]) -> dict[str, Any]:
    """What a listing shows of a plan: the grid, the objective and method, the optimum's cost."""
    path = document["path"]
    return {
        "grid": {"rows": request.grid.rows, "cols": request.grid.cols}
        | ({} if request.grid.layers is None else {"layers": request.grid.layers}),
        "objective": document["objective"],
        "method": document["method"],
        "costs": path["costs"],
        "path_nodes": len(path["nodes"]),
        "tie_count": document["tie_count"],
    }


def encode_json(value: object) -> str:
    """Compact JSON text of ``value``; :class:`ValueError` if it holds NaN or an infinity.

    pydantic-core's encoder is some seven times faster than :func:`json.dumps` on a plan
    document (curve samples and waypoints are mostly floats), but writes NaN as a bare ``NaN``,
    which is not JSON. A plan holding one is a bug to be seen, not stored: when the text has such
    a word anywhere (perhaps only inside a string), :func:`json.dumps` decides, exactly.
    """
    text = pydantic_core.to_json(value).decode()
    if "NaN" in text or "Infinity" in text:
        return json.dumps(value, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return text


@dataclass(frozen=True)
class StoredPlan:
    """A plan as stored: the document (``id`` and ``created_at`` first) and its JSON text."""

    document: dict[str, Any]
    json: str


class PlanStore:
    """Plans in the SQLite file ``path`` (created when missing).

    ``clock`` and ``new_id`` are injected so tests can fix creation times and ids.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        clock: Callable[[], datetime] = utc_now,
        new_id: Callable[[], str] = new_plan_id,
    ) -> None:
        self.path = Path(path)
        self._clock = clock
        self._new_id = new_id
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
        connection.execute("PRAGMA journal_mode = WAL")
        connection.execute("PRAGMA synchronous = NORMAL")
        connection.execute("PRAGMA foreign_keys = ON")
        with self._transaction():
            version = connection.execute("PRAGMA user_version").fetchone()[0]
            if version == 0:
                for statement in _SCHEMA.split(";"):
                    if statement.strip():
                        connection.execute(statement)
                connection.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
            elif version != SCHEMA_VERSION:
                raise StoreError(
                    f"{self.path}: plan store schema version {version}; this curveplan reads "
                    f"version {SCHEMA_VERSION}"
                )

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

    def _read(self, sql: str, parameters: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
        with self._lock:
            return self._connection.execute(sql, parameters).fetchall()

    def close(self) -> None:
        with self._lock:
            self._connection.close()

    def __enter__(self) -> PlanStore:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def add(self, request: PlanRequest, document: Mapping[str, Any]) -> dict[str, Any]:
        """Store ``document`` planned from ``request``; return it with its new ``id`` and
        ``created_at`` in front."""
        return self.insert(request, document).document

    def insert(self, request: PlanRequest, document: Mapping[str, Any]) -> StoredPlan:
        """:meth:`add`, also giving the stored JSON text (an answer need not encode it again)."""
        plan_id = self._new_id()
        created_at = iso_utc(self._clock())
        stored = {"id": plan_id, "created_at": created_at, **document}
        text = encode_json(stored)
        row = (plan_id, created_at, encode_json(summarise(request, document)), text)
        # Only the plan request's own fields: a subclass (the API's PlanCreate) may carry
        # instructions for this one call, such as an upload, that are not part of the plan.
        request_json = request.model_dump_json(by_alias=True, include=_REQUEST_FIELDS)
        with self._transaction() as connection:
            cursor = connection.execute(
                "INSERT INTO plans (id, created_at, summary, document) VALUES (?, ?, ?, ?)", row
            )
            connection.execute(
                "INSERT INTO plan_requests (plan_seq, request) VALUES (?, ?)",
                (cursor.lastrowid, request_json),
            )
        return StoredPlan(stored, text)

    def get(self, plan_id: str) -> dict[str, Any] | None:
        """The stored document (with ``id`` and ``created_at``), or ``None`` for an unknown id."""
        text = self.get_json(plan_id)
        return json.loads(text) if text is not None else None

    def get_json(self, plan_id: str) -> str | None:
        """:meth:`get` as the stored JSON text, not decoded."""
        rows = self._read("SELECT document FROM plans WHERE id = ?", (plan_id,))
        return rows[0][0] if rows else None

    def exists(self, plan_id: str) -> bool:
        return bool(self._read("SELECT 1 FROM plans WHERE id = ?", (plan_id,)))

    def get_request_json(self, plan_id: str) -> str | None:
        """The request the plan was made from (every default filled in), as the stored JSON
        text, or ``None``."""
        rows = self._read(
            "SELECT r.request FROM plans p JOIN plan_requests r ON r.plan_seq = p.seq "
            "WHERE p.id = ?",
            (plan_id,),
        )
        return rows[0][0] if rows else None

    def get_request(self, plan_id: str) -> dict[str, Any] | None:
        """:meth:`get_request_json`, decoded."""
        text = self.get_request_json(plan_id)
        return json.loads(text) if text is not None else None

    def delete(self, plan_id: str) -> bool:
        """Delete a plan and its request; ``False`` when there was no such plan."""
        with self._transaction() as connection:
            return connection.execute("DELETE FROM plans WHERE id = ?", (plan_id,)).rowcount > 0

    def count(self) -> int:
        return self._read("SELECT count(*) FROM plans")[0][0]

    def page(self, limit: int, cursor: str | None = None) -> PlanPage:
        """At most ``limit`` summaries, newest first, after ``cursor`` (a previous page's
        ``next_cursor``; ``None`` starts at the newest)."""
        before = int(cursor) if cursor is not None else None
        with self._lock:
            # One read transaction, so the page and the total describe the same moment.
            self._connection.execute("BEGIN")
            try:
                rows = self._connection.execute(
                    "SELECT seq, id, created_at, summary FROM plans "
                    "WHERE ?1 IS NULL OR seq < ?1 ORDER BY seq DESC LIMIT ?2",
                    (before, limit + 1),
                ).fetchall()
                total = self._connection.execute("SELECT count(*) FROM plans").fetchone()[0]
            finally:
                self._connection.execute("COMMIT")
        more = len(rows) > limit
        rows = rows[:limit]
        items = [
            {"id": plan_id, "created_at": created_at, **json.loads(summary)}
            for _, plan_id, created_at, summary in rows
        ]
        return PlanPage(items, str(rows[-1][0]) if more else None, total)
