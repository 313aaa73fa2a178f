"""What routes receive as dependencies: the app's settings, plan store, planning workers,
embedded autopilot, the vehicles it may talk to and its links to them, the transfer threads and
the upload tracker, and the plan id path parameter they share.

They live on ``app.state`` (set by :func:`service.app.create_app` and its lifespan), so a test
that builds an app with its own :class:`~service.settings.Settings` gets exactly those. Each is
read by one getter, ``async`` although it never waits: FastAPI runs a plain ``def`` dependency
in its thread pool, and a thread hop per dependency costs more than the whole lookup.
"""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import Depends, Path, Request

from mavlink.gcs.vehicles import VehicleLinks
from mavlink.mock.autopilot import MockAutopilot
from service.plan_workers import PlanWorkers
from service.settings import Settings
from service.store import PlanStore
from service.targets import Targets
from service.uploads import TransferPool, UploadTracker


def _app_state(name: str) -> Any:
    """The dependency that gives ``app.state.<name>``."""

    async def get(request: Request) -> Any:
        return getattr(request.app.state, name)

    return Depends(get)


SettingsDep = Annotated[Settings, _app_state("settings")]
StoreDep = Annotated[PlanStore, _app_state("store")]
PlanWorkersDep = Annotated[PlanWorkers, _app_state("plan_workers")]
#: The embedded mock autopilot, or ``None`` when the settings leave it off.
EmbeddedAutopilot = Annotated[MockAutopilot | None, _app_state("autopilot")]
Uploads = Annotated[UploadTracker, _app_state("uploads")]
TargetsDep = Annotated[Targets, _app_state("targets")]
LinksDep = Annotated[VehicleLinks, _app_state("links")]
TransferPoolDep = Annotated[TransferPool, _app_state("transfer_pool")]

PlanId = Annotated[
    str, Path(max_length=64, description="The plan's id, as `POST /plan` returned it.")
]
