"""A stored plan's mission: its files, and uploads of it to an autopilot.

``GET /plans/{id}/mission.{waypoints,plan,geojson}`` write the mission as QGC WPL 110,
QGroundControl ``.plan`` or GeoJSON, the last two with the plan's fence and rally points.
``POST /plans/{id}/upload`` sends the mission, then the fence and the rally points the plan has,
to the embedded mock autopilot or any MAVLink URL, and answers when the vehicle has them (and,
with ``verify``, when each was read back equal); ``GET /plans/{id}/upload`` shows that upload's
progress while it runs.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

import anyio
from fastapi import APIRouter, Path
from fastapi.responses import Response

from service.pipeline import MISSION_FILES, mission_file
from service.problems.document import ProblemError
from service.problems.mapping import plan_not_found
from service.problems.openapi import problem_responses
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
from service.upload_requests import UploadRequest, missions_of, no_mission, upload_in_pool

router = APIRouter(tags=["missions"])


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
        Path(description="`waypoints` (QGC WPL 110: the flight plan alone), `plan` "
             "(QGroundControl: with the fence and rally points), `geojson` (the mission's "
             "points, the flown curve, the fence's zones and the rally points)."),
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
    summary="Upload a stored plan's mission, fence and rally points to an autopilot",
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
    """Answers when the vehicle holds the mission, then the fence and the rally points the
    plan has (and, with `verify`, each read back equal): one transfer each, in that order, in
    one turn on the vehicle's link. A type the plan lacks is not sent: the vehicle keeps its
    own (`reports` shows it null). Each transfer replaces its type whole or not at all; the
    first that fails ends the upload, and the problem's `detail` names its type, why, and what
    was uploaded before it. While it runs, `GET /plans/{plan_id}/upload` shows how far it is."""
    document = await anyio.to_thread.run_sync(store.get, plan_id)
    missions = missions_of(document, plan_id, 409)
    vehicle = targets.vehicle(spec.target, "target")
    return await upload_in_pool(pool, plan_id, missions, vehicle, spec, links, uploads)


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
