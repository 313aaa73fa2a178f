"""Uploading a stored plan's mission to an autopilot, and what an upload in flight has done.

:func:`upload_mission` runs one upload with :class:`mavlink.client.MissionClient`, bounded by a
deadline; :class:`UploadTracker` keeps the latest upload of each plan (progress while it runs,
then its report or its problem) so that ``GET /plans/{id}/upload`` can show it. The tracker
lives in memory: an upload is an exchange with a vehicle now, not a record to keep.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from datetime import datetime
from typing import Any, Literal

from mavlink.client import MissionClient, UploadReport
from mavlink.errors import TransferCancelled, TransferTimeout
from mavlink.mission import Mission
from mavlink.timing import Timing
from service.store import iso_utc, utc_now

UploadState = Literal["running", "succeeded", "failed"]

#: The shortest deadline an upload accepts: the protocol's shortest wait, for one mission item
#: before it is asked for again. A deadline shorter than that cannot outlast one lost message.
MIN_TIMEOUT_S = Timing().item_timeout
#: The longest: ten minutes carries a full 724-item mission over a slow, lossy radio.
MAX_TIMEOUT_S = 600.0


class UploadInProgressError(Exception):
    """The plan is being uploaded already; the message says where to."""


def upload_mission(
    mission: Mission,
    url: str,
    *,
    verify: bool,
    timeout_s: float,
    signing_key: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> UploadReport:
    """Upload ``mission`` to the vehicle at ``url`` within ``timeout_s`` seconds.

    The link is not waited for: when another transfer holds it, :class:`~mavlink.errors.
    LinkBusy` is raised at once. Past the deadline the transfer is cancelled (the vehicle is
    told, and keeps its previous mission) and :class:`~mavlink.errors.TransferTimeout` raised.
    Every other failure is the :mod:`mavlink` error that caused it.
    """
    with MissionClient.connect(url, signing_key=signing_key) as client:
        expired = threading.Event()

        def expire() -> None:
            expired.set()
            client.cancel()

        deadline = threading.Timer(timeout_s, expire)
        deadline.start()
        try:
            return client.upload(mission.items, verify=verify, progress=progress, blocking=False)
        except TransferCancelled as exc:
            if not expired.is_set():
                raise
            raise TransferTimeout(
                f"the upload to {url} did not finish within timeout_s = {timeout_s} s; "
                "it was cancelled and the vehicle keeps its previous mission",
                result=exc.result,
            ) from exc
        finally:
            deadline.cancel()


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
