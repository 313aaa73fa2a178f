"""A stored plan's mission: its files, and uploads of it to an autopilot.

``GET /plans/{id}/mission.{waypoints,plan,geojson}`` write the mission as QGC WPL 110,
QGroundControl ``.plan`` or GeoJSON. ``POST /plans/{id}/upload`` flies it to the embedded mock
autopilot or any MAVLink URL and answers when the vehicle has it (and, with ``verify``, when it
was read back equal); ``GET /plans/{id}/upload`` shows that upload's progress while it runs.
"""

from __future__ import annotations

import time
from typing import Annotated, Any, Literal

import anyio
from fastapi import APIRouter, Path
from fastapi.responses import Response
from pydantic import BaseModel, ConfigDict, Field

from mavlink.errors import MissionTransferError
from mavlink.mission import Mission, mission_from_dict
from mavlink.vehicles import Vehicle, VehicleLinks
from service.http_problems import (
    ProblemError,
    mavlink_problem,
    plan_not_found,
    problem_responses,
    transfers_busy,
)
from service.pipeline import MISSION_FILES, mission_file
from service.routes.deps import (
    LinksDep,
    PlanId,
    StoreDep,
    TargetsDep,
    TransferPoolDep,
    Uploads,
)
from service.routes.models import UploadReportDocument, UploadStatusDocument
from service.security import ApiKey
from service.targets import EMBEDDED
from service.uploads import (
    MAX_TIMEOUT_S,
    MIN_TIMEOUT_S,
    TransferPool,
    TransfersBusyError,
    UploadInProgressError,
    UploadTracker,
    report_document,
    upload_mission,
)

router = APIRouter(tags=["missions"])


class UploadRequest(BaseModel):
    """Where to upload a plan's mission, and how carefully."""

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
        default=True, description="Read the mission back and compare it item by item."
    )
    timeout_s: float = Field(
        default=30.0,
        ge=MIN_TIMEOUT_S,
        le=MAX_TIMEOUT_S,
        description="Give up (and cancel) after this many seconds; at least one mission item's "
        "wait for an answer, so that one lost message can be asked for again.",
    )


def stored_mission(document: dict[str, Any]) -> Mission | None:
    """The mission of a stored plan document, or ``None`` when it has none (no origin)."""
    mission = document.get("mission")
    return None if mission is None else mission_from_dict(mission)


def no_mission(plan_id: str, status: int) -> ProblemError:
    return ProblemError(
        status,
        "no-mission",
        "Plan without a mission",
        f"plan {plan_id!r} has no mission: its request gave no origin to place node 1 on the map",
    )


def mission_of(document: dict[str, Any] | None, plan_id: str, status: int) -> Mission:
    """The plan's mission; 404 for an unknown plan, ``status`` for a plan without one."""
    if document is None:
        raise plan_not_found(plan_id)
    mission = stored_mission(document)
    if mission is None:
        raise no_mission(plan_id, status)
    return mission


def perform_upload(
    plan_id: str,
    mission: Mission,
    vehicle: Vehicle,
    spec: UploadRequest,
    links: VehicleLinks,
    uploads: UploadTracker,
    started: float,
) -> dict[str, Any]:
    """Upload ``mission`` to ``vehicle`` within ``spec.timeout_s`` of ``started``, tracked under
    ``plan_id``; the report as JSON data, or the mavlink failure raised as the problem that
    answers it (and recorded as the upload's end)."""
    try:
        status = uploads.begin(plan_id, vehicle.url, len(mission.items))
    except UploadInProgressError as exc:
        raise ProblemError(409, "upload-in-progress", "Upload in progress", str(exc)) from exc
    try:
        report = upload_mission(
            mission,
            vehicle,
            links,
            verify=spec.verify,
            timeout_s=spec.timeout_s,
            started=started,
            progress=status.advance,
        )
    except MissionTransferError as exc:
        problem = mavlink_problem(exc)
        status.fail(problem.document(f"/plans/{plan_id}/upload"))
        raise problem from exc
    document = report_document(report)
    status.succeed(document)
    return document


async def upload_in_pool(
    pool: TransferPool, plan_id: str, mission: Mission, vehicle: Vehicle, spec: UploadRequest,
    links: VehicleLinks, uploads: UploadTracker,
) -> dict[str, Any]:
    """:func:`perform_upload` in a transfer thread; its time limit runs from now."""
    started = time.monotonic()
    try:
        return await pool.run(
            started + spec.timeout_s,
            perform_upload, plan_id, mission, vehicle, spec, links, uploads, started,
        )
    except TransfersBusyError as exc:
        raise transfers_busy(exc) from exc


MissionFormat = Literal[tuple(MISSION_FILES)]


@router.get(
    "/plans/{plan_id}/mission.{fmt}",
    response_class=Response,
    summary="Download a stored plan's mission file",
    responses={
        200: {
            "description": "The mission file, as an attachment named after the plan.",
            "content": {
                "text/plain": {"schema": {"type": "string"}},
                "application/json": {"schema": {"type": "object"}},
                "application/geo+json": {"schema": {"type": "object"}},
            },
        },
        **problem_responses(404, 422, 503),
    },
)
def get_mission_file(
    plan_id: PlanId,
    fmt: Annotated[
        MissionFormat,
        Path(description="`waypoints` (QGC WPL 110), `plan` (QGroundControl), `geojson` "
             "(the mission's points and the flown curve)."),
    ],
    store: StoreDep,
) -> Response:
    document = store.get(plan_id)
    if document is None:
        raise plan_not_found(plan_id)
    text = mission_file(document, fmt)
    if text is None:
        raise no_mission(plan_id, 404)
    return Response(
        text,
        media_type=MISSION_FILES[fmt],
        headers={"Content-Disposition": f'attachment; filename="curveplan-{plan_id}.{fmt}"'},
    )


@router.post(
    "/plans/{plan_id}/upload",
    response_model=UploadReportDocument,
    summary="Upload a stored plan's mission to an autopilot",
    responses=problem_responses(401, 403, 404, 409, 422, 502, 503, 504),
)
async def upload_plan(
    plan_id: PlanId,
    spec: UploadRequest,
    store: StoreDep,
    targets: TargetsDep,
    links: LinksDep,
    pool: TransferPoolDep,
    uploads: Uploads,
    _: ApiKey,
) -> dict[str, Any]:
    """Answers when the vehicle holds the mission (and, with `verify`, it read back equal).
    While it runs, `GET /plans/{plan_id}/upload` shows how far it is."""
    document = await anyio.to_thread.run_sync(store.get, plan_id)
    mission = mission_of(document, plan_id, 409)
    vehicle = targets.vehicle(spec.target, "target")
    return await upload_in_pool(pool, plan_id, mission, vehicle, spec, links, uploads)


@router.get(
    "/plans/{plan_id}/upload",
    response_model=UploadStatusDocument,
    summary="The progress of a stored plan's latest upload",
    responses=problem_responses(401, 404, 422, 503),
)
def get_upload(plan_id: PlanId, store: StoreDep, uploads: Uploads, _: ApiKey) -> dict[str, Any]:
    """Where the upload goes and how far it is; it names a vehicle, so it needs the API key
    when the service has keys."""
    if not store.exists(plan_id):
        raise plan_not_found(plan_id)
    status = uploads.latest(plan_id)
    if status is None:
        raise ProblemError(
            404,
            "no-upload",
            "No upload",
            f"plan {plan_id!r} has not been uploaded since the service started",
        )
    return status
