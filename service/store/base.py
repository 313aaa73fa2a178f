"""The plan store's interface, and everything about a plan that does not depend on the database.

A backend (:mod:`service.store.sqlite`, :mod:`service.store.postgres`) stores rows and reads them
back; what goes into a row is decided here, once, so that both backends hand out the same ids,
the same ``created_at`` spelling, the same summaries, JSON text and listing cursors:

    plans          seq (monotone, never reused, in commit order), id, created_at, summary, document
    plan_requests  plan_seq -> plans.seq (ON DELETE CASCADE), request
    batches        id, created_at, total, state, owner, updated_at    (see batch_records)
    batch_lines    batch_id -> batches.id (ON DELETE CASCADE), line, plan_id | field, reason

The request sits in a table of its own because it can be megabytes (dense weight arrays of a big
grid) while listings and reads of a plan never need it; the figures, which redraw a plan, do.

``PlanStore(database)`` opens the backend ``database`` names (a path, ``sqlite:///PATH`` or a
``postgresql://`` URL), so every caller that opened the SQLite file with ``PlanStore(path)``
keeps working and the setting alone chooses the backend.
"""

from __future__ import annotations

import json
import uuid
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import pydantic_core

from service.schemas import PlanRequest
from service.store.batch_records import BatchLine, BatchRecord, BatchState, new_batch_id

_REQUEST_FIELDS = set(PlanRequest.model_fields)

#: Longest wait for the database: another writer's lock, or a free pooled connection.
BUSY_TIMEOUT_S = 5.0


class StoreError(Exception):
    """The store cannot be opened or used; the message names the file or database."""


class StoreUnavailableError(Exception):
    """A database other than SQLite failed during a request: the service answers it, as it
    answers :class:`sqlite3.Error`, with its 503 ``store-unavailable`` problem
    (:mod:`service.problems.handlers`)."""


@dataclass(frozen=True)
class PlanPage:
    """One page of plan summaries, newest first.

    ``next_cursor`` continues the listing after the last item (``None`` on the last page); it is
    a position in the store, so plans created or deleted meanwhile neither repeat nor skip items.
    """

    items: list[dict[str, Any]]
    next_cursor: str | None
    total: int


@dataclass(frozen=True)
class StoredPlan:
    """A plan as stored: the document (``id`` and ``created_at`` first) and its JSON text."""

    document: dict[str, Any]
    json: str


@dataclass(frozen=True)
class NewPlan:
    """The rows of one plan, encoded, as a backend inserts them in one transaction."""

    id: str
    created: datetime
    created_at: str
    summary: str
    document: str
    request: str


@dataclass(frozen=True)
class SummaryRow:
    """One listing row as a backend reads it: its position, id, creation time and summary."""

    seq: int
    id: str
    created_at: str
    summary: str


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


def encode_cursor(seq: int) -> str:
    """The cursor after the plan at ``seq``: opaque to clients (the API only promises digits)."""
    return str(seq)


def decode_cursor(cursor: str | None) -> int | None:
    """The position a cursor continues before; ``None`` starts at the newest plan."""
    if cursor is None:
        return None
    if not cursor.isascii() or not cursor.isdigit() or len(cursor) > 18:
        raise ValueError(f"cursor {cursor!r} is not one a listing handed out")
    return int(cursor)


class PlanStore(ABC):
    """Plans and the requests they were made from, in the database ``database`` names.

    ``clock`` and ``new_id`` are injected so tests can fix creation times and ids. Every method
    is safe to call from many threads at once (FastAPI runs synchronous routes in a pool).
    """

    #: The file or database, as messages name it (never with a password).
    location: str

    def __new__(cls, database: str | Path, *args: Any, **kwargs: Any) -> PlanStore:
        if cls is PlanStore:
            # Here, not at the top: the backends import this module.
            from service.store.backends import backend_for

            cls = backend_for(database)
        return super().__new__(cls)

    def __init__(
        self,
        database: str | Path,
        *,
        clock: Callable[[], datetime] = utc_now,
        new_id: Callable[[], str] = new_plan_id,
    ) -> None:
        self._clock = clock
        self._new_id = new_id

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
        created = self._clock()
        created_at = iso_utc(created)
        stored = {"id": plan_id, "created_at": created_at, **document}
        text = encode_json(stored)
        # Only the plan request's own fields: a subclass (the API's PlanCreate) may carry
        # instructions for this one call, such as an upload, that are not part of the plan.
        request_json = request.model_dump_json(by_alias=True, include=_REQUEST_FIELDS)
        summary = encode_json(summarise(request, document))
        self._insert(NewPlan(plan_id, created, created_at, summary, text, request_json))
        return StoredPlan(stored, text)

    def get(self, plan_id: str) -> dict[str, Any] | None:
        """The stored document (with ``id`` and ``created_at``), or ``None`` for an unknown id."""
        text = self.get_json(plan_id)
        return json.loads(text) if text is not None else None

    def get_request(self, plan_id: str) -> dict[str, Any] | None:
        """:meth:`get_request_json`, decoded."""
        text = self.get_request_json(plan_id)
        return json.loads(text) if text is not None else None

    def page(self, limit: int, cursor: str | None = None) -> PlanPage:
        """At most ``limit`` summaries, newest first, after ``cursor`` (a previous page's
        ``next_cursor``; ``None`` starts at the newest)."""
        if limit < 1:
            raise ValueError(f"limit must be at least 1, not {limit}")
        rows, total = self._page(decode_cursor(cursor), limit + 1)
        more = len(rows) > limit
        rows = rows[:limit]
        items = [
            {"id": row.id, "created_at": row.created_at, **json.loads(row.summary)} for row in rows
        ]
        return PlanPage(items, encode_cursor(rows[-1].seq) if more else None, total)

    # Batches: their progress in the store, so any replica on the database reads it.

    def create_batch(self, total: int, owner: str) -> BatchRecord:
        """A new ``running`` batch of ``total`` lines, planned by the replica ``owner``."""
        now = iso_utc(self._clock())
        record = BatchRecord(new_batch_id(), now, now, total, "running", owner)
        self._insert_batch(record)
        return record

    def record_batch_lines(self, batch_id: str, lines: Sequence[BatchLine]) -> None:
        """Record the outcomes of ``lines`` and move the batch's ``updated_at``, in one
        transaction; a line already recorded keeps its first outcome."""
        if lines:
            self._record_batch_lines(batch_id, lines, iso_utc(self._clock()))

    def finish_batch(self, batch_id: str, state: BatchState = "done") -> None:
        """Set the batch's final ``state``; its ``updated_at`` says when."""
        self._set_batch_state(batch_id, state, iso_utc(self._clock()))

    def heartbeat_batches(self, batch_ids: Sequence[str]) -> int:
        """Move ``updated_at`` of those of ``batch_ids`` still running: their owner is alive,
        if slow. The number of batches touched."""
        if not batch_ids:
            return 0
        return self._touch_batches(batch_ids, iso_utc(self._clock()))

    def get_batch(self, batch_id: str) -> BatchRecord | None:
        """The batch with its lines done so far, in line order; ``None`` for an unknown id."""
        return self._read_batch(batch_id)

    @abstractmethod
    def _insert_batch(self, record: BatchRecord) -> None: ...

    @abstractmethod
    def _record_batch_lines(
        self, batch_id: str, lines: Sequence[BatchLine], updated_at: str
    ) -> None: ...

    @abstractmethod
    def _set_batch_state(self, batch_id: str, state: BatchState, updated_at: str) -> None: ...

    @abstractmethod
    def _touch_batches(self, batch_ids: Sequence[str], updated_at: str) -> int: ...

    @abstractmethod
    def _read_batch(self, batch_id: str) -> BatchRecord | None:
        """The batch's row and its lines from one snapshot."""

    @abstractmethod
    def _insert(self, plan: NewPlan) -> None:
        """Insert both rows of ``plan`` in one transaction, its ``seq`` above every committed
        one (so a listing's later pages never gain a plan created after it started)."""

    @abstractmethod
    def _page(self, before: int | None, limit: int) -> tuple[list[SummaryRow], int]:
        """Up to ``limit`` rows with ``seq < before`` (all when ``None``), highest first, and
        the number of plans, both from one snapshot."""

    @abstractmethod
    def get_json(self, plan_id: str) -> str | None:
        """:meth:`get` as the stored JSON text, not decoded."""

    @abstractmethod
    def get_request_json(self, plan_id: str) -> str | None:
        """The request the plan was made from (every default filled in), as the stored JSON
        text, or ``None``."""

    @abstractmethod
    def exists(self, plan_id: str) -> bool: ...

    @abstractmethod
    def delete(self, plan_id: str) -> bool:
        """Delete a plan and its request; ``False`` when there was no such plan."""

    @abstractmethod
    def count(self) -> int: ...

    @abstractmethod
    def close(self) -> None: ...
