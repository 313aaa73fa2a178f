"""One error shape for every failure the API answers: ``application/problem+json`` (RFC 9457).

::

    {"type": "urn:curveplan:problem:invalid-request", "title": "Invalid request",
     "status": 422, "detail": "weights.edges[3].cost.time: must be finite and >= 0, got nan",
     "instance": "/plan",
     "errors": [{"field": "weights.edges[3].cost.time", "in": "body",
                 "reason": "must be finite and >= 0, got nan"}]}

``field`` names a body field exactly as ``curveplan plan`` does (``service.problems``), whichever
layer caught it: pydantic (the shape) or the planner (the meaning). What maps to what:

======================================  ======  ==========================================
failure                                 status  type (``urn:curveplan:problem:...``)
======================================  ======  ==========================================
request shape (pydantic)                422     ``invalid-request``
planner: grid, weights, start/goal ...  422     ``invalid-request`` (also the curve, waypoints)
planner: more paths than allowed        422     ``too-many-paths``
unknown plan id                         404     ``plan-not-found``
body over ``max_body_bytes``            413     ``body-too-large``
body arriving too slowly                408     ``body-timeout`` (the connection is closed)
missing or wrong API key                401     ``unauthorized`` (before a body is read)
any other HTTP error (route, method)    4xx     ``about:blank`` (the status says it all)
plan without a mission, upload asked    409     ``no-mission``
another transfer holds the link         409     ``link-busy`` (also: its line stayed full)
an upload target the operator did not   403     ``target-not-allowed``
allow (``CURVEPLAN_AUTOPILOT_TARGETS``)
the plan is being uploaded already      409     ``upload-in-progress``
malformed upload target                 422     ``invalid-request`` (field ``target``)
the autopilot refused (MISSION_ACK)     502     ``mission-rejected`` (names MAV_MISSION_RESULT)
read-back differs, protocol broken      502     ``verification-failed``, ``protocol-error``
link cannot be opened or was lost       502     ``link-error``
the autopilot stopped answering         504     ``autopilot-timeout``
the plan store fails (SQLite error)     503     ``store-unavailable`` (with ``Retry-After``)
planning workers died on this request   503     ``planner-unavailable`` (with ``Retry-After``)
every transfer thread stayed busy       503     ``transfers-busy`` (with ``Retry-After``)
a bug                                   500     ``internal-error`` (no details leak out)
======================================  ======  ==========================================

Too large a grid or path count is a 422, not a 413: the request is small and well formed, it asks
for more work than this service allows, and the message names the field (``grid``, ``method``)
to change. 413 is kept for what the name says: a body too large to read.
"""

from __future__ import annotations

import http
import logging
import sqlite3
from collections.abc import Sequence
from typing import Any, Literal

from fastapi import FastAPI, HTTPException, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, ConfigDict, Field
from starlette.exceptions import HTTPException as StarletteHTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from mavlink.errors import (
    InvalidInput,
    InvalidLinkUrl,
    LinkBusy,
    LinkError,
    MavlinkError,
    MissionRejected,
    MissionTransferError,
    ProtocolError,
    TransferTimeout,
    VerificationFailed,
)
from planner.errors import PlannerError, TooManyPathsError
from service.plan_workers import PlanningUnavailableError
from service.problems import error_messages

PROBLEM_MEDIA_TYPE = "application/problem+json"
PROBLEM_PREFIX = "urn:curveplan:problem:"

logger = logging.getLogger(__name__)

Location = Literal["body", "query", "path", "header"]


class FieldError(BaseModel):
    """One offending input: where it is and what is wrong with it."""

    model_config = ConfigDict(
        populate_by_name=True,
        json_schema_extra={
            "examples": [
                {
                    "field": "weights.edges[3].cost.time",
                    "in": "body",
                    "reason": "must be finite and >= 0, got nan",
                }
            ]
        },
    )

    field: str = Field(
        description="The input's name; body fields as in the request JSON "
        "(`weights.edges[3].cost.time`), `request` for the body as a whole."
    )
    in_: Location = Field(alias="in", description="Which part of the HTTP request holds it.")
    reason: str = Field(description="What is wrong with it, in plain words.")


class Problem(BaseModel):
    """An error answer (RFC 9457 problem details), the one shape of every 4xx and 5xx."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [
                {
                    "type": "urn:curveplan:problem:invalid-request",
                    "title": "Invalid request",
                    "status": 422,
                    "detail": "goal: node 16 is unreachable from start node 1 with moves 'NW'",
                    "instance": "/plan",
                    "errors": [
                        {
                            "field": "goal",
                            "in": "body",
                            "reason": "node 16 is unreachable from start node 1 with moves 'NW'",
                        }
                    ],
                }
            ]
        }
    )

    type: str = Field(
        description="A URI naming the kind of problem: `urn:curveplan:problem:<kind>`, "
        "or `about:blank` when the HTTP status says all there is."
    )
    title: str = Field(description="A short summary of the kind of problem.")
    status: int = Field(ge=400, le=599, description="The HTTP status code.")
    detail: str = Field(description="What went wrong with this request.")
    instance: str = Field(description="The path of the request that failed.")
    errors: list[FieldError] = Field(
        description="The offending inputs, when the problem is about particular ones."
    )


class ProblemError(HTTPException):
    """Raise to answer with a problem document.

    A subclass of FastAPI's ``HTTPException`` so that FastAPI passes it through unchanged even
    when raised while the request body is being read (the body size limit does that).
    """

    def __init__(
        self,
        status: int,
        kind: str,
        title: str,
        detail: str,
        *,
        errors: Sequence[FieldError] = (),
        headers: dict[str, str] | None = None,
    ) -> None:
        super().__init__(status_code=status, detail=detail, headers=headers)
        self.kind = kind
        self.title = title
        self.errors = list(errors)

    def document(self, instance: str) -> dict[str, Any]:
        """The problem body this error answers with, for the request path ``instance``."""
        return problem_document(
            instance, self.status_code, PROBLEM_PREFIX + self.kind, self.title, self.detail,
            self.errors,
        )


def problem_document(
    instance: str,
    status: int,
    problem_type: str,
    title: str,
    detail: str,
    errors: Sequence[FieldError] = (),
) -> dict[str, Any]:
    """The :class:`Problem` body, as JSON data."""
    return {
        "type": problem_type,
        "title": title,
        "status": status,
        "detail": detail,
        "instance": instance,
        "errors": [error.model_dump(by_alias=True) for error in errors],
    }


def problem_response(
    instance: str,
    status: int,
    problem_type: str,
    title: str,
    detail: str,
    errors: Sequence[FieldError] = (),
    headers: dict[str, str] | None = None,
) -> JSONResponse:
    body = problem_document(instance, status, problem_type, title, detail, errors)
    return JSONResponse(body, status, headers=headers, media_type=PROBLEM_MEDIA_TYPE)


def invalid_input(field: str, reason: str, where: Location = "body") -> ProblemError:
    """422: ``field`` (in ``where``) is wrong for ``reason``."""
    return ProblemError(
        422,
        "invalid-request",
        "Invalid request",
        f"{field}: {reason}",
        errors=[FieldError(field=field, in_=where, reason=reason)],
    )


def transfers_busy(exc: Exception) -> ProblemError:
    """503: no transfer thread came free within the operation's time limit."""
    return ProblemError(
        503, "transfers-busy", "Transfers busy", str(exc), headers={"Retry-After": "1"}
    )


def plan_not_found(plan_id: str) -> ProblemError:
    return ProblemError(
        404,
        "plan-not-found",
        "Plan not found",
        f"no plan with id {plan_id!r}",
        errors=[FieldError(field="plan_id", in_="path", reason="no plan has this id")],
    )


def field_error(exc: PlannerError | InvalidInput) -> FieldError:
    """The body field an input error names, and why it is wrong: read from its ``field`` and
    ``reason`` (planner/ and mavlink/ give every input error both); an error about no one
    field (``field`` empty) is about the request."""
    return FieldError(field=exc.field or "request", in_="body", reason=exc.reason)


def _request_errors(exc: RequestValidationError) -> list[FieldError]:
    errors = []
    for error in exc.errors():
        where, *loc = error["loc"]
        if error["type"] == "json_invalid":
            # FastAPI reports the character offset where JSON parsing stopped.
            reason = f"malformed JSON at character {loc[0]}: {error['ctx']['error']}"
            errors.append(FieldError(field="request", in_="body", reason=reason))
            continue
        ((field, reason),) = error_messages([error | {"loc": tuple(loc)}])
        if where == "body" and not loc and error["type"] == "missing":
            reason = "a JSON body is required"
        errors.append(FieldError(field=field, in_=where, reason=reason))
    return errors


def _summary(errors: Sequence[FieldError]) -> str:
    first = f"{errors[0].field}: {errors[0].reason}"
    return first if len(errors) == 1 else f"{first} (and {len(errors) - 1} more)"


async def _on_problem(request: Request, exc: ProblemError) -> JSONResponse:
    return problem_answer(exc, request.url.path)


def problem_answer(problem: ProblemError, path: str, *, close: bool = False) -> JSONResponse:
    """The answer of ``problem`` to a request for ``path``. ``close`` ends the connection after
    it: for an answer given before the request's body was read, so that the unread rest of the
    body neither keeps the connection busy nor is taken for the next request."""
    headers = dict(problem.headers or {}) | ({"Connection": "close"} if close else {})
    return JSONResponse(
        problem.document(path), problem.status_code, headers=headers,
        media_type=PROBLEM_MEDIA_TYPE,
    )


def _unreadable_json(cause: BaseException | None) -> str | None:
    """Why :func:`json.loads` could not read a body, for the errors FastAPI answers with a bare
    400 "error parsing the body" (it turns only :class:`json.JSONDecodeError` into a 422)."""
    if isinstance(cause, UnicodeDecodeError):
        return "malformed JSON: not UTF-8"
    if isinstance(cause, RecursionError):
        return "malformed JSON: nested deeper than the parser can follow"
    if isinstance(cause, ValueError):
        # The one other ValueError json.loads raises: an integer literal longer than Python
        # converts (sys.get_int_max_str_digits(), 4300 digits by default).
        return "malformed JSON: a number with more digits than any field accepts"
    return None


async def _on_http_error(request: Request, exc: StarletteHTTPException) -> JSONResponse:
    if exc.status_code == 400 and (reason := _unreadable_json(exc.__cause__)) is not None:
        # A body FastAPI could not parse is malformed JSON like any other: the same 422.
        return await _on_problem(request, invalid_input("request", reason))
    title = http.HTTPStatus(exc.status_code).phrase
    detail = exc.detail if isinstance(exc.detail, str) else title
    return problem_response(
        request.url.path, exc.status_code, "about:blank", title, detail, headers=exc.headers
    )


async def _on_validation_error(request: Request, exc: RequestValidationError) -> JSONResponse:
    errors = _request_errors(exc)
    return problem_response(
        request.url.path, 422, PROBLEM_PREFIX + "invalid-request", "Invalid request",
        _summary(errors), errors,
    )


async def _on_planner_error(request: Request, exc: PlannerError) -> JSONResponse:
    error = field_error(exc)
    kind, title = (
        ("too-many-paths", "Too many paths")
        if isinstance(exc, TooManyPathsError)
        else ("invalid-request", "Invalid request")
    )
    return problem_response(
        request.url.path, 422, PROBLEM_PREFIX + kind, title, str(exc), [error]
    )


# MAVLink failures by kind, most specific first: (class, status, kind, title).
_MAVLINK_PROBLEMS: tuple[tuple[type[MavlinkError], int, str, str], ...] = (
    (InvalidInput, 422, "invalid-request", "Invalid request"),
    (LinkBusy, 409, "link-busy", "Link busy"),
    (TransferTimeout, 504, "autopilot-timeout", "Autopilot timeout"),
    (MissionRejected, 502, "mission-rejected", "Mission rejected by the autopilot"),
    (VerificationFailed, 502, "verification-failed", "Mission verification failed"),
    (ProtocolError, 502, "protocol-error", "Autopilot protocol error"),
    (LinkError, 502, "link-error", "Autopilot link error"),
    (MissionTransferError, 502, "autopilot-error", "Autopilot error"),
    (MavlinkError, 502, "autopilot-error", "Autopilot error"),
)


def mavlink_problem(exc: MavlinkError, *, target_field: str = "target") -> ProblemError:
    """The problem answering a :mod:`mavlink` failure, by its type: an input error is a 422
    naming its ``field`` and ``reason``, a transfer error a 4xx/5xx by branch (``target_field``
    names the request field that gave the link URL, for a malformed one)."""
    status, kind, title = next(
        (status, kind, title)
        for cls, status, kind, title in _MAVLINK_PROBLEMS
        if isinstance(exc, cls)
    )
    errors = []
    if isinstance(exc, InvalidLinkUrl):
        # The URL is the request's `target_field`; the whole message names it and what is wrong.
        errors = [FieldError(field=target_field, in_="body", reason=str(exc))]
    elif isinstance(exc, InvalidInput):
        errors = [field_error(exc)]
    return ProblemError(status, kind, title, str(exc), errors=errors)


async def _on_mavlink_error(request: Request, exc: MavlinkError) -> JSONResponse:
    return await _on_problem(request, mavlink_problem(exc))


async def _on_store_error(request: Request, exc: sqlite3.Error) -> JSONResponse:
    # Logged here because it is answered here (a handled error is not logged by the server).
    logger.error("plan store failed on %s %s", request.method, request.url.path, exc_info=exc)
    return problem_response(
        request.url.path, 503, PROBLEM_PREFIX + "store-unavailable", "Plan store unavailable",
        "the plan store cannot be used right now; try again shortly",
        headers={"Retry-After": "1"},
    )


async def _on_planner_unavailable(
    request: Request, exc: PlanningUnavailableError
) -> JSONResponse:
    logger.error("planning failed on %s %s: %s", request.method, request.url.path, exc)
    return problem_response(
        request.url.path, 503, PROBLEM_PREFIX + "planner-unavailable", "Planner unavailable",
        str(exc), headers={"Retry-After": "1"},
    )


async def _on_bug(request: Request, exc: Exception) -> JSONResponse:
    # The server logs the traceback (Starlette re-raises after answering); the client learns
    # nothing of the internals.
    return problem_response(
        request.url.path, 500, PROBLEM_PREFIX + "internal-error", "Internal error",
        "curveplan failed to answer this request; the failure was logged",
    )


def install_problem_handlers(app: FastAPI) -> None:
    """Make every error ``app`` answers a problem document."""
    app.add_exception_handler(ProblemError, _on_problem)
    app.add_exception_handler(StarletteHTTPException, _on_http_error)
    app.add_exception_handler(RequestValidationError, _on_validation_error)
    app.add_exception_handler(PlannerError, _on_planner_error)
    app.add_exception_handler(sqlite3.Error, _on_store_error)
    app.add_exception_handler(PlanningUnavailableError, _on_planner_unavailable)
    app.add_exception_handler(MavlinkError, _on_mavlink_error)
    app.add_exception_handler(Exception, _on_bug)


def body_too_large(limit: int) -> ProblemError:
    return ProblemError(
        413,
        "body-too-large",
        "Request body too large",
        f"the request body exceeds the limit of {limit} bytes",
        errors=[FieldError(field="request", in_="body", reason=f"larger than {limit} bytes")],
        # Answered before the body is read (or all of it): the connection cannot carry another
        # request, and must not stay busy with the unread rest.
        headers={"Connection": "close"},
    )


class BodySizeLimit:
    """ASGI middleware: refuse a request body over ``max_bytes`` before it is parsed.

    A declared ``Content-Length`` over the limit is answered at once, without reading; a body
    without one (chunked) is counted as it arrives and refused as soon as it passes the limit.
    (Starlette's own limiter answers in plain text, which would break the one error shape.)
    """

    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        declared = _content_length(scope)
        if declared is not None and declared > self.max_bytes:
            response = await _on_problem(Request(scope), body_too_large(self.max_bytes))
            await response(scope, receive, send)
            return
        received = 0

        async def counting_receive() -> Message:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > self.max_bytes:
                    raise body_too_large(self.max_bytes)
            return message

        await self.app(scope, counting_receive, send)


def body_timeout(seconds: float, *, stalled: bool) -> ProblemError:
    """408: the body sent nothing for ``seconds`` (``stalled``), or was not all there after
    ``seconds``."""
    reason = (
        f"no part of it arrived for {seconds:g} s"
        if stalled
        else f"not all of it arrived within {seconds:g} s"
    )
    return ProblemError(
        408,
        "body-timeout",
        "Request body timeout",
        f"the request body timed out: {reason}",
        errors=[FieldError(field="request", in_="body", reason=reason)],
        # The rest of the body may still come: the connection cannot carry another request.
        headers={"Connection": "close"},
    )


def _content_length(scope: Scope) -> int | None:
    for name, value in scope["headers"]:
        if name == b"content-length":
            return int(value) if value.isdigit() else None
    return None


def problem_responses(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """OpenAPI ``responses`` entries for these error statuses, each a :class:`Problem`."""
    return {
        status: {
            "description": _RESPONSE_DESCRIPTIONS.get(status, http.HTTPStatus(status).phrase),
            "content": {
                PROBLEM_MEDIA_TYPE: {"schema": {"$ref": "#/components/schemas/Problem"}}
            },
        }
        for status in statuses
    }


_RESPONSE_DESCRIPTIONS = {
    401: "No API key, or a wrong one, where the service asks for one.",
    408: "The request body stalled or took too long to arrive; the connection is closed.",
    403: "The target is not a vehicle the operator allows (`CURVEPLAN_AUTOPILOT_TARGETS`).",
    404: "No plan has this id.",
    409: "The plan has no mission, or another transfer is using the link.",
    413: "The request body is larger than the service accepts.",
    502: "The autopilot refused the mission, broke the protocol, or could not be reached.",
    504: "The autopilot stopped answering, or the upload outran `timeout_s`.",
    503: "The plan store, the planning workers or the transfer threads cannot be used right "
    "now; retry after `Retry-After` seconds.",
    422: "An input is invalid; `errors` names each one and why.",
}


def add_problem_schemas(openapi: dict[str, Any]) -> None:
    """Put :class:`Problem` and :class:`FieldError` into ``openapi``'s components, for the
    ``$ref`` that :func:`problem_responses` writes."""
    schema = Problem.model_json_schema(
        by_alias=True, ref_template="#/components/schemas/{model}"
    )
    definitions = schema.pop("$defs", {})
    openapi.setdefault("components", {}).setdefault("schemas", {}).update(
        definitions | {"Problem": schema}
    )
