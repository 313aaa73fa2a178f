"""``GET /autopilot/mission``: what the embedded mock autopilot holds now.

The mission is downloaded over MAVLink, as any ground station would read it, not taken from
the mock's memory: what this answer shows is what a vehicle on that link would fly. The read
takes its turn on the vehicle's link behind the transfers already waiting (FIFO), so reads,
however many, never starve an upload; it needs the API key when the service has keys.
"""

from __future__ import annotations

import time
from typing import Any

from fastapi import APIRouter

from mavlink.gcs.vehicles import Vehicle, VehicleLinks
from mavlink.mission import item_to_dict
from service.problems.document import ProblemError
from service.problems.mapping import transfers_busy
from service.problems.openapi import problem_responses
from service.routes.deps import EmbeddedAutopilot, LinksDep, TargetsDep, TransferPoolDep
from service.routes.models import AutopilotMission
from service.security import ApiKey
from service.uploads import TransfersBusyError

router = APIRouter(tags=["autopilot"])

#: The time limit of one read: a mission of 724 items downloads in well under a second.
READ_TIMEOUT_S = 10.0


def _download(links: VehicleLinks, vehicle: Vehicle, started: float) -> list:
    with links.session(vehicle, READ_TIMEOUT_S, started=started) as client:
        return client.download()


@router.get(
    "/autopilot/mission",
    response_model=AutopilotMission,
    summary="The mission the embedded autopilot holds",
    responses=problem_responses(401, 404, 409, 502, 503, 504),
)
async def get_autopilot_mission(
    autopilot: EmbeddedAutopilot,
    targets: TargetsDep,
    links: LinksDep,
    pool: TransferPoolDep,
    _: ApiKey,
) -> dict[str, Any]:
    """Downloaded over MAVLink now, after the transfers already waiting for the link."""
    if autopilot is None or targets.embedded is None:
        raise ProblemError(
            404,
            "no-embedded-autopilot",
            "No embedded autopilot",
            "this service runs no embedded autopilot (CURVEPLAN_AUTOPILOT_EMBEDDED is off)",
        )
    started = time.monotonic()
    try:
        items = await pool.run(
            started + READ_TIMEOUT_S, _download, links, targets.embedded, started
        )
    except TransfersBusyError as exc:
        raise transfers_busy(exc) from exc
    return {
        "address": autopilot.url,
        "flavour": autopilot.flavour,
        "count": len(items),
        "items": [item_to_dict(item) for item in items],
    }
