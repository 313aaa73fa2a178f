"""Every error an app raises, answered as a problem document: one exception handler per kind of
error, each answering with the problem :mod:`service.problems.mapping` gives it."""

from __future__ import annotations

import logging
import sqlite3
from collections.abc import Awaitable, Callable
from typing import TypeVar

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException

from mavlink.errors import MavlinkError
from planner.errors import PlannerError
from service.plan_workers import PlanningUnavailableError
from service.problems.document import ProblemError, problem_answer
from service.problems.mapping import (
    http_problem,
    internal_error,
    mavlink_problem,
    planner_problem,
    planner_unavailable,
    store_unavailable,
    validation_problem,
)
from service.store import StoreUnavailableError

logger = logging.getLogger(__name__)

E = TypeVar("E", bound=Exception)
Handler = Callable[[Request, E], Awaitable[JSONResponse]]


def _answering(to_problem: Callable[[E], ProblemError]) -> Handler[E]:
    """The exception handler answering an error with ``to_problem(error)``."""

    async def handler(request: Request, exc: E) -> JSONResponse:
        return problem_answer(to_problem(exc), request.url.path)

    return handler


async def _on_store_error(request: Request,
                          exc: sqlite3.Error | StoreUnavailableError) -> JSONResponse:
    # Logged here because it is answered here (a handled error is not logged by the server).
    logger.error("plan store failed on %s %s", request.method, request.url.path, exc_info=exc)
    return problem_answer(store_unavailable(), request.url.path)


async def _on_planner_unavailable(
    request: Request, exc: PlanningUnavailableError
) -> JSONResponse:
    logger.error("planning failed on %s %s: %s", request.method, request.url.path, exc)
    return problem_answer(planner_unavailable(exc), request.url.path)


def install_problem_handlers(app: FastAPI) -> None:
    """Make every error ``app`` answers a problem document."""
    app.add_exception_handler(ProblemError, _answering(lambda problem: problem))
    app.add_exception_handler(StarletteHTTPException, _answering(http_problem))
    app.add_exception_handler(RequestValidationError, _answering(validation_problem))
    app.add_exception_handler(PlannerError, _answering(planner_problem))
    app.add_exception_handler(sqlite3.Error, _on_store_error)
    app.add_exception_handler(StoreUnavailableError, _on_store_error)
    app.add_exception_handler(PlanningUnavailableError, _on_planner_unavailable)
    app.add_exception_handler(MavlinkError, _answering(mavlink_problem))
    # The server logs the traceback (Starlette re-raises after answering); the client learns
    # nothing of the internals.
    app.add_exception_handler(Exception, _answering(lambda _: internal_error()))
