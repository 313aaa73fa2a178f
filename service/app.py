"""The FastAPI app, assembled: settings, error handlers, body limit, routers, lifespan.

Nothing here handles a request; each router (``service.routes``) owns one resource. The CLI's
``curveplan serve`` and ``curveplan openapi`` call :func:`serve` and :func:`write_openapi`.
"""

from __future__ import annotations

import gc
import json
from collections.abc import AsyncIterator, Iterator
from contextlib import AsyncExitStack, ExitStack, asynccontextmanager, contextmanager
from pathlib import Path
from typing import Any

import anyio
import uvicorn
from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi

from mavlink.gcs.vehicles import VehicleLinks
from mavlink.mock.autopilot import MockAutopilot
from service.batch_jobs import Batches, BatchPlanner, DaskPlanner, WorkersPlanner, dask_client
from service.http_methods import HttpMethods
from service.http_server import header_timeout_protocol
from service.link_locks import link_locks_for
from service.plan_workers import PlanWorkers
from service.problems.handlers import install_problem_handlers
from service.problems.openapi import add_problem_schemas
from service.request_guards import ApiKeyBeforeBody, BodyReadTimeout, BodySizeLimit
from service.routes import autopilot, batches, health, missions, plans, views
from service.settings import Settings
from service.store import PlanStore
from service.targets import Targets
from service.uploads import TransferPool, UploadTracker

#: How long stopping the server waits for the requests in flight (an upload may run minutes).
SHUTDOWN_GRACE_S = 5.0

#: The committed OpenAPI document; a test fails when it differs from the app's.
OPENAPI_PATH = Path(__file__).resolve().parent.parent / "openapi" / "openapi.json"

DESCRIPTION = """\
Plans drone missions on weighted grids: the permutation method of *Multi-Objectives Path
Planning using Bézier Curve* and exact solvers that agree with it, a Bézier curve through the
path, waypoints at equal arc length, and a MAVLink mission.

Every error is an `application/problem+json` document naming the offending field. When the
service is configured with API keys, requests that create, delete or upload, and those that read
a vehicle (`/autopilot/mission`, an upload's progress), need `Authorization: Bearer <key>`.
Uploads go only to the vehicles the operator allows (`CURVEPLAN_AUTOPILOT_TARGETS`); any other
target is a 403.
"""


def start_embedded_autopilot(settings: Settings) -> MockAutopilot:
    """The mock autopilot the service embeds, started on ``settings.autopilot_address``."""
    return MockAutopilot(settings.autopilot_address, signing_key=settings.signing_secret()).start()


@contextmanager
def startup_objects_frozen() -> Iterator[None]:
    """Keep what exists once the service has started out of the garbage collector's full
    collections while it serves, and hand it back after.

    The imports and the started app are some 190,000 objects that live as long as the service;
    a full collection walks every one, and requests in flight (their documents survive the
    younger collections) set one off every couple of seconds under load: 80 to 130 ms with the
    event loop stopped, the worst of POST /plan's latencies. Frozen (:func:`gc.freeze`, which
    moves lists and walks nothing), they are no longer walked. Unfrozen at the end, so that an
    app started and stopped in a longer-lived process (a test) leaves the collector as it found
    it, and what garbage was frozen with them is collected then. (No collection before: it
    would cost each start as much as one of those pauses, for the little garbage of a start.)
    """
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()


@asynccontextmanager
async def _lifespan(app: FastAPI) -> AsyncIterator[None]:
    settings: Settings = app.state.settings
    with ExitStack() as stack:
        app.state.store = stack.enter_context(PlanStore(settings.database))
        app.state.plan_workers = stack.enter_context(
            PlanWorkers(settings.planning_workers, settings.limits())
        )
        app.state.autopilot = None
        if settings.autopilot_embedded:
            app.state.autopilot = start_embedded_autopilot(settings)
            stack.callback(app.state.autopilot.stop)
        # In a thread: an allowed target's host name is looked up, which may take seconds.
        app.state.targets = await anyio.to_thread.run_sync(
            Targets.from_settings,
            settings.autopilot_targets,
            settings.autopilot_address,
            app.state.autopilot.gcs_url if app.state.autopilot is not None else None,
        )
        # Entered before the links, so released after them: a transfer still running is
        # cancelled before another replica may take its link.
        link_locks = stack.enter_context(link_locks_for(app.state.store))
        # Closed before the embedded autopilot stops: operations still running are cancelled.
        app.state.links = stack.enter_context(VehicleLinks(signing_key=settings.signing_secret()))
        app.state.transfer_pool = TransferPool(link_locks=link_locks)
        async with AsyncExitStack() as background:
            # Closed first: the batches still planning are cancelled, then the Dask client.
            if settings.dask_scheduler is None:
                planner: BatchPlanner = WorkersPlanner(app.state.plan_workers)
            else:
                client = await background.enter_async_context(
                    dask_client(settings.dask_scheduler)
                )
                planner = DaskPlanner(client, settings.limits())
            app.state.batches = await background.enter_async_context(
                Batches(planner, app.state.store, settings.max_batches_in_flight).running()
            )
            with startup_objects_frozen():
                yield


def create_app(settings: Settings | None = None) -> FastAPI:
    """The curveplan API with ``settings`` (default: read from ``CURVEPLAN_*`` variables).

    Creating the app touches nothing; the store opens when the app starts (its lifespan).
    """
    settings = settings if settings is not None else Settings()
    app = FastAPI(
        title="curveplan",
        version=health.curveplan_version(),
        description=DESCRIPTION,
        lifespan=_lifespan,
        # Operation ids are the route functions' names (create_plan, list_plans, ...), which
        # client generators turn into method names.
        generate_unique_id_function=lambda route: route.name,
    )
    app.state.settings = settings
    app.state.uploads = UploadTracker()
    install_problem_handlers(app)
    # The last added runs first: methods, then the key (from the headers alone), then the
    # body's size and pace as it is read.
    app.add_middleware(BodySizeLimit, max_bytes=settings.max_body_bytes)
    app.add_middleware(
        BodyReadTimeout, idle_s=settings.body_idle_timeout_s, total_s=settings.body_timeout_s
    )
    app.add_middleware(ApiKeyBeforeBody, settings=settings)
    app.add_middleware(HttpMethods)
    app.include_router(plans.router)
    app.include_router(missions.router)
    app.include_router(batches.router)
    app.include_router(autopilot.router)
    app.include_router(views.router)
    app.include_router(health.router)

    def openapi() -> dict[str, Any]:
        if app.openapi_schema is None:
            document = get_openapi(
                title=app.title,
                version=app.version,
                description=app.description,
                routes=app.routes,
            )
            add_problem_schemas(document)
            app.openapi_schema = document
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
    return app


def openapi_document() -> dict[str, Any]:
    """The app's OpenAPI document (it does not depend on the settings)."""
    return create_app(Settings()).openapi()


def openapi_text() -> str:
    """:func:`openapi_document` as the committed file spells it."""
    return json.dumps(openapi_document(), indent=2, ensure_ascii=False) + "\n"


def write_openapi(path: Path = OPENAPI_PATH) -> Path:
    """Regenerate the committed OpenAPI document (``curveplan openapi``)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(openapi_text())
    return path


def serve(
    settings: Settings | None = None,
    host: str = "127.0.0.1",
    port: int = 8000,
    log_level: str = "info",
) -> None:
    """Run the API under uvicorn until interrupted (``curveplan serve``); port 0 lets the OS
    choose (uvicorn logs the address)."""
    settings = settings if settings is not None else Settings()
    uvicorn.run(
        create_app(settings),
        host=host,
        port=port,
        log_level=log_level,
        # A stop waits this long for requests in flight, then cancels them; the transfers
        # among them are then cancelled by the lifespan (the vehicles keep their missions).
        timeout_graceful_shutdown=SHUTDOWN_GRACE_S,
        # Closes connections whose request headers do not arrive in time (slowloris).
        http=header_timeout_protocol(settings.header_timeout_s),
    )
