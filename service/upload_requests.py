"""What an API upload of a stored plan's missions asks for, and how it runs as an HTTP request.

:class:`UploadRequest` is the body of ``POST /plans/{id}/upload`` (and the ``upload`` of
``POST /plan``); :func:`upload_in_pool` runs one in a transfer thread, tracked by the
:class:`~service.uploads.UploadTracker`, owning the vehicle's link among replicas meanwhile
(:mod:`service.link_locks`), and raises its failure as the problem that answers it.
Both the missions and the plans routers use these, so they live below the routers; the upload
itself, with no HTTP in it, is :mod:`service.uploads`.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from mavlink.gcs.vehicles import Vehicle, VehicleLinks
from mavlink.mission.files import PlanFile
from service.link_locks import LinkHeldElsewhere, LinkLocks
from service.pipeline import stored_missions
from service.problems.document import ProblemError
from service.problems.mapping import mavlink_problem, plan_not_found, transfers_busy
from service.targets import EMBEDDED
from service.uploads import (
    MAX_TIMEOUT_S,
    MIN_TIMEOUT_S,
    PlanUploadError,
    TransferPool,
    TransfersBusyError,
    UploadInProgressError,
    UploadTracker,
    plan_transfers,
    reports_document,
    upload_plan,
)


class UploadRequest(BaseModel):
    """Where to upload a plan's mission (and its fence and rally points), and how carefully."""

    model_config = ConfigDict(
        extra="forbid",
        strict=True,
        json_schema_extra={"examples": [{"target": "embedded", "verify": True, "timeout_s": 30}]},
    )

    target: str = Field(
        default=EMBEDDED,
        min_length=1,
        max_length=256,
        description="`embedded` (this service's mock autopilot) or the MAVLink connection URL "
        "of a vehicle the operator allows (`CURVEPLAN_AUTOPILOT_TARGETS`): `udpout:HOST:PORT`, "
        "`udpin:HOST:PORT`, `tcp:HOST:PORT`, `serial:DEVICE:BAUD`.",
    )
    verify: bool = Field(
        default=True,
        description="Read each mission type back and compare it item by item (fence and rally "
        "items by what both ArduPilot and PX4 keep of them).",
    )
    timeout_s: float = Field(
        default=30.0,
        ge=MIN_TIMEOUT_S,
        le=MAX_TIMEOUT_S,
        description="Give up (and cancel) after this many seconds, for the mission, fence and "
        "rally points together; at least one mission item's wait for an answer, so that one "
        "lost message can be asked for again.",
    )


def no_mission(plan_id: str, status: int) -> ProblemError:
    return ProblemError(
        status,
        "no-mission",
        "Plan without a mission",
        f"plan {plan_id!r} has no mission: its request gave no origin to place node 1 on the map",
    )


def missions_of(document: dict[str, Any] | None, plan_id: str, status: int) -> PlanFile:
    """The plan's mission, fence and rally points; 404 for an unknown plan, ``status`` for a
    plan without a mission."""
    if document is None:
        raise plan_not_found(plan_id)
    missions = stored_missions(document)
    if missions is None:
        raise no_mission(plan_id, status)
    return missions


@contextmanager
def _owned_link(locks: LinkLocks, url: str) -> Iterator[None]:
    """Hold ``url``'s link among replicas for the block; a link another replica owns is the
    409 that answers it."""
    with ExitStack() as owned:
        try:
            owned.enter_context(locks.hold(url))
        except LinkHeldElsewhere as exc:
            raise mavlink_problem(exc) from exc
        yield


def perform_upload(
    plan_id: str,
    missions: PlanFile,
    vehicle: Vehicle,
    spec: UploadRequest,
    links: VehicleLinks,
    uploads: UploadTracker,
    started: float,
    locks: LinkLocks,
) -> dict[str, Any]:
    """Upload ``missions`` to ``vehicle`` within ``spec.timeout_s`` of ``started``, tracked
    under ``plan_id``, owning the vehicle's link among replicas (``locks``) meanwhile; the answer
    as JSON data, or the mavlink failure raised as the problem that answers it (its detail
    naming the type that failed and what was uploaded before it), recorded as the upload's end.

    A link another replica owns is a 409 before anything is tracked: this replica has not
    begun an upload, and the plan's previous one stays in view."""
    with _owned_link(locks, vehicle.url):
        transfers = plan_transfers(missions)
        total = sum(len(mission.items) for _, mission in transfers)
        try:
            status = uploads.begin(plan_id, vehicle.url, total, [kind for kind, _ in transfers])
        except UploadInProgressError as exc:
            raise ProblemError(409, "upload-in-progress", "Upload in progress", str(exc)) from exc
        try:
            reports = upload_plan(
                missions,
                vehicle,
                links,
                verify=spec.verify,
                timeout_s=spec.timeout_s,
                started=started,
                progress=status.advance,
                on_report=status.record,
            )
        except PlanUploadError as exc:
            cause = mavlink_problem(exc.cause)
            problem = ProblemError(
                cause.status_code, cause.kind, cause.title, str(exc), errors=cause.errors,
                headers=cause.headers,
            )
            status.fail(problem.document(f"/plans/{plan_id}/upload"), exc.kind)
            raise problem from exc
        document = reports_document(reports)
        status.succeed(document)
        return document


async def upload_in_pool(
    pool: TransferPool, plan_id: str, missions: PlanFile, vehicle: Vehicle,
    spec: UploadRequest, links: VehicleLinks, uploads: UploadTracker,
) -> dict[str, Any]:
    """:func:`perform_upload` in a transfer thread, under the pool's link locks; its time
    limit runs from now."""
    started = time.monotonic()
    try:
        return await pool.run(
            started + spec.timeout_s,
            perform_upload, plan_id, missions, vehicle, spec, links, uploads, started,
            pool.link_locks,
        )
    except TransfersBusyError as exc:
        raise transfers_busy(exc) from exc
