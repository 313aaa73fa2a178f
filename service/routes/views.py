"""What a browser reads: a stored plan's figures and its page, and the plan list as HTML.

``GET /plans/{id}/figures/{name}.{fmt}`` draws figure ``name`` (``grid``, ``curve``,
``curvature``, ``pareto``) as ``png`` or ``svg``; ``GET /plans/{id}/view`` is the plan's HTML
page, whose ``<img>`` elements point at those figures. The plan list as HTML is not here:
``GET /plans`` stays one route, the plans router's, which answers HTML to a client that prefers
it (a browser) and JSON to everyone else.

Figures are drawn on request and kept in a per-app cache: a stored plan never changes, so a
figure drawn once is right for as long as the plan exists. The cache is keyed by the plan's id
*and* creation time, so a different plan that happened to get the same id (a store file replaced
under a running app, or tests that fix ids) can never be shown another plan's picture.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from collections.abc import Callable
from typing import Annotated, Literal

from fastapi import APIRouter, Depends, Header, Path, Request
from fastapi.responses import HTMLResponse, Response

from service.figures import FIGURE_NAMES, MEDIA_TYPES, FigureNotApplicableError, render
from service.pages.plan import plan_page
from service.pages.templates import CSS_MEDIA_TYPE, HTML_MEDIA_TYPE, STYLESHEET, stylesheet
from service.problems.document import FieldError, ProblemError
from service.problems.mapping import plan_not_found
from service.problems.openapi import problem_responses
from service.routes.deps import PlanId, StoreDep

router = APIRouter(tags=["views"])

FigureName = Annotated[
    Literal[FIGURE_NAMES],
    Path(description="Which figure: the grid and path, the curve, the curvature profile, or the "
                     "Pareto front (plans with objective `pareto` only)."),
]
FigureFormat = Annotated[Literal[tuple(MEDIA_TYPES)], Path(description="Image format.")]

#: Rendered figures kept per app. A page shows three or four figures of 50-300 kB each, so
#: this holds the figures of a few hundred plans.
FIGURE_CACHE_BYTES = 64 * 1024 * 1024
#: Browsers may keep a figure this long: a stored plan is immutable.
FIGURE_MAX_AGE_S = 3600


class FigureCache:
    """Least-recently-used bytes by key, at most ``max_bytes`` in all; safe across threads.

    Two requests that miss on the same key at once both render; the second result replaces the
    first (they are byte-identical), which is cheaper than making every other key wait.
    """

    def __init__(self, max_bytes: int = FIGURE_CACHE_BYTES) -> None:
        self.max_bytes = max_bytes
        self._entries: OrderedDict[tuple[str, ...], bytes] = OrderedDict()
        self._size = 0
        self._lock = threading.Lock()
        self.hits = 0
        self.misses = 0

    def get_or_make(self, key: tuple[str, ...], make: Callable[[], bytes]) -> bytes:
        with self._lock:
            found = self._entries.get(key)
            if found is not None:
                self._entries.move_to_end(key)
                self.hits += 1
                return found
            self.misses += 1
        data = make()  # outside the lock: other figures keep being served meanwhile
        with self._lock:
            previous = self._entries.pop(key, None)
            self._size -= len(previous) if previous is not None else 0
            if len(data) <= self.max_bytes:
                self._entries[key] = data
                self._size += len(data)
            while self._size > self.max_bytes:
                _, evicted = self._entries.popitem(last=False)
                self._size -= len(evicted)
        return data

    def __len__(self) -> int:
        return len(self._entries)


_CACHE_LOCK = threading.Lock()


def get_figure_cache(request: Request) -> FigureCache:
    """The app's figure cache, made on first use (one per app, so two apps never share)."""
    state = request.app.state
    with _CACHE_LOCK:
        cache = getattr(state, "figure_cache", None)
        if cache is None:
            cache = state.figure_cache = FigureCache()
    return cache


FigureCacheDep = Annotated[FigureCache, Depends(get_figure_cache)]


def figure_not_found(name: str, reason: str) -> ProblemError:
    return ProblemError(
        404, "figure-not-found", "Figure not found", reason,
        errors=[FieldError(field="name", in_="path", reason=reason.partition(": ")[2] or reason)],
    )


@router.get(
    "/plans/{plan_id}/figures/{name}.{fmt}",
    response_class=Response,
    summary="Draw one of a stored plan's figures",
    responses={
        200: {
            "description": "The figure, drawn as the paper draws it.",
            "content": {"image/png": {}, "image/svg+xml": {}},
        },
        **problem_responses(404, 422),
        404: problem_responses(404)[404] | {
            "description": "No plan has this id, or the figure does not apply to the plan "
                           "(`pareto` for a plan whose objective is not `pareto`)."},
    },
)
def get_figure(plan_id: PlanId, name: FigureName, fmt: FigureFormat, store: StoreDep,
               cache: FigureCacheDep) -> Response:
    """The figure as PNG or SVG; the same plan always gives the same bytes. `pareto` exists
    only for plans with objective `pareto` (else `404`)."""
    document = store.get(plan_id)
    if document is None:
        raise plan_not_found(plan_id)

    def draw() -> bytes:
        request = store.get_request(plan_id)
        if request is None:  # deleted between the two reads
            raise plan_not_found(plan_id)
        return render(name, document, request, fmt)

    try:
        data = cache.get_or_make((plan_id, str(document.get("created_at")), name, fmt), draw)
    except FigureNotApplicableError as exc:
        raise figure_not_found(name, str(exc)) from exc
    return Response(
        data,
        media_type=MEDIA_TYPES[fmt],
        headers={
            "Cache-Control": f"public, max-age={FIGURE_MAX_AGE_S}",
            "Content-Disposition": f'inline; filename="plan-{plan_id}-{name}.{fmt}"',
        },
    )


@router.get(
    "/plans/{plan_id}/view",
    response_class=HTMLResponse,
    summary="Read a stored plan as a web page",
    responses={
        200: {"description": "The plan's page: figures, costs, curvature, waypoints, mission.",
              "content": {"text/html": {}}},
        **problem_responses(404, 422),
    },
)
def view_plan(plan_id: PlanId, store: StoreDep) -> HTMLResponse:
    """One self-contained HTML page (no scripts, fonts or anything from elsewhere) with the
    plan's figures, the costs of every tied or Pareto path, the curvature summary, the
    waypoints and the mission items with links to the mission files."""
    document = store.get(plan_id)
    request = store.get_request(plan_id) if document is not None else None
    if document is None or request is None:
        raise plan_not_found(plan_id)
    return HTMLResponse(plan_page(document, request), media_type=HTML_MEDIA_TYPE)


@router.get(f"/static/{STYLESHEET}", response_class=Response, include_in_schema=False)
def get_stylesheet(
    if_none_match: Annotated[str | None, Header(include_in_schema=False)] = None,
) -> Response:
    """The stylesheet of the plan page and the plan list, for tools and other pages. The pages
    themselves carry it inline and never ask for it."""
    text = stylesheet().encode()
    # Its URL carries no version, so caches ask again each time (no-cache) and the tag, which
    # changes with the text, lets an unchanged stylesheet answer 304 without its bytes.
    headers = {"Cache-Control": "no-cache",
               "ETag": f'"{hashlib.sha256(text).hexdigest()[:32]}"'}
    if if_none_match is not None and headers["ETag"] in (
            tag.strip().removeprefix("W/") for tag in if_none_match.split(",")):
        return Response(status_code=304, headers=headers)
    return Response(text, media_type=CSS_MEDIA_TYPE, headers=headers)
