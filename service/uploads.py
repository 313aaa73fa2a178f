"""Uploading a stored plan's mission to an autopilot, and what an upload in flight has done.

:func:`upload_mission` runs one upload on the vehicle's one link (from
:class:`mavlink.gcs.vehicles.VehicleLinks`), bounded by a deadline; :class:`UploadTracker` keeps the
latest upload of each plan (progress while it runs, then its report or its problem) so that
``GET /plans/{id}/upload`` can show it. The tracker lives in memory: an upload is an exchange
with a vehicle now, not a record to keep.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from datetime import datetime
from typing import Any, Literal, TypeVar

import anyio

from mavlink.gcs.client import UploadReport
from mavlink.gcs.vehicles import Vehicle, VehicleLinks
from mavlink.mission import Mission
from mavlink.protocol.timing import Timing
from service.store import iso_utc, utc_now

UploadState = Literal["running", "succeeded", "failed"]
T = TypeVar("T")

#: Transfers that run at once. Each waits on a vehicle in a thread of its own for up to its
#: time limit; apart from the threads that answer requests, so that no number of transfers in
#: flight can leave ``/health`` or a plan waiting for a thread.
TRANSFER_THREADS = 16

#: The shortest deadline an upload accepts: the protocol's shortest wait, for one mission item
#: before it is asked for again. A deadline shorter than that cannot outlast one lost message.
MIN_TIMEOUT_S = Timing().item_timeout
#: The longest: ten minutes carries a full 724-item mission over a slow, lossy radio.
MAX_TIMEOUT_S = 600.0


class UploadInProgressError(Exception):
    """The plan is being uploaded already; the message says where to."""


def upload_mission(
    mission: Mission,
    vehicle: Vehicle,
    links: VehicleLinks,
    *,
    verify: bool,
    timeout_s: float,
    started: float | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> UploadReport:
    """Upload ``mission`` to ``vehicle`` over its link in ``links``, all of it (the wait for
    the link included) within ``timeout_s`` seconds of ``started`` (``time.monotonic()``;
    default now).

    Past that the transfer is cancelled (the vehicle keeps its previous mission) and
    :class:`~mavlink.errors.TransferTimeout` raised; a vehicle busy with other transfers for
    all that time is :class:`~mavlink.errors.LinkBusy`. Every other failure is the
    :mod:`mavlink` error that caused it.
    """
    with links.session(vehicle, timeout_s, started=started) as client:
        return client.upload(mission.items, verify=verify, progress=progress)


class TransfersBusyError(Exception):
    """Every transfer thread stayed busy for all of an operation's time limit."""


class TransferPool:
    """Threads for the operations that talk to vehicles, at most ``threads`` at once; create
    it in the service's event loop."""

    def __init__(self, threads: int = TRANSFER_THREADS) -> None:
        self._admitted = anyio.CapacityLimiter(threads)
        # The threads themselves: as many as are admitted, so taking one never waits.
        self._threads = anyio.CapacityLimiter(threads)

    async def run(self, deadline: float, call: Callable[..., T], *args: Any) -> T:
        """``call(*args)`` in a transfer thread, once one is free before ``deadline``
        (``time.monotonic()``); :class:`TransfersBusyError` when none is."""
        # Only the wait for a thread is cancelled at the deadline: a transfer that has begun
        # ends by its own time limit, and its outcome must not be lost to a cancellation.
        try:
            with anyio.fail_after(max(deadline - time.monotonic(), 0.0)):
                await self._admitted.acquire()
        except TimeoutError:
            raise TransfersBusyError(
                f"all {self._admitted.total_tokens:g} transfer threads stayed busy for all of "
                "this operation's time limit"
            ) from None
        try:
            return await anyio.to_thread.run_sync(call, *args, limiter=self._threads)
        finally:
            self._admitted.release()


def report_document(report: UploadReport) -> dict[str, Any]:
    """An upload report as JSON-ready data."""
    document = asdict(report)
    document["mission_type"] = int(report.mission_type)
    document["duration_s"] = round(report.duration_s, 6)
    return document


@dataclass
class UploadStatus:
    """One upload: where to, how far, and how it ended. Safe to update from the uploading
    thread while others read it."""

    plan_id: str
    target: str
    total: int
    started_at: str
    _clock: Callable[[], datetime] = field(repr=False)
    state: UploadState = "running"
    done: int = 0
    finished_at: str | None = None
    report: dict[str, Any] | None = None
    problem: dict[str, Any] | None = None
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def advance(self, done: int, total: int) -> None:
        """The vehicle has confirmed ``done`` of ``total`` items (a progress callback)."""
        with self._lock:
            self.done, self.total = done, total

    def succeed(self, report: dict[str, Any]) -> None:
        with self._lock:
            self.state, self.report, self.done = "succeeded", report, self.total
            self.finished_at = iso_utc(self._clock())

    def fail(self, problem: dict[str, Any]) -> None:
        with self._lock:
            self.state, self.problem = "failed", problem
            self.finished_at = iso_utc(self._clock())

    def document(self) -> dict[str, Any]:
        with self._lock:
            return {
                "plan_id": self.plan_id,
                "target": self.target,
                "state": self.state,
                "done": self.done,
                "total": self.total,
                "started_at": self.started_at,
                "finished_at": self.finished_at,
                "report": self.report,
                "problem": self.problem,
            }


class UploadTracker:
    """The latest upload of each plan, for the plans uploaded most recently (``keep`` of them).

    ``clock`` is injected so tests can fix the times.
    """

    def __init__(self, *, keep: int = 1000, clock: Callable[[], datetime] = utc_now) -> None:
        self._keep = keep
        self._clock = clock
        self._lock = threading.Lock()
        self._latest: OrderedDict[str, UploadStatus] = OrderedDict()

    def begin(self, plan_id: str, target: str, total: int) -> UploadStatus:
        """Record a new upload of ``plan_id``; it replaces the plan's previous one, unless that
        one still runs (:class:`UploadInProgressError`): its progress must stay in view."""
        status = UploadStatus(plan_id, target, total, iso_utc(self._clock()), self._clock)
        with self._lock:
            previous = self._latest.pop(plan_id, None)
            if previous is not None and previous.state == "running":
                self._latest[plan_id] = previous
                raise UploadInProgressError(
                    f"plan {plan_id!r} is being uploaded to {previous.target}; try again when "
                    "that upload has finished"
                )
            self._latest[plan_id] = status
            while len(self._latest) > self._keep:
                self._latest.popitem(last=False)
        return status

    def latest(self, plan_id: str) -> dict[str, Any] | None:
        """The plan's latest upload as a document, or ``None`` when it was never uploaded."""
        with self._lock:
            status = self._latest.get(plan_id)
        return status.document() if status is not None else None

    def forget(self, plan_id: str) -> None:
        with self._lock:
            self._latest.pop(plan_id, None)
