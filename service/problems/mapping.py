"""Which problem answers which failure: by the error's type, and by its ``field`` and ``reason``
attributes, never by reading its message.

planner/ and mavlink/ give every input error a ``field`` and a ``reason`` (a message that does
not name its field still answers with the right one); a :mod:`mavlink` failure's branch decides
its status (:data:`MAVLINK_PROBLEMS`). The table of every answer is in :mod:`service.problems`.
"""

from __future__ import annotations

import http
from collections.abc import Sequence

from fastapi.exceptions import RequestValidationError
from starlette.exceptions import HTTPException as StarletteHTTPException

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
from service.problems.document import FieldError, Location, ProblemError
from service.validation_messages import error_messages

#: How long a 503 asks the client to wait before trying again (``Retry-After``), in seconds.
RETRY_AFTER_S = 1


def invalid_input(field: str, reason: str, where: Location = "body") -> ProblemError:
    """422: ``field`` (in ``where``) is wrong for ``reason``."""
    return invalid_request([FieldError(field=field, in_=where, reason=reason)])


def invalid_request(errors: Sequence[FieldError]) -> ProblemError:
    """422 naming every input in ``errors``; the detail is the first (and how many more)."""
    first = f"{errors[0].field}: {errors[0].reason}"
    detail = first if len(errors) == 1 else f"{first} (and {len(errors) - 1} more)"
    return ProblemError(422, "invalid-request", "Invalid request", detail, errors=errors)


def plan_not_found(plan_id: str) -> ProblemError:
    """404: no plan has the id the path gave."""
    return ProblemError(
        404,
        "plan-not-found",
        "Plan not found",
        f"no plan with id {plan_id!r}",
        errors=[FieldError(field="plan_id", in_="path", reason="no plan has this id")],
    )


def field_error(exc: PlannerError | InvalidInput) -> FieldError:
    """The body field an input error names, and why it is wrong: read from its ``field`` and
    ``reason``; an error about no one field (``field`` empty) is about the request."""
    return FieldError(field=exc.field or "request", in_="body", reason=exc.reason)


def validation_problem(exc: RequestValidationError) -> ProblemError:
    """422 naming every input FastAPI's validation refused, body fields spelt as the CLI
    spells them."""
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
    return invalid_request(errors)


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


def http_problem(exc: StarletteHTTPException) -> ProblemError:
    """Any other HTTP error (an unknown route, a method the path does not take) as
    ``about:blank`` with its status; a body FastAPI could not parse is malformed JSON like any
    other, the same 422."""
    if exc.status_code == 400 and (reason := _unreadable_json(exc.__cause__)) is not None:
        return invalid_input("request", reason)
    title = http.HTTPStatus(exc.status_code).phrase
    detail = exc.detail if isinstance(exc.detail, str) else title
    return ProblemError(exc.status_code, None, title, detail, headers=exc.headers)


def planner_problem(exc: PlannerError) -> ProblemError:
    """422 naming the field the planner refused; ``too-many-paths`` when the request asks for
    more paths than the service allows."""
    kind, title = (
        ("too-many-paths", "Too many paths")
        if isinstance(exc, TooManyPathsError)
        else ("invalid-request", "Invalid request")
    )
    return ProblemError(422, kind, title, str(exc), errors=[field_error(exc)])


#: MAVLink failures by kind, most specific first: (class, status, kind, title).
MAVLINK_PROBLEMS: tuple[tuple[type[MavlinkError], int, str, str], ...] = (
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
        for cls, status, kind, title in MAVLINK_PROBLEMS
        if isinstance(exc, cls)
    )
    errors = []
    if isinstance(exc, InvalidLinkUrl):
        # The URL is the request's `target_field`; the whole message names it and what is wrong.
        errors = [FieldError(field=target_field, in_="body", reason=str(exc))]
    elif isinstance(exc, InvalidInput):
        errors = [field_error(exc)]
    return ProblemError(status, kind, title, str(exc), errors=errors)


def _unavailable(kind: str, title: str, detail: str) -> ProblemError:
    """503 asking the client to try again ``RETRY_AFTER_S`` seconds later."""
    return ProblemError(503, kind, title, detail, headers={"Retry-After": str(RETRY_AFTER_S)})


def store_unavailable() -> ProblemError:
    """503: the plan store failed (an SQLite error); what failed stays in the log."""
    return _unavailable(
        "store-unavailable", "Plan store unavailable",
        "the plan store cannot be used right now; try again shortly",
    )


def planner_unavailable(exc: PlanningUnavailableError) -> ProblemError:
    """503: the planning workers died on this request."""
    return _unavailable("planner-unavailable", "Planner unavailable", str(exc))


def transfers_busy(exc: Exception) -> ProblemError:
    """503: no transfer thread came free within the operation's time limit."""
    return _unavailable("transfers-busy", "Transfers busy", str(exc))


def internal_error() -> ProblemError:
    """500 for a bug: the client learns nothing of the internals."""
    return ProblemError(
        500, "internal-error", "Internal error",
        "curveplan failed to answer this request; the failure was logged",
    )
