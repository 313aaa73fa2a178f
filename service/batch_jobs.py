"""The service's batches: ``POST /batches`` planned in the background, ``GET /batches/{id}``
reading how far each has come.

A batch is planned by one of two planners:

:class:`DaskPlanner`
    On the Dask cluster ``CURVEPLAN_DASK_SCHEDULER`` names, in the groups
    :mod:`service.batch` makes (a task costs milliseconds of Dask's time), at most
    :data:`~service.batch.TASKS_PER_THREAD` tasks per cluster thread per batch.
:class:`WorkersPlanner`
    In the service's own planning workers (:class:`~service.plan_workers.PlanWorkers`), one
    request at a time per worker per batch. The workers hold twice as many slots as there are
    workers, so a batch leaves half of them to ``POST /plan``: a caller's batch slows the others'
    plans, it does not queue them behind a thousand of its own.

And one caller cannot start batches without end: at most ``max_in_flight`` plan at once
(:class:`BatchesBusyError` beyond, which the route answers 429 with ``Retry-After``).

Each plan is stored as ``POST /plan`` stores it, as soon as it is planned; a line that fails
keeps its field and reason. The registry lives in memory, so a batch's progress is lost when the
service stops (its stored plans are not), and only the :data:`KEPT_FINISHED` newest finished
batches are kept.
"""

from __future__ import annotations

import json
import logging
import uuid
from collections import OrderedDict
from collections.abc import AsyncIterator, Iterator
from contextlib import asynccontextmanager
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, Protocol

import anyio
from anyio.abc import TaskGroup

from service.batch import (
    TASKS_PER_THREAD,
    LineError,
    Planned,
    plan_group,
    task_groups,
)
from service.pipeline import Limits
from service.plan_workers import PlanningUnavailableError, PlanWorkers
from service.schemas import PlanRequest
from service.store import PlanStore, iso_utc, utc_now

if TYPE_CHECKING:
    from distributed import Client

logger = logging.getLogger(__name__)

#: Finished batches kept for ``GET /batches/{id}``, newest first; older ones are forgotten.
KEPT_FINISHED = 100
#: How long the service waits for the Dask scheduler when it starts.
SCHEDULER_TIMEOUT_S = 10.0

#: A line planned (its line and plan document, or the document's JSON text), or why not.
Result = tuple[int, dict[str, Any] | str] | LineError
Group = list[tuple[int, PlanRequest]]


class BatchesBusyError(Exception):
    """As many batches as the service allows are planning; try again later."""


class BatchPlanner(Protocol):
    """Plans a batch's requests, a group at a time."""

    def groups(self, requests: Group) -> Iterator[Group]:
        """The batch's requests, in the groups :meth:`plan` takes."""
        ...

    async def concurrency(self) -> int:
        """How many groups of one batch may be planning at once."""
        ...

    async def plan(self, group: Group) -> list[Result]:
        """Each request of ``group`` planned, or why not; never raises for a request."""
        ...


def _line_error(line: int, exc: Exception) -> LineError:
    """The failure ``exc`` of the request on ``line``, by its field and reason where it has
    them (planner and mission errors do)."""
    if isinstance(exc, ValueError):
        return LineError(line, getattr(exc, "field", None) or "request",
                         getattr(exc, "reason", None) or str(exc))
    return LineError(line, "request", str(exc))


@dataclass
class WorkersPlanner:
    """Plans in the service's planning workers, one request at a time per worker."""

    workers: PlanWorkers

    def groups(self, requests: Group) -> Iterator[Group]:
        return ([entry] for entry in requests)

    async def concurrency(self) -> int:
        return max(1, self.workers.workers)

    async def plan(self, group: Group) -> list[Result]:
        results: list[Result] = []
        for line, request in group:
            try:
                results.append((line, await self.workers.plan(request)))
            except (ValueError, PlanningUnavailableError) as exc:
                results.append(_line_error(line, exc))
            except Exception as exc:  # a bug: this line fails, not the batch or the service
                logger.exception("batch: planning line %d failed", line)
                results.append(LineError(line, "request", f"curveplan failed on it (a bug): "
                                         f"{type(exc).__name__}"))
        return results


@dataclass
class DaskPlanner:
    """Plans on a Dask cluster through ``client`` (an asynchronous client)."""

    client: Client
    limits: Limits

    def groups(self, requests: Group) -> Iterator[Group]:
        return task_groups(requests)

    async def concurrency(self) -> int:
        # Asked at each batch's start: workers may have joined or left the cluster since.
        return TASKS_PER_THREAD * max(1, sum((await self.client.nthreads()).values()))

    async def plan(self, group: Group) -> list[Result]:
        try:
            outcomes = await self.client.submit(plan_group, group, self.limits, pure=False)
        except Exception as exc:  # the cluster failed these lines: said in each
            reason = f"the Dask cluster could not plan it: {type(exc).__name__}: {exc}"
            return [LineError(line, "request", reason) for line, _ in group]
        # The text is decoded where it is stored, in a thread: a 300 x 300 plan's is 200 kB.
        return [(o.line, o.text) if isinstance(o, Planned) else o for o in outcomes]


@asynccontextmanager
async def dask_client(address: str) -> AsyncIterator[Client]:
    """An asynchronous client of the scheduler at ``address``, on the running event loop;
    closed on exit. :class:`OSError` naming the address if it cannot be reached."""
    from distributed import Client

    try:
        client = await Client(address, asynchronous=True, timeout=SCHEDULER_TIMEOUT_S)
    except (OSError, TimeoutError) as exc:
        raise OSError(f"CURVEPLAN_DASK_SCHEDULER: cannot reach {address}: {exc}") from exc
    try:
        yield client
    finally:
        await client.close()


@dataclass
class BatchJob:
    """One batch: its lines, how many are done, the plans made and the lines that failed."""

    id: str
    total: int
    created_at: str
    plans: dict[int, str] = field(default_factory=dict)
    errors: list[LineError] = field(default_factory=list)
    state: Literal["running", "done"] = "running"

    @property
    def done(self) -> int:
        return len(self.plans) + len(self.errors)

    def document(self) -> dict[str, Any]:
        """The batch as ``GET /batches/{id}`` answers it: plans and errors in line order."""
        return {
            "id": self.id,
            "state": self.state,
            "total": self.total,
            "done": self.done,
            "failed": len(self.errors),
            "created_at": self.created_at,
            "plans": [{"line": line, "id": plan} for line, plan in sorted(self.plans.items())],
            "errors": [error.as_dict() for error in sorted(self.errors, key=lambda e: e.line)],
        }


class Batches:
    """The batches of one app, planned by ``planner`` into ``store``; use :meth:`running`
    around the app's life (it owns the background tasks)."""

    def __init__(self, planner: BatchPlanner, store: PlanStore, max_in_flight: int) -> None:
        self.planner = planner
        self.store = store
        self.max_in_flight = max_in_flight
        self._jobs: OrderedDict[str, BatchJob] = OrderedDict()
        self._tasks: TaskGroup | None = None

    @asynccontextmanager
    async def running(self) -> AsyncIterator[Batches]:
        """Batches may be started while inside; leaving cancels the ones still planning."""
        async with anyio.create_task_group() as tasks:
            self._tasks = tasks
            try:
                yield self
            finally:
                self._tasks = None
                tasks.cancel_scope.cancel()

    def in_flight(self) -> int:
        return sum(job.state == "running" for job in self._jobs.values())

    def check_room(self) -> None:
        """:class:`BatchesBusyError` when no batch may start now."""
        if self.in_flight() >= self.max_in_flight:
            raise BatchesBusyError(
                f"{self.max_in_flight} batches are planning, as many as this service plans at "
                "once; try again when one is done"
            )

    def start(self, requests: Group) -> BatchJob:
        """Start planning ``requests`` (line, request) in the background; the new batch."""
        self.check_room()
        if self._tasks is None:
            raise RuntimeError("Batches.start outside Batches.running")
        job = BatchJob(str(uuid.uuid4()), len(requests), iso_utc(utc_now()))
        self._jobs[job.id] = job
        self._forget_old()
        self._tasks.start_soon(self._plan, job, requests, name=f"batch {job.id}")
        return job

    def get(self, batch_id: str) -> BatchJob | None:
        return self._jobs.get(batch_id)

    def _forget_old(self) -> None:
        finished = [job.id for job in self._jobs.values() if job.state == "done"]
        for batch_id in finished[: max(0, len(finished) - KEPT_FINISHED)]:
            del self._jobs[batch_id]

    async def _plan(self, job: BatchJob, requests: Group) -> None:
        groups = self.planner.groups(requests)
        request_of = dict(requests)

        async def plan_groups() -> None:
            # Workers of one batch share its iterator: next() does not wait, so no two take
            # the same group.
            for group in groups:
                for result in await self.planner.plan(group):
                    await self._record(job, result, request_of)

        try:
            concurrency = await self.planner.concurrency()
            async with anyio.create_task_group() as workers:
                for _ in range(min(concurrency, len(requests))):
                    workers.start_soon(plan_groups)
        except Exception:  # a bug: this batch's unfinished lines fail, the service goes on
            logger.exception("batch %s stopped", job.id)
            failed = {error.line for error in job.errors}
            job.errors.extend(
                LineError(line, "request", "not planned: the batch stopped (a bug in curveplan)")
                for line, _ in requests if line not in job.plans and line not in failed
            )
        finally:
            job.state = "done"
            self._forget_old()

    async def _record(self, job: BatchJob, result: Result,
                      request_of: dict[int, PlanRequest]) -> None:
        """Store a planned line (as ``POST /plan`` does), or keep why it failed."""
        if isinstance(result, LineError):
            job.errors.append(result)
            return
        line, document = result

        def store() -> dict[str, Any]:
            plan = json.loads(document) if isinstance(document, str) else document
            return self.store.add(request_of[line], plan)

        try:
            stored = await anyio.to_thread.run_sync(store)
        except Exception as exc:  # the store failed: this line's plan is lost, not the batch
            logger.error("batch %s: storing line %d failed", job.id, line, exc_info=exc)
            job.errors.append(LineError(line, "request", "planned, but the plan store failed"))
            return
        job.plans[line] = stored["id"]
