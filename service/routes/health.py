"""``GET /health``: is the service able to plan, store and fly right now."""

from __future__ import annotations

import functools
import sqlite3
from importlib.metadata import PackageNotFoundError, version
from typing import Literal

from fastapi import APIRouter
from fastapi.responses import JSONResponse
from pydantic import BaseModel, ConfigDict, Field

from service.routes.deps import EmbeddedAutopilot, StoreDep

router = APIRouter(tags=["health"])


@functools.cache  # reading package metadata takes a millisecond; it cannot change while running
def curveplan_version() -> str:
    try:
        return version("curveplan")
    except PackageNotFoundError:  # running from a source tree that was never installed
        return "0+unknown"


STORE_EXAMPLE = {"ok": True, "plans": 3}
AUTOPILOT_EXAMPLE = {"embedded": True, "address": "udpin:127.0.0.1:14550", "state": "running"}
HEALTH_EXAMPLE = {
    "status": "ok",
    "version": "0.1.0",
    "store": STORE_EXAMPLE,
    "autopilot": AUTOPILOT_EXAMPLE,
}


class StoreHealth(BaseModel):
    """The plan store's state."""

    model_config = ConfigDict(json_schema_extra={"examples": [STORE_EXAMPLE]})

    ok: bool = Field(description="Whether the store answered a query.")
    plans: int | None = Field(description="How many plans it holds; null when not ok.")


class AutopilotHealth(BaseModel):
    """The embedded mock autopilot's state."""

    model_config = ConfigDict(json_schema_extra={"examples": [AUTOPILOT_EXAMPLE]})

    embedded: bool = Field(description="Whether this service runs a mock autopilot.")
    address: str | None = Field(description="Where it listens; null when not embedded.")
    state: Literal["off", "running", "stopped"] = Field(
        description="`off`: not embedded; `running`: answering; `stopped`: it ended."
    )


class Health(BaseModel):
    """The service's health; answered with 503 when `status` is `degraded`."""

    model_config = ConfigDict(json_schema_extra={"examples": [HEALTH_EXAMPLE]})

    status: Literal["ok", "degraded"] = Field(description="`ok` when every part is well.")
    version: str = Field(description="The curveplan version serving.")
    store: StoreHealth = Field(description="The plan store.")
    autopilot: AutopilotHealth = Field(description="The embedded mock autopilot.")


@router.get(
    "/health",
    response_model=Health,
    summary="Service health",
    responses={503: {"model": Health, "description": "Some part is not well."}},
)
def health(store: StoreDep, embedded: EmbeddedAutopilot) -> JSONResponse:
    try:
        store_health = StoreHealth(ok=True, plans=store.count())
    except sqlite3.Error:
        store_health = StoreHealth(ok=False, plans=None)
    autopilot = AutopilotHealth(
        embedded=embedded is not None,
        address=embedded.url if embedded is not None else None,
        state="off" if embedded is None else "running" if embedded.wait(0) else "stopped",
    )
    healthy = store_health.ok and autopilot.state != "stopped"
    document = Health(
        status="ok" if healthy else "degraded",
        version=curveplan_version(),
        store=store_health,
        autopilot=autopilot,
    )
    return JSONResponse(document.model_dump(mode="json"), status_code=200 if healthy else 503)
