"""The problem document (RFC 9457): its models, and :class:`ProblemError`, which answers with one.

Every error answer, whoever makes it (an exception handler, a request guard, a route), is a
:class:`ProblemError` turned into a response by :func:`problem_answer`: one place writes the
document, so no two answers can differ in shape.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Literal

from fastapi import HTTPException
from fastapi.responses import JSONResponse
from pydantic import BaseModel, ConfigDict, Field

PROBLEM_MEDIA_TYPE = "application/problem+json"
PROBLEM_PREFIX = "urn:curveplan:problem:"

Location = Literal["body", "query", "path", "header"]

# The examples the OpenAPI document shows: one offending field, and the problem naming another.
FIELD_ERROR_EXAMPLE = {
    "field": "weights.edges[3].cost.time",
    "in": "body",
    "reason": "must be finite and >= 0, got nan",
}
_UNREACHABLE = "node 16 is unreachable from start node 1 with moves 'NW'"
PROBLEM_EXAMPLE = {
    "type": PROBLEM_PREFIX + "invalid-request",
    "title": "Invalid request",
    "status": 422,
    "detail": f"goal: {_UNREACHABLE}",
    "instance": "/plan",
    "errors": [FIELD_ERROR_EXAMPLE | {"field": "goal", "reason": _UNREACHABLE}],
}


class FieldError(BaseModel):
    """One offending input: where it is and what is wrong with it."""

    model_config = ConfigDict(
        populate_by_name=True, json_schema_extra={"examples": [FIELD_ERROR_EXAMPLE]}
    )

    field: str = Field(
        description="The input's name; body fields as in the request JSON "
        "(`weights.edges[3].cost.time`), `request` for the body as a whole."
    )
    in_: Location = Field(alias="in", description="Which part of the HTTP request holds it.")
    reason: str = Field(description="What is wrong with it, in plain words.")


class Problem(BaseModel):
    """An error answer (RFC 9457 problem details), the one shape of every 4xx and 5xx."""

    model_config = ConfigDict(json_schema_extra={"examples": [PROBLEM_EXAMPLE]})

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
    """Raise to answer with a problem document of type ``urn:curveplan:problem:<kind>``, or
    ``about:blank`` when ``kind`` is ``None`` (the HTTP status says all there is).

    A subclass of FastAPI's ``HTTPException`` so that FastAPI passes it through unchanged even
    when raised while the request body is being read (the body size limit does that).
    """

    def __init__(
        self,
        status: int,
        kind: str | None,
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
        """The :class:`Problem` this error answers with, as JSON data, for the request path
        ``instance``."""
        return {
            "type": "about:blank" if self.kind is None else PROBLEM_PREFIX + self.kind,
            "title": self.title,
            "status": self.status_code,
            "detail": self.detail,
            "instance": instance,
            "errors": [error.model_dump(by_alias=True) for error in self.errors],
        }


def problem_answer(problem: ProblemError, path: str, *, close: bool = False) -> JSONResponse:
    """The answer of ``problem`` to a request for ``path``. ``close`` ends the connection after
    it: for an answer given before the request's body was read, so that the unread rest of the
    body neither keeps the connection busy nor is taken for the next request."""
    headers = dict(problem.headers or {}) | ({"Connection": "close"} if close else {})
    return JSONResponse(
        problem.document(path), problem.status_code, headers=headers,
        media_type=PROBLEM_MEDIA_TYPE,
    )
