"""Where the service computes plans: in worker processes beside the server, or in one thread.

Planning is CPU-bound Python. In the server's own process it holds the interpreter lock that
the event loop needs to read requests, answer them and report uploads in flight, so the server
would use one core however many the machine has. Worker processes plan in parallel with the
event loop and with each other; a request and its plan document cross the process boundary by
pickle (well under a millisecond for the paper's 4x4 plan, whose document is some 28 kB).

``workers=0`` plans in a thread of the server process instead, one plan at a time: what a test
wants (no process to start), and what a machine with one core wants.

A worker is a fresh interpreter that imports the script the server was started from, as every
spawned Python process does: a script that starts the service must do so under
``if __name__ == "__main__":`` (``curveplan serve`` and ``uvicorn`` do).

The workers start with the service, and each plans the paper's example once before it takes a
request, so no request waits for a process to start or for its imports. If a worker dies
(killed, out of memory), the pool is replaced and its plans are planned again (see
:meth:`PlanWorkers.plan`).
"""

from __future__ import annotations

import asyncio
import logging
import multiprocessing
import os
import queue
import signal
import threading
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import Any

import anyio

from service.pipeline import Limits, make_plan
from service.schemas import PlanRequest, paper_example

logger = logging.getLogger(__name__)

#: Requests handed to the workers at once, per worker: two keep a worker busy while the event
#: loop collects its last result; more would only wait in the pool's queue, holding memory.
#: (One worker, 32 clients of 4x4 plans: 290 plans/s with one at a time, 380 with two, 365 with
#: four.)
QUEUED_PER_WORKER = 2
#: How long a worker may take to start and warm up (about a second on an idle machine).
WORKER_START_TIMEOUT_S = 120.0


class PlanningUnavailableError(Exception):
    """Plans cannot be computed now: the workers could not start, or one request's workers
    died twice (the pool has been replaced)."""


def _start_worker(ready: multiprocessing.Queue) -> None:
    """Ready a worker: deaf to Ctrl-C, bound to the server's life, and warmed up; then say so
    on ``ready``.

    Ctrl-C in a terminal interrupts the server's whole process group; the server then stops
    its workers itself, once their plans are done, so an interrupt there would only print a
    traceback per worker. A server that cannot stop them (``kill -9``, the OOM killer) leaves
    them orphans, which would plan nothing ever again and hold their memory: a watcher thread
    ends the worker as soon as the server is gone. Warming up imports the pipeline and plans
    once, so the first real plan pays for neither (the imports alone take about a second).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_exit_with_the_server, name="server-watch", daemon=True).start()
    make_plan(PlanRequest.model_validate(paper_example()))
    ready.put(os.getpid())


def _exit_with_the_server() -> None:
    """Wait for the server process to end, however it ends; then end this worker at once."""
    # The parent's sentinel becomes ready when the parent exits: no polling, and no signal
    # (Linux's parent-death signal fires when the *thread* that started the child ends).
    multiprocessing.parent_process().join()
    os._exit(1)


def _only_the_plan_request(request: PlanRequest) -> PlanRequest:
    """``request`` as a plain :class:`PlanRequest`, without a subclass's fields (the API's
    ``upload``): unpickling the subclass would make every worker import its module, the whole
    web app with the figures' matplotlib, some 60 MB a worker. Already validated: not again."""
    if type(request) is PlanRequest:
        return request
    fields = {name: getattr(request, name) for name in PlanRequest.model_fields}
    return PlanRequest.model_construct(request.model_fields_set & fields.keys(), **fields)


class PlanWorkers:
    """Plans requests under ``limits`` in ``workers`` processes (0: in a thread).

    ``plan`` is the function that plans (:func:`service.pipeline.make_plan`); a worker process
    calls it by reference, so it must be a module-level function. Use :meth:`start` and
    :meth:`close` (or ``with``) around the service's life.
    """

    def __init__(
        self,
        workers: int,
        limits: Limits,
        plan: Callable[[PlanRequest, Limits], dict[str, Any]] = make_plan,
    ) -> None:
        if workers < 0:
            raise ValueError(f"workers: must be >= 0, got {workers}")
        self.workers = workers
        self.limits = limits
        self._plan = plan
        self._slots = anyio.CapacityLimiter(max(1, workers * QUEUED_PER_WORKER))
        self._executor: ProcessPoolExecutor | None = None

    def __enter__(self) -> PlanWorkers:
        self.start()
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def start(self) -> None:
        """Start the workers; returns once every one of them is ready to plan."""
        if self.workers == 0 or self._executor is not None:
            return
        self._executor, ready = self._new_executor()
        # The pool starts a worker for each task that finds none idle: these tasks, submitted
        # at once, start them all (and fail if one of them dies starting).
        try:
            for started in [self._executor.submit(os.getpid) for _ in range(self.workers)]:
                started.result()
            for _ in range(self.workers):
                ready.get(timeout=WORKER_START_TIMEOUT_S)
        except (BrokenProcessPool, queue.Empty) as exc:
            self.close()
            raise PlanningUnavailableError(
                "the planning workers could not start (their error is printed above); "
                "CURVEPLAN_PLANNING_WORKERS=0 plans without them"
            ) from exc

    def close(self) -> None:
        """Stop the workers once the plans they are computing are done; queued plans are
        cancelled."""
        if self._executor is not None:
            self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None

    def _new_executor(self) -> tuple[ProcessPoolExecutor, multiprocessing.Queue]:
        """A pool, and the queue on which each of its workers says it is ready."""
        # "spawn": a fresh interpreter on every platform. Forking the server, which runs
        # threads (uvicorn's, the embedded autopilot's), could copy a lock held mid-operation.
        context = multiprocessing.get_context("spawn")
        ready = context.Queue()
        executor = ProcessPoolExecutor(
            self.workers, mp_context=context, initializer=_start_worker, initargs=(ready,)
        )
        return executor, ready

    async def plan(self, request: PlanRequest) -> dict[str, Any]:
        """The plan document of ``request``; the planner's and the mission's errors are raised
        here as the pipeline raised them.

        A worker that dies takes every plan in its pool with it: those are planned once more in
        a new pool. If that one dies too (the request itself may be what kills it, by running
        out of memory), :class:`PlanningUnavailableError`.
        """
        async with self._slots:
            if self._executor is None:
                return await anyio.to_thread.run_sync(self._plan, request, self.limits)
            request = _only_the_plan_request(request)
            for _ in range(2):
                executor = self._executor
                try:
                    return await asyncio.wrap_future(
                        executor.submit(self._plan, request, self.limits)
                    )
                except BrokenProcessPool:
                    self._replace(executor)
            raise PlanningUnavailableError(
                "a planning worker stopped twice while planning this request (out of memory?); "
                "the workers were restarted"
            )

    def _replace(self, broken: ProcessPoolExecutor) -> None:
        """A new pool for one that broke (only the first of its failed plans replaces it)."""
        if self._executor is not broken:
            return
        logger.error("a planning worker stopped; starting %d new workers", self.workers)
        broken.shutdown(wait=False, cancel_futures=True)
        self._executor, _ = self._new_executor()  # its workers start with the next plans
