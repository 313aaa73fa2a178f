"""Uploading a plan's missions to an autopilot, and what an upload in flight has done.

:func:`upload_plan` uploads a plan's flight plan, fence and rally points (those it has, in that
order, each a transfer of its own) in one session on the vehicle's one link (from
:class:`mavlink.gcs.vehicles.VehicleLinks`), bounded by one deadline; :class:`UploadTracker`
keeps the latest upload of each plan (progress while it runs, each type's report as it ends,
then the answer or the problem) so that ``GET /plans/{id}/upload`` can show it. The tracker
lives in memory: an upload is an exchange with a vehicle now, not a record to keep.

A type the plan lacks is not uploaded: the vehicle keeps the fence or rally points it has
(clearing them is the operator's call, not a side effect of a plan without zones). Each
transfer replaces its type whole or not at all, as the protocol has the vehicle do; the first
that fails ends the upload (:class:`PlanUploadError` says which, and what was uploaded before it),
so that a vehicle never holds the rally points of a plan whose fence it refused.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from datetime import datetime
from typing import Any, Literal, TypeVar

import anyio

from mavlink.errors import MavlinkError
from mavlink.gcs.client import UploadReport
from mavlink.gcs.vehicles import Vehicle, VehicleLinks
from mavlink.mission import Mission
from mavlink.mission.files import PlanFile
from mavlink.mission.items import MissionType
from mavlink.protocol.timing import Timing
from service.link_locks import LinkLocks
from service.store import iso_utc, utc_now

UploadState = Literal["running", "succeeded", "failed"]
#: The mission types of a plan, by their names in documents, in the order they are uploaded:
#: the flight plan first (what the upload is for; a fence refused after it leaves it on the
#: vehicle, and the answer says so), then the fence that bounds it, then the rally points.
MissionKind = Literal["mission", "fence", "rally"]
MISSION_KINDS: tuple[MissionKind, ...] = ("mission", "fence", "rally")
_MISSION_TYPES = {
    "mission": MissionType.MISSION,
    "fence": MissionType.FENCE,
    "rally": MissionType.RALLY,
}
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


def plan_transfers(plan: PlanFile) -> list[tuple[MissionKind, Mission]]:
    """The missions of ``plan`` an upload sends, in order: the flight plan, then the fence and
    the rally points, those it has."""
    missions = {"mission": plan.mission, "fence": plan.fence, "rally": plan.rally}
    return [(kind, missions[kind]) for kind in MISSION_KINDS if missions[kind] is not None]


class PlanUploadError(Exception):
    """The transfer of one mission type (``kind``) failed with ``cause``, a :mod:`mavlink`
    error; ``reports`` holds the types uploaded before it and ``skipped`` those not tried. The
    message names all three, as an operator needs to know what the vehicle now holds."""

    def __init__(
        self,
        kind: MissionKind,
        cause: MavlinkError,
        reports: Mapping[MissionKind, UploadReport],
        skipped: list[MissionKind],
    ) -> None:
        done = ", ".join(f"{name} ({report.items} items)" for name, report in reports.items())
        super().__init__(
            f"{kind}: {cause}"
            + (f"; uploaded before it: {done}" if done else "")
            + (f"; not uploaded: {', '.join(skipped)}" if skipped else "")
        )
        self.kind = kind
        self.cause = cause
        self.reports = dict(reports)
        self.skipped = skipped


def upload_plan(
    plan: PlanFile,
    vehicle: Vehicle,
    links: VehicleLinks,
    *,
    verify: bool,
    timeout_s: float,
    started: float | None = None,
    progress: Callable[[int, int], None] | None = None,
    on_report: Callable[[MissionKind, UploadReport], None] | None = None,
) -> dict[MissionKind, UploadReport]:
    """Upload ``plan``'s missions (:func:`plan_transfers`) to ``vehicle`` over its link in
    ``links``, one after the other in one session (no other operation comes between them), all
    of it (the wait for the link included) within ``timeout_s`` seconds of ``started``
    (``time.monotonic()``; default now). ``progress(done, total)`` counts the items of all of
    them; ``on_report(kind, report)`` is called as each ends. Returns the report of each type.

    Past the time limit the transfer is cancelled (the vehicle keeps that type's previous
    contents) and :class:`~mavlink.errors.TransferTimeout` is the cause; a vehicle busy with
    other transfers for all that time is :class:`~mavlink.errors.LinkBusy`. Any failure is
    raised as :class:`PlanUploadError`, naming the type it ended in and the :mod:`mavlink` error.
    """
    transfers = plan_transfers(plan)
    total = sum(len(mission.items) for _, mission in transfers)
    reports: dict[MissionKind, UploadReport] = {}
    kind = transfers[0][0]
    try:
        with links.session(vehicle, timeout_s, started=started) as client:
            for kind, mission in transfers:
                before = sum(report.items for report in reports.values())
                step = None if progress is None else _offset(progress, before, total)
                report = client.upload(
                    mission.items, _MISSION_TYPES[kind], verify=verify, progress=step
                )
                reports[kind] = report
                if on_report is not None:
                    on_report(kind, report)
    except MavlinkError as exc:
        skipped = [name for name, _ in transfers if name not in reports and name != kind]
        raise PlanUploadError(kind, exc, reports, skipped) from exc
    return reports


def _offset(
    progress: Callable[[int, int], None], before: int, total: int
) -> Callable[[int, int], None]:
    """One transfer's progress as the whole upload's: ``before`` items already sent."""
    return lambda done, _: progress(before + done, total)


class TransfersBusyError(Exception):
    """Every transfer thread stayed busy for all of an operation's time limit."""


class TransferPool:
    """Threads for the operations that talk to vehicles, at most ``threads`` at once, and the
    links this replica owns among replicas (``link_locks``; none by default, as with one
    replica on SQLite); create it in the service's event loop."""

    def __init__(
        self, threads: int = TRANSFER_THREADS, *, link_locks: LinkLocks | None = None
    ) -> None:
        self.link_locks = link_locks if link_locks is not None else LinkLocks()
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
    """One transfer's report as JSON-ready data."""
    document = asdict(report)
    document["mission_type"] = int(report.mission_type)
    document["duration_s"] = round(report.duration_s, 6)
    return document


def reports_document(reports: Mapping[MissionKind, UploadReport]) -> dict[str, Any]:
    """An upload's answer: the flight plan's report at the top (the answer before plans had
    fences, which clients read), and ``reports`` of every type, ``None`` for those the plan
    lacks (not uploaded: the vehicle keeps its own)."""
    documents = {kind: report_document(report) for kind, report in reports.items()}
    return documents["mission"] | {"reports": {kind: documents.get(kind) for kind in MISSION_KINDS}}


@dataclass
class UploadStatus:
    """One upload: where to, which types, how far, and how it ended. Safe to update from the
    uploading thread while others read it."""

    plan_id: str
    target: str
    types: list[MissionKind]
    total: int
    started_at: str
    _clock: Callable[[], datetime] = field(repr=False)
    state: UploadState = "running"
    done: int = 0
    finished_at: str | None = None
    reports: dict[MissionKind, dict[str, Any] | None] = field(
        default_factory=lambda: dict.fromkeys(MISSION_KINDS)
    )
    failed: MissionKind | None = None
    report: dict[str, Any] | None = None
    problem: dict[str, Any] | None = None
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def advance(self, done: int, total: int) -> None:
        """The vehicle has confirmed ``done`` of ``total`` items (a progress callback)."""
        with self._lock:
            self.done, self.total = done, total

    def record(self, kind: MissionKind, report: UploadReport) -> None:
        """The transfer of ``kind`` has ended with ``report`` (an ``on_report`` callback)."""
        with self._lock:
            self.reports[kind] = report_document(report)

    def succeed(self, report: dict[str, Any]) -> None:
        with self._lock:
            self.state, self.report, self.done = "succeeded", report, self.total
            self.finished_at = iso_utc(self._clock())

    def fail(self, problem: dict[str, Any], kind: MissionKind) -> None:
        """The transfer of ``kind`` failed with ``problem``."""
        with self._lock:
            self.state, self.problem, self.failed = "failed", problem, kind
            self.finished_at = iso_utc(self._clock())

    def document(self) -> dict[str, Any]:
        with self._lock:
            return {
                "plan_id": self.plan_id,
                "target": self.target,
                "types": list(self.types),
                "state": self.state,
                "done": self.done,
                "total": self.total,
                "started_at": self.started_at,
                "finished_at": self.finished_at,
                "reports": dict(self.reports),
                "failed": self.failed,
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

    def begin(
        self, plan_id: str, target: str, total: int, types: list[MissionKind]
    ) -> UploadStatus:
        """Record a new upload of ``plan_id``, of ``total`` items of the mission ``types``; it
        replaces the plan's previous one, unless that one still runs
        (:class:`UploadInProgressError`): its progress must stay in view."""
        status = UploadStatus(
            plan_id, target, list(types), total, iso_utc(self._clock()), self._clock
        )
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
