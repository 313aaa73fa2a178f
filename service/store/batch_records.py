"""A batch as the plan store keeps it, so that every replica on one database reads the same
progress, and a restart loses none of it:

    batches       id, created_at, total, state (running | done), owner, updated_at
    batch_lines   batch_id -> batches.id (ON DELETE CASCADE), line, plan_id | field + reason

A line's row is its outcome: the stored plan's id, or the field and reason it failed on. The
counts (done, failed) are counted from those rows rather than kept beside them, so they can never
disagree with the lines listed.

``owner`` names the replica planning the batch (for an operator's eyes: host, process) and
``updated_at`` is its heartbeat: the owner moves it at every outcome and every few seconds while
planning
(:data:`service.batch_jobs.HEARTBEAT_S`), so a reader on any replica can tell a batch whose
owner died (``running``, and ``updated_at`` long past) from one that is slow.
"""

from __future__ import annotations

import uuid
from dataclasses import dataclass
from datetime import datetime
from typing import Literal

BatchState = Literal["running", "done"]


def new_batch_id() -> str:
    return str(uuid.uuid4())


@dataclass(frozen=True)
class BatchLine:
    """One line's outcome: ``plan_id`` when it was planned and stored, else ``field`` and
    ``reason`` saying why not."""

    line: int
    plan_id: str | None = None
    field: str | None = None
    reason: str | None = None

    @property
    def failed(self) -> bool:
        return self.plan_id is None


@dataclass(frozen=True)
class BatchRecord:
    """A batch as stored: its row, and the outcomes of the lines done so far, in line order."""

    id: str
    created_at: str
    updated_at: str
    total: int
    state: BatchState
    owner: str
    lines: tuple[BatchLine, ...] = ()

    @property
    def updated(self) -> datetime:
        return datetime.fromisoformat(self.updated_at)

    @property
    def failed(self) -> int:
        return sum(line.failed for line in self.lines)
