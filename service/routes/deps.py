"""What routes receive as dependencies: the app's settings, plan store, planning workers,
embedded autopilot, the vehicles it may talk to and its links to them, the transfer threads and
the upload tracker, and the plan id path parameter they share.

They live on ``app.state`` (set by :func:`service.app.create_app` and its lifespan), so a test
that builds an app with its own :class:`~service.settings.Settings` gets exactly those. The
getters are ``async`` although they never wait: FastAPI runs a plain ``def`` dependency in its
thread pool, and a thread hop per dependency costs more than the whole lookup.
"""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Path, Request

from mavlink.gcs.vehicles import VehicleLinks
from mavlink.mock.autopilot import MockAutopilot
from service.plan_workers import PlanWorkers
from service.settings import Settings
from service.store import PlanStore
from service.targets import Targets
from service.uploads import TransferPool, UploadTracker


async def get_settings(request: Request) -> Settings:
    return request.app.state.settings


async def get_store(request: Request) -> PlanStore:
    return request.app.state.store


async def get_plan_workers(request: Request) -> PlanWorkers:
    return request.app.state.plan_workers


async def get_autopilot(request: Request) -> MockAutopilot | None:
    """The embedded mock autopilot, or ``None`` when the settings leave it off."""
    return request.app.state.autopilot


async def get_uploads(request: Request) -> UploadTracker:
    return request.app.state.uploads


async def get_targets(request: Request) -> Targets:
    return request.app.state.targets


async def get_links(request: Request) -> VehicleLinks:
    return request.app.state.links


async def get_transfer_pool(request: Request) -> TransferPool:
    return request.app.state.transfer_pool


SettingsDep = Annotated[Settings, Depends(get_settings)]
StoreDep = Annotated[PlanStore, Depends(get_store)]
PlanWorkersDep = Annotated[PlanWorkers, Depends(get_plan_workers)]
EmbeddedAutopilot = Annotated[MockAutopilot | None, Depends(get_autopilot)]
Uploads = Annotated[UploadTracker, Depends(get_uploads)]
TargetsDep = Annotated[Targets, Depends(get_targets)]
LinksDep = Annotated[VehicleLinks, Depends(get_links)]
TransferPoolDep = Annotated[TransferPool, Depends(get_transfer_pool)]

PlanId = Annotated[
    str, Path(max_length=64, description="The plan's id, as `POST /plan` returned it.")
]
