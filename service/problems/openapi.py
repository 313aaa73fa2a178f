"""The problem document in the OpenAPI description: each route's error answers, and the
:class:`~service.problems.document.Problem` schema they refer to."""

from __future__ import annotations

import http
from typing import Any

from service.problems.document import PROBLEM_MEDIA_TYPE, Problem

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


def add_problem_schemas(openapi: dict[str, Any]) -> None:
    """Put :class:`Problem` and its ``FieldError`` into ``openapi``'s components, for the
    ``$ref`` that :func:`problem_responses` writes."""
    schema = Problem.model_json_schema(
        by_alias=True, ref_template="#/components/schemas/{model}"
    )
    definitions = schema.pop("$defs", {})
    openapi.setdefault("components", {}).setdefault("schemas", {}).update(
        definitions | {"Problem": schema}
    )
