"""``GET /autopilot/mission``: what the embedded mock autopilot holds now.

The mission is downloaded over MAVLink, as any ground station would read it, not taken from
the mock's memory: what this answer shows is what a vehicle on that link would fly.
"""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from mavlink.client import MissionClient
from mavlink.mission import item_to_dict
from service.http_problems import ProblemError, problem_responses
from service.routes.deps import EmbeddedAutopilot, SettingsDep
from service.routes.models import AutopilotMission

router = APIRouter(tags=["autopilot"])


@router.get(
    "/autopilot/mission",
    response_model=AutopilotMission,
    summary="The mission the embedded autopilot holds",
    responses=problem_responses(404, 409, 502, 504),
)
def get_autopilot_mission(autopilot: EmbeddedAutopilot, settings: SettingsDep) -> dict[str, Any]:
    """Downloaded over MAVLink now; 409 while an upload holds the link."""
    if autopilot is None:
        raise ProblemError(
            404,
            "no-embedded-autopilot",
            "No embedded autopilot",
            "this service runs no embedded autopilot (CURVEPLAN_AUTOPILOT_EMBEDDED is off)",
        )
    with MissionClient.connect(autopilot.gcs_url, signing_key=settings.signing_secret()) as client:
        items = client.download(blocking=False)
    return {
        "address": autopilot.url,
        "flavour": autopilot.flavour,
        "count": len(items),
        "items": [item_to_dict(item) for item in items],
    }
