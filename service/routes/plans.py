"""``/plan`` and ``/plans``: plan a request, then list, read and delete the stored plans.

``POST /plan`` answers with the document :func:`service.pipeline.make_plan` returns, as it
returns it (the same document ``curveplan plan`` prints), plus ``id`` and ``created_at``; what
it holds is :class:`service.routes.models.PlanDocument`.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from typing import Annotated

import anyio
from fastapi import APIRouter, Query, Request, Response
from fastapi.responses import HTMLResponse, JSONResponse
from pydantic import Field

from service.http_accept import prefers_html
from service.pages.plan_list import plan_list_page
from service.pages.templates import HTML_MEDIA_TYPE
from service.problems.document import ProblemError
from service.problems.mapping import invalid_input, plan_not_found
from service.problems.openapi import problem_responses
from service.routes.deps import (
    LinksDep,
    PlanId,
    PlanWorkersDep,
    StoreDep,
    TargetsDep,
    TransferPoolDep,
    Uploads,
)
from service.routes.models import PlanDocument, PlanPage
from service.schemas import PlanRequest
from service.security import ApiKey
from service.store import PlanPage as StoredPage
from service.upload_requests import UploadRequest, missions_of, upload_in_pool

router = APIRouter(tags=["plans"])

class PlanCreate(PlanRequest):
    """A plan request, and optionally where to upload its mission once it is planned."""

    upload: UploadRequest | None = Field(
        default=None,
        description="Upload the mission (and the fence and rally points) when planned; the "
        "answer's `upload` says how it went. Needs an `origin`.",
    )


@router.post(
    "/plan",
    status_code=201,
    response_class=JSONResponse,
    summary="Plan a mission and store it",
    responses={
        201: {
            "model": PlanDocument,
            "description": "Planned and stored; `Location` is the plan's URL.",
            "headers": {"Location": {"description": "`/plans/{id}`", "schema": {"type": "string"}}},
        },
        **problem_responses(401, 403, 408, 413, 422, 503),
    },
)
async def create_plan(
    body: PlanCreate,
    request: Request,
    store: StoreDep,
    workers: PlanWorkersDep,
    targets: TargetsDep,
    links: LinksDep,
    pool: TransferPoolDep,
    uploads: Uploads,
    _: ApiKey,
) -> JSONResponse:
    """Plan the request (the same document `curveplan plan` prints) and store it with the
    request that made it; with `upload`, then upload its mission, fence and rally points (the
    plan is stored whether or not the upload succeeds)."""
    vehicle = None
    if body.upload is not None:
        if body.origin is None:
            raise invalid_input("origin", "an upload needs a mission, and a mission an origin")
        vehicle = targets.vehicle(body.upload.target, "upload.target")
    document = await workers.plan(body)
    stored = await anyio.to_thread.run_sync(store.insert, body, document)
    plan_id = stored.document["id"]
    # Spelt out: the router's url_path_for tries every route in turn, a tenth of this
    # handler's own time. The id is a UUID, nothing to escape.
    headers = {"Location": f"/plans/{plan_id}"}
    if body.upload is None:
        # The text the store wrote is the answer: a plan document is not encoded twice.
        return Response(stored.json, 201, headers, media_type="application/json")
    # A failed upload is recorded as the upload's outcome and shown in `upload`: the plan
    # itself was made and stored, so the answer is still 201.
    missions = missions_of(stored.document, plan_id, 409)
    with contextlib.suppress(ProblemError):
        await upload_in_pool(pool, plan_id, missions, vehicle, body.upload, links, uploads)
    answer = stored.document | {"upload": uploads.latest(plan_id)}
    return JSONResponse(answer, status_code=201, headers=headers)


def plan_list_response(request: Request, page: StoredPage, *, limit: int,
                       cursor: str | None = None) -> HTMLResponse | None:
    """``GET /plans`` for a browser: the page of plans as HTML, each linked to its view, when
    the ``Accept`` header prefers HTML; ``None`` (answer JSON) otherwise.

    Links are relative to ``/plans``: ``plans/{id}/view`` and ``plans?limit=..&cursor=..``.
    """
    if not prefers_html(request.headers.get("accept")):
        return None
    more = f"plans?limit={limit}&cursor={page.next_cursor}" if page.next_cursor else None
    html = plan_list_page(page.items, total=page.total, next_href=more,
                          first_href=f"plans?limit={limit}" if cursor is not None else None)
    # Vary: the same URL answers JSON to other clients, so caches must key on Accept.
    return HTMLResponse(html, media_type=HTML_MEDIA_TYPE, headers={"Vary": "Accept"})


@router.get(
    "/plans",
    response_model=PlanPage,
    summary="List stored plans, newest first",
    responses={
        200: {
            "description": "A page of plans: JSON, or an HTML table for a client that prefers "
            "HTML (a browser).",
            "content": {"text/html": {"schema": {"type": "string"}}},
        },
        **problem_responses(422, 503),
    },
)
def list_plans(
    request: Request,
    response: Response,
    store: StoreDep,
    limit: Annotated[int, Query(ge=1, le=100, description="Plans per page.")] = 20,
    cursor: Annotated[
        str | None,
        Query(
            pattern=r"^[0-9]{1,18}$",
            description="Where to continue: the previous page's `next_cursor`.",
        ),
    ] = None,
) -> PlanPage | HTMLResponse:
    page = store.page(limit, cursor)
    html = plan_list_response(request, page, limit=limit, cursor=cursor)
    if html is not None:
        return html
    # The same URL answers HTML to a browser: caches must key on Accept.
    response.headers["Vary"] = "Accept"
    return PlanPage(items=page.items, next_cursor=page.next_cursor, total=page.total)


def stored_json(text: str | None, plan_id: str) -> Response:
    """The JSON text the store holds for plan ``plan_id``, answered as it is (a document is not
    decoded and encoded again); 404 when it holds none."""
    if text is None:
        raise plan_not_found(plan_id)
    return Response(text, media_type="application/json")


def stored_json_route(path: str, summary: str, model: type, description: str) -> Callable:
    """``GET path``, answered with JSON text the store holds (see :func:`stored_json`)."""
    return router.get(
        path,
        response_class=JSONResponse,
        summary=summary,
        responses={200: {"model": model, "description": description},
                   **problem_responses(404, 422, 503)},
    )


@stored_json_route("/plans/{plan_id}", "Read a stored plan", PlanDocument,
                   "The plan document, as `POST /plan` gave it.")
def get_plan(plan_id: PlanId, store: StoreDep) -> Response:
    return stored_json(store.get_json(plan_id), plan_id)


@stored_json_route("/plans/{plan_id}/request", "Read the request a stored plan was made from",
                   PlanRequest, "The request, every default filled in.")
def get_plan_request(plan_id: PlanId, store: StoreDep) -> Response:
    """The request as it was planned, so a plan can be redrawn or planned again."""
    return stored_json(store.get_request_json(plan_id), plan_id)


@router.delete(
    "/plans/{plan_id}",
    status_code=204,
    response_class=Response,
    summary="Delete a stored plan",
    responses=problem_responses(401, 404, 422, 503),
)
def delete_plan(plan_id: PlanId, store: StoreDep, uploads: Uploads, _: ApiKey) -> Response:
    if not store.delete(plan_id):
        raise plan_not_found(plan_id)
    uploads.forget(plan_id)
    return Response(status_code=204)
