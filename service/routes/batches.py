"""``/batches``: many plan requests in one body, planned in the background.

``POST /batches`` takes a JSON array of plan requests, or JSON lines
(``application/x-ndjson``), checks every one as ``POST /plan`` would check it, and answers 202 at
once; ``GET /batches/{id}`` says how far the batch has come, with the id of each stored plan, as
the plan store has it: through any replica on the same database, and after a restart.
A body with any request that is no plan request is refused whole (422, each bad line named), so
a batch never half-starts; a request that is valid but cannot be planned (an unreachable goal,
a grid over the service's limits) fails its line only, and the batch's status names it.

Who plans, and why one caller cannot starve the others: :mod:`service.batch_jobs`.
"""

from __future__ import annotations

from typing import Annotated, Any

import anyio
from fastapi import APIRouter, Depends, Path, Request
from fastapi.responses import JSONResponse

from service.batch import LineError, parse_json_array_text, parse_json_lines_text
from service.batch_jobs import Batches, BatchesBusyError
from service.problems.document import FieldError, ProblemError
from service.problems.mapping import invalid_input, invalid_request
from service.problems.openapi import problem_responses
from service.routes.deps import SettingsDep
from service.routes.models import BatchAccepted, BatchStatus
from service.security import ApiKey

router = APIRouter(tags=["batches"])

#: The media types of a body of JSON lines (``x-ndjson`` is the one most clients send).
JSON_LINES_TYPES = ("application/x-ndjson", "application/jsonl", "application/json-lines")
#: How long a refused batch is asked to wait: batches take seconds, not milliseconds.
BUSY_RETRY_AFTER_S = 5
#: Bad lines a 422 names; a body with more says how many more.
NAMED_ERRORS = 20


async def _batches(request: Request) -> Batches:
    return request.app.state.batches


BatchesDep = Annotated[Batches, Depends(_batches)]
BatchId = Annotated[
    str, Path(max_length=64, description="The batch's id, as `POST /batches` returned it.")
]

_REQUEST_BODY: dict[str, Any] = {
    "required": True,
    "description": "Plan requests: a JSON array, or one JSON object per line "
    "(`application/x-ndjson`; blank lines skipped). At most `CURVEPLAN_MAX_BATCH_REQUESTS`.",
    "content": {
        "application/json": {
            "schema": {
                "type": "array",
                "minItems": 1,
                "items": {"$ref": "#/components/schemas/PlanRequest"},
            }
        },
        "application/x-ndjson": {
            "schema": {"type": "string", "description": "One plan request per line."}
        },
    },
}


def batches_busy(exc: BatchesBusyError) -> ProblemError:
    """429: as many batches as the service allows are planning. Not 503 (what the service
    answers when it cannot plan at all): the service is well, this caller asks for more than
    its share, and may come back when a batch is done."""
    return ProblemError(429, "batches-busy", "Batches busy", str(exc),
                        headers={"Retry-After": str(BUSY_RETRY_AFTER_S)})


def batch_not_found(batch_id: str) -> ProblemError:
    """404: no batch has this id in the store."""
    return ProblemError(
        404, "batch-not-found", "Batch not found", f"no batch with id {batch_id!r}",
        errors=[FieldError(field="batch_id", in_="path", reason="no batch has this id")],
    )


def _bad_lines(errors: list[LineError]) -> ProblemError:
    """422 naming each bad line as ``line N: field`` (the batch command's spelling)."""
    return invalid_request([
        FieldError(field="request" if e.line == 0 else f"line {e.line}: {e.field}",
                   in_="body", reason=e.reason)
        for e in errors[:NAMED_ERRORS]
    ])


def _parser(content_type: str | None):
    media = (content_type or "").split(";")[0].strip().lower()
    if media == "application/json":
        return parse_json_array_text
    if media in JSON_LINES_TYPES:
        return parse_json_lines_text
    raise ProblemError(
        415, "unsupported-media-type", "Unsupported media type",
        f"a batch is application/json (an array) or application/x-ndjson, not {media or 'none'}",
        errors=[FieldError(field="content-type", in_="header",
                           reason="must be application/json or application/x-ndjson")],
    )


@router.post(
    "/batches",
    status_code=202,
    response_class=JSONResponse,
    summary="Plan many requests in the background",
    openapi_extra={"requestBody": _REQUEST_BODY},
    responses={
        202: {
            "model": BatchAccepted,
            "description": "Accepted; `Location` is where its progress is.",
            "headers": {"Location": {"description": "`/batches/{id}`",
                                     "schema": {"type": "string"}}},
        },
        **problem_responses(401, 408, 413, 415, 422, 503),
        429: problem_responses(429)[429] | {
            "description": "As many batches as the service plans at once are planning; retry "
            "after `Retry-After` seconds."
        },
    },
)
async def create_batch(
    request: Request, batches: BatchesDep, settings: SettingsDep, _: ApiKey
) -> JSONResponse:
    """Check every request of the body as `POST /plan` would, then plan them in the background
    and store each plan as `POST /plan` stores it; `GET /batches/{id}` follows it."""
    parse = _parser(request.headers.get("content-type"))
    body = await request.body()
    try:
        batches.check_room()  # before the parsing: a refused body costs no CPU
    except BatchesBusyError as exc:
        raise batches_busy(exc) from exc
    try:
        text = body.decode("utf-8")
    except UnicodeDecodeError:
        raise invalid_input("request", "malformed JSON: not UTF-8") from None
    # In a thread: validating a 32 MiB body takes a second the event loop must not lose.
    entries = await anyio.to_thread.run_sync(parse, text, settings.max_batch_requests)
    errors = [parsed for _, parsed in entries if isinstance(parsed, LineError)]
    if errors:
        raise _bad_lines(errors)
    if not entries:
        raise invalid_input("request", "holds no plan request")
    try:
        job = await batches.start(entries)  # type: ignore[arg-type]  # every entry parsed
    except BatchesBusyError as exc:
        raise batches_busy(exc) from exc
    status = f"/batches/{job.id}"
    return JSONResponse({"id": job.id, "total": job.total, "status": status}, 202,
                        headers={"Location": status})


@router.get(
    "/batches/{batch_id}",
    response_model=BatchStatus,
    summary="How far a batch has come",
    responses=problem_responses(404, 422, 503),
)
async def get_batch(batch_id: BatchId, batches: BatchesDep) -> JSONResponse:
    """The lines done and failed so far, the id of each plan made, and why each failed line
    failed; `stalled` when the replica planning it has stopped."""
    document = await batches.status(batch_id)
    if document is None:
        raise batch_not_found(batch_id)
    return JSONResponse(document)
