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
keeps its field and reason. A batch's progress lives in the plan store
(:mod:`service.store.batch_records`), so ``GET /batches/{id}`` answers alike on every replica of
one database, and after a restart. The replica planning a batch records the outcomes of each
group it gets back from its planner in one transaction (a group is one request in the service's
workers, so one transaction per outcome; on Dask, a task's few requests), and beats a heartbeat
every :data:`HEARTBEAT_S` seconds while it plans. A ``running`` batch whose heartbeat has not
moved for :data:`STALLED_AFTER_S` is reported ``stalled``: its replica died or lost the store,
and no one will finish it (resubmit its unplanned lines).

Only the cap on batches in flight stays in memory: it bounds this replica's own work.
"""

from __future__ import annotations

import json
import logging
import os
import socket
import uuid
from collections.abc import AsyncIterator, Iterator
from contextlib import asynccontextmanager
from dataclasses import dataclass, field
from datetime import datetime
from typing import TYPE_CHECKING, Any, Protocol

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
from service.store import PlanStore, utc_now
from service.store.batch_records import BatchLine, BatchRecord

if TYPE_CHECKING:
    from distributed import Client

logger = logging.getLogger(__name__)

#: How often the replica planning a batch says, in the store, that it still is.
HEARTBEAT_S = 5.0
#: A running batch whose heartbeat is older than this is reported ``stalled``: twelve missed
#: beats, so a slow store or a pause of the process is not taken for a dead replica, and a
#: caller polling learns within a minute that no one is planning the batch any more. Replicas'
#: clocks are compared: keep them in step (NTP), as any cluster does.
STALLED_AFTER_S = 60.0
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


def replica_name() -> str:
    """This process, as a batch's ``owner`` names it to an operator: host, pid and a nonce
    (a pid is reused after a restart)."""
    return f"{socket.gethostname()}:{os.getpid()}:{uuid.uuid4().hex[:8]}"


def batch_document(record: BatchRecord, now: datetime,
                   stalled_after_s: float = STALLED_AFTER_S) -> dict[str, Any]:
    """The batch as ``GET /batches/{id}`` answers it at ``now``: plans and errors in line
    order, ``stalled`` for a running batch no replica has advanced for ``stalled_after_s``."""
    state = record.state
    if state == "running" and (now - record.updated).total_seconds() > stalled_after_s:
        state = "stalled"
    return {
        "id": record.id,
        "state": state,
        "total": record.total,
        "done": len(record.lines),
        "failed": record.failed,
        "created_at": record.created_at,
        "updated_at": record.updated_at,
        "plans": [{"line": x.line, "id": x.plan_id} for x in record.lines if not x.failed],
        "errors": [{"line": x.line, "field": x.field, "reason": x.reason}
                   for x in record.lines if x.failed],
    }


def _outcome(error: LineError) -> BatchLine:
    return BatchLine(error.line, field=error.field, reason=error.reason)


@dataclass
class BatchJob:
    """A batch this replica plans: the lines whose outcome is in the store, and the outcomes
    not yet written there (the store failed; written with the next ones)."""

    id: str
    recorded: set[int] = field(default_factory=set)
    pending: list[BatchLine] = field(default_factory=list)


class Batches:
    """The batches of one app, planned by ``planner`` into ``store``; use :meth:`running`
    around the app's life (it owns the background tasks)."""

    def __init__(self, planner: BatchPlanner, store: PlanStore, max_in_flight: int, *,
                 owner: str | None = None, heartbeat_s: float = HEARTBEAT_S,
                 stalled_after_s: float = STALLED_AFTER_S) -> None:
        self.planner = planner
        self.store = store
        self.max_in_flight = max_in_flight
        self.owner = owner or replica_name()
        self.heartbeat_s = heartbeat_s
        self.stalled_after_s = stalled_after_s
        self._jobs: dict[str, BatchJob] = {}
        #: Batches this replica plans or is starting: the cap counts both.
        self._in_flight = 0
        self._tasks: TaskGroup | None = None

    @asynccontextmanager
    async def running(self) -> AsyncIterator[Batches]:
        """Batches may be started while inside; leaving cancels the ones still planning (they
        are reported ``stalled`` once their heartbeat is old)."""
        async with anyio.create_task_group() as tasks:
            self._tasks = tasks
            tasks.start_soon(self._heartbeat, name="batch heartbeat")
            try:
                yield self
            finally:
                self._tasks = None
                tasks.cancel_scope.cancel()

    def in_flight(self) -> int:
        return self._in_flight

    def check_room(self) -> None:
        """:class:`BatchesBusyError` when no batch may start now."""
        if self._in_flight >= self.max_in_flight:
            raise BatchesBusyError(
                f"{self.max_in_flight} batches are planning, as many as this service plans at "
                "once; try again when one is done"
            )

    async def start(self, requests: Group) -> BatchRecord:
        """Record a new batch of ``requests`` (line, request) in the store and start planning
        it in the background; the new batch."""
        self.check_room()
        if self._tasks is None:
            raise RuntimeError("Batches.start outside Batches.running")
        self._in_flight += 1  # before the await: two requests at once cannot both take the last
        try:
            record = await anyio.to_thread.run_sync(
                self.store.create_batch, len(requests), self.owner)
        except BaseException:
            self._in_flight -= 1
            raise
        job = BatchJob(record.id)
        self._jobs[job.id] = job
        self._tasks.start_soon(self._plan, job, requests, name=f"batch {job.id}")
        return record

    async def status(self, batch_id: str) -> dict[str, Any] | None:
        """The batch's document as the store has it (whichever replica plans it), or
        ``None``."""
        record = await anyio.to_thread.run_sync(self.store.get_batch, batch_id)
        return None if record is None else batch_document(record, utc_now(),
                                                          self.stalled_after_s)

    async def _heartbeat(self) -> None:
        while True:
            await anyio.sleep(self.heartbeat_s)
            if not self._jobs:
                continue
            try:
                await anyio.to_thread.run_sync(self.store.heartbeat_batches, list(self._jobs))
            except Exception as exc:  # the store is away: the next beat tries again
                logger.warning("batch heartbeat failed: %s", exc)

    async def _plan(self, job: BatchJob, requests: Group) -> None:
        groups = self.planner.groups(requests)
        request_of = dict(requests)

        async def plan_groups() -> None:
            # Workers of one batch share its iterator: next() does not wait, so no two take
            # the same group.
            for group in groups:
                outcomes = [await self._store_plan(job, result, request_of)
                            for result in await self.planner.plan(group)]
                await self._record(job, outcomes)

        finished = False
        try:
            concurrency = await self.planner.concurrency()
            async with anyio.create_task_group() as workers:
                for _ in range(min(concurrency, len(requests))):
                    workers.start_soon(plan_groups)
            finished = True
        except Exception:  # a bug: this batch's unfinished lines fail, the service goes on
            logger.exception("batch %s stopped", job.id)
            unplanned = [
                BatchLine(line, field="request",
                          reason="not planned: the batch stopped (a bug in curveplan)")
                for line, _ in requests
                if line not in job.recorded and all(p.line != line for p in job.pending)
            ]
            await self._record(job, unplanned)
            finished = True
        finally:
            del self._jobs[job.id]
            self._in_flight -= 1
        if finished:
            await self._finish(job)

    async def _store_plan(self, job: BatchJob, result: Result,
                          request_of: dict[int, PlanRequest]) -> BatchLine:
        """Store a planned line (as ``POST /plan`` does); its outcome, or why it failed."""
        if isinstance(result, LineError):
            return _outcome(result)
        line, document = result

        def store() -> dict[str, Any]:
            plan = json.loads(document) if isinstance(document, str) else document
            return self.store.add(request_of[line], plan)

        try:
            stored = await anyio.to_thread.run_sync(store)
        except Exception as exc:  # the store failed: this line's plan is lost, not the batch
            logger.error("batch %s: storing line %d failed", job.id, line, exc_info=exc)
            return BatchLine(line, field="request", reason="planned, but the plan store failed")
        return BatchLine(line, plan_id=stored["id"])

    async def _record(self, job: BatchJob, outcomes: list[BatchLine]) -> bool:
        """Write ``outcomes`` (and any the store failed to take before) in one transaction;
        ``False`` when the store fails again (they wait for the next write)."""
        lines = [*job.pending, *outcomes]
        try:
            await anyio.to_thread.run_sync(self.store.record_batch_lines, job.id, lines)
        except Exception as exc:
            logger.error("batch %s: recording %d outcomes failed", job.id, len(lines),
                         exc_info=exc)
            job.pending = lines
            return False
        job.pending = []
        job.recorded.update(outcome.line for outcome in lines)
        return True

    async def _finish(self, job: BatchJob) -> None:
        """Mark the batch done, once every outcome is in the store; if the store cannot take
        them, the batch is left running, and is reported ``stalled`` in time."""
        try:
            if await self._record(job, []):
                await anyio.to_thread.run_sync(self.store.finish_batch, job.id)
        except Exception as exc:
            logger.error("batch %s: marking it done failed", job.id, exc_info=exc)
