"""Batch planning: many plan requests, one per line, planned on a Dask ``distributed`` cluster.

A batch is a text of plan requests: JSON lines (one request per line, blank lines skipped) or a
JSON array. Every request is known by its ``line``, counted from 1: its line in a JSON-lines
text, its position in an array. Each request is validated here, in the caller's process, as
``curveplan plan`` validates one (:class:`PlanRequest`), so a malformed line is reported at
once and never travels to the cluster; the service's limits are applied by the pipeline on the
worker, as they are for ``POST /plan``.

Why requests travel in groups
    A Dask task costs some 2-4 ms of scheduler and client time on two busy cores
    (``bench/bench_batch.py`` measures it), more than planning the paper's 4x4 request (about
    2 ms). One task per request would spend more time on Dask than on plans, so consecutive
    small requests share a task (:func:`task_groups`) until it holds some
    :data:`TASK_TARGET_MS` of estimated work; a 300 x 300 request is a task of its own.

Why plans come back as JSON text
    A plan document is mostly floats (curve samples, waypoints): pickling the dict and
    unpickling it in the client costs the client more than the worker's encoding, and the
    client, alone, would become the bottleneck. The worker encodes (:func:`plan_group`); the
    client writes the text as it is.

Why the work in flight is bounded
    :func:`plan_on_dask` keeps at most ``in_flight`` tasks submitted and gathers each as it
    completes, so a 10,000-line file holds a few tasks' documents in memory, never all of them.

``distributed`` is imported where a client is used (it costs some 0.4 s to import): a service
without a scheduler configured never imports it.
"""

from __future__ import annotations

import json
import logging
import math
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import ValidationError

from service.pipeline import Limits, make_plan
from service.schemas import PlanRequest
from service.store import encode_json
from service.validation_messages import validation_messages

if TYPE_CHECKING:
    from distributed import Client, LocalCluster

#: Estimated milliseconds of planning one task should hold (see the module's docstring).
TASK_TARGET_MS = 40.0
#: At most this many requests in one task, however small: their plans are written together.
MAX_REQUESTS_PER_TASK = 32
#: Tasks in flight per Dask worker thread: one planning, one waiting, so no worker idles while
#: the client collects a result; more would only hold documents in memory.
TASKS_PER_THREAD = 2


@dataclass(frozen=True)
class LineError:
    """Why the request on ``line`` was not planned: ``field`` (as the request's JSON spells it,
    ``request`` for the line as a whole) and ``reason``."""

    line: int
    field: str
    reason: str

    @property
    def message(self) -> str:
        """One line, as ``curveplan plan`` reports an error, led by the line number."""
        return f"line {self.line}: {self.field}: {self.reason}"

    def as_dict(self) -> dict[str, Any]:
        return {"line": self.line, "field": self.field, "reason": self.reason}


@dataclass(frozen=True)
class Planned:
    """The plan of the request on ``line``, as JSON text (see the module's docstring)."""

    line: int
    text: str


Outcome = Planned | LineError
#: A request to plan, or why its line cannot be planned, with its line.
Entry = tuple[int, PlanRequest | LineError]


def scheduler_address(address: str) -> str:
    """``address`` if it names a Dask scheduler (``tcp://HOST:PORT`` or ``tls://``), else a
    :class:`ValueError` saying what is expected. A bare ``HOST:PORT`` is refused: spelt out,
    the address cannot be mistaken for a file."""
    scheme, _, rest = address.partition("://")
    host, _, port = rest.rpartition(":")
    if scheme not in ("tcp", "tls") or not host or not port.isdigit():
        raise ValueError(
            f"must be a Dask scheduler address tcp://HOST:PORT (or tls://), got {address!r}"
        )
    return address


# -- reading -----------------------------------------------------------------------------------


def parse_request(line: int, data: object) -> PlanRequest | LineError:
    """``data`` (decoded JSON) validated as the request on ``line``."""
    try:
        return PlanRequest.model_validate(data)
    except ValidationError as exc:
        field, reason = validation_messages(exc)[0]
        return LineError(line, field, reason)


def parse_line(line: int, raw: bytes | str) -> PlanRequest | LineError:
    """The request on one JSON line, or why it is none."""
    try:
        text = raw.decode("utf-8") if isinstance(raw, bytes) else raw
    except UnicodeDecodeError as exc:
        return LineError(line, "request", f"not UTF-8 (byte {exc.start + 1} of the line)")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        return LineError(line, "request", f"malformed JSON at column {exc.colno}: {exc.msg}")
    except (ValueError, RecursionError):
        # json.loads' other refusals: a number longer than Python converts, deep nesting.
        return LineError(line, "request", "malformed JSON: a number or nesting beyond limits")
    return parse_request(line, data)


def _is_blank(raw: bytes | str) -> bool:
    return not raw.strip()


def read_json_lines(path: Path) -> Iterator[Entry]:
    """Each non-blank line of the file ``path``, parsed, in order; read as it is consumed, so a
    file of any length costs the memory of one line. :class:`OSError` if it cannot be read."""
    with path.open("rb") as handle:
        for number, raw in enumerate(handle, start=1):
            if number == 1:
                raw = raw.removeprefix(b"\xef\xbb\xbf")  # a byte-order mark some editors write
            if not _is_blank(raw):
                yield number, parse_line(number, raw)


def count_json_lines(path: Path) -> int:
    """How many requests (non-blank lines) the file ``path`` holds: the progress bar's total."""
    with path.open("rb") as handle:
        return sum(1 for raw in handle if not _is_blank(raw))


def _too_many(count: int, limit: int) -> list[Entry]:
    reason = f"holds {count} plan requests, more than the {limit} a batch may hold"
    return [(0, LineError(0, "request", reason))]


def parse_json_lines_text(text: str, max_requests: int | None = None) -> list[Entry]:
    """:func:`read_json_lines` of a text (a ``POST /batches`` body). A text of more than
    ``max_requests`` requests is one error of "line" 0 (the batch as a whole), found before
    any is validated."""
    lines = [
        (number, raw)
        for number, raw in enumerate(text.removeprefix("\ufeff").splitlines(), start=1)
        if not _is_blank(raw)
    ]
    if max_requests is not None and len(lines) > max_requests:
        return _too_many(len(lines), max_requests)
    return [(number, parse_line(number, raw)) for number, raw in lines]


def parse_json_array_text(text: str, max_requests: int | None = None) -> list[Entry]:
    """The requests of a JSON array, each known by its position from 1; a text that is not an
    array, or holds more than ``max_requests``, is one error of "line" 0 (the batch as a
    whole)."""
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        reason = f"malformed JSON at line {exc.lineno} column {exc.colno}: {exc.msg}"
        return [(0, LineError(0, "request", reason))]
    except (ValueError, RecursionError):
        return [(0, LineError(0, "request", "malformed JSON: a number or nesting beyond limits"))]
    if not isinstance(data, list):
        return [(0, LineError(0, "request", "must be a JSON array of plan requests"))]
    if max_requests is not None and len(data) > max_requests:
        return _too_many(len(data), max_requests)
    return [(number, parse_request(number, item)) for number, item in enumerate(data, start=1)]


# -- planning (on a worker) --------------------------------------------------------------------


def estimated_ms(request: PlanRequest) -> float:
    """A rough cost of planning ``request``: some 2 ms for any plan (curve, waypoints, mission)
    and 2 us a grid node (a 300 x 300 grid: some 180 ms), as measured on the paper's request
    and a random 300 x 300 one. Only for grouping: a bad guess costs balance, not results."""
    spec = request.grid
    nodes = spec.rows * spec.cols * (spec.layers or 1)
    return 2.0 + 0.002 * nodes


def task_groups(
    requests: Iterable[tuple[int, PlanRequest]],
    target_ms: float = TASK_TARGET_MS,
    max_requests: int = MAX_REQUESTS_PER_TASK,
) -> Iterator[list[tuple[int, PlanRequest]]]:
    """Consecutive requests packed into tasks of about ``target_ms`` of estimated work (at most
    ``max_requests``); a request estimated at more is a task of its own."""
    group: list[tuple[int, PlanRequest]] = []
    work = 0.0
    for entry in requests:
        group.append(entry)
        work += estimated_ms(entry[1])
        if work >= target_ms or len(group) >= max_requests:
            yield group
            group, work = [], 0.0
    if group:
        yield group


def plan_one(line: int, request: PlanRequest, limits: Limits) -> Outcome:
    """The plan of one request as JSON text, or the error that refused it. A planner or mission
    error names its field (``field``, ``reason``); any other error is a bug in curveplan, said
    so, so that one request cannot stop the batch."""
    try:
        return Planned(line, encode_json(make_plan(request, limits)))
    except ValueError as exc:
        # planner/ and mavlink/ raise ValueError subclasses with field and reason for bad input.
        field = getattr(exc, "field", None) or "request"
        return LineError(line, field, getattr(exc, "reason", None) or str(exc))
    except Exception as exc:  # reported as this line's failure, not raised
        return LineError(line, "request", f"curveplan failed on it (a bug): "
                         f"{type(exc).__name__}: {exc}")


def plan_group(group: list[tuple[int, PlanRequest]], limits: Limits) -> list[Outcome]:
    """One Dask task: each request of ``group`` planned in turn (see :func:`plan_one`)."""
    return [plan_one(line, request, limits) for line, request in group]


def warm_up() -> None:
    """Run on each worker before the batch (``client.run``): the pipeline's imports and a first
    plan cost a new worker a second or two, which would otherwise fall on the batch's first
    tasks and skew its plans/s (the service's planning workers warm up the same way)."""
    from service.schemas import paper_example

    make_plan(PlanRequest.model_validate(paper_example()))


# -- the cluster -------------------------------------------------------------------------------


@contextmanager
def local_cluster(workers: int) -> Iterator[LocalCluster]:
    """A ``LocalCluster`` of ``workers`` processes, one thread each (planning is CPU-bound
    Python, which threads would serialise), listening on loopback only, without a dashboard.

    Two of Dask's defaults are changed for the planner:

    * Its nannies set ``MALLOC_TRIM_THRESHOLD_=65536`` in every worker, to hand memory back to
      the system sooner. Set at all, the variable turns off glibc's adaptive mmap threshold,
      so every large array the planner allocates is mapped and unmapped afresh: a 300 x 300
      plan took 0.32 s instead of 0.16 s. It is left unset here. (A cluster of one's own wants
      ``distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_: null`` likewise.)
    * With the dashboard off the scheduler still serves its health routes over HTTP, on port
      8787 unless told otherwise, and warns on stderr when that port is taken: a free loopback
      port is asked for instead.
    """
    import dask
    from distributed import LocalCluster

    with (
        dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}),
        LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
            dashboard_address=None, scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
            silence_logs=logging.ERROR,
        ) as cluster,
    ):
        yield cluster


# -- submitting and collecting (in the client) -------------------------------------------------


def cluster_threads(client: Client) -> int:
    """The worker threads the client's cluster has now (at least 1: a scheduler without workers
    yet holds the tasks until some join)."""
    return max(1, sum(client.nthreads().values()))


def plan_on_dask(
    client: Client,
    entries: Iterable[Entry],
    limits: Limits,
    on_outcome: Callable[[Outcome, PlanRequest | None], None],
    in_flight: int | None = None,
) -> None:
    """Plan every request of ``entries`` on ``client``'s cluster; call ``on_outcome`` with each
    outcome and its request (``None`` for a line that did not parse) as it completes, in the
    caller's thread.

    Lines that did not parse are reported at once, in their turn; the others go in groups
    (:func:`task_groups`), at most ``in_flight`` tasks at a time (default
    :data:`TASKS_PER_THREAD` per worker thread). A task whose worker died, or that Dask could
    not run, fails each of its lines with the reason.
    """
    from distributed import as_completed

    limit = in_flight if in_flight is not None else TASKS_PER_THREAD * cluster_threads(client)
    pending = as_completed()
    groups: dict[str, list[tuple[int, PlanRequest]]] = {}

    def collect(block: bool) -> None:
        for future in pending.next_batch(block=block):
            group = groups.pop(future.key)
            try:
                outcomes = future.result()
            except Exception as exc:  # the cluster failed these lines
                reason = f"the Dask cluster could not plan it: {type(exc).__name__}: {exc}"
                outcomes = [LineError(line, "request", reason) for line, _ in group]
            requests = dict(group)
            for outcome in outcomes:
                on_outcome(outcome, requests[outcome.line])
            future.release()

    def requests_only() -> Iterator[tuple[int, PlanRequest]]:
        for line, parsed in entries:
            if isinstance(parsed, LineError):
                on_outcome(parsed, None)
            else:
                yield line, parsed

    for group in task_groups(requests_only()):
        while pending.count() >= limit:
            collect(block=True)
        future = client.submit(plan_group, group, limits, pure=False)
        groups[future.key] = group
        pending.add(future)
        collect(block=False)
    while pending.count():
        collect(block=True)


# -- writing -----------------------------------------------------------------------------------


def write_text(path: Path, text: str) -> None:
    """``text`` into ``path`` whole or not at all (a temporary file renamed over it). Not
    flushed to disk, unlike the plan command's files: a batch writes thousands, two fsyncs each
    would cost minutes on a disk, and a batch cut short is run again."""
    temporary = path.with_name(f".{path.name}.tmp")
    temporary.write_text(text, encoding="utf-8")
    temporary.replace(path)


@dataclass
class BatchTally:
    """What a batch came to: the lines planned and failed, the first failures, the time."""

    planned: int = 0
    failed: int = 0
    seconds: float = 0.0
    first_errors: list[LineError] | None = None

    @property
    def done(self) -> int:
        return self.planned + self.failed

    @property
    def plans_per_second(self) -> float:
        return self.planned / self.seconds if self.seconds > 0 else math.nan


class BatchFolder:
    """Writes each outcome as it comes: ``DIR/<line>.json``, the plan document (with ``id`` and
    ``created_at`` when stored), or ``DIR/<line>.error.json``, ``{"line", "field", "reason"}``.
    Files are named by line, stored or not, so that line and file always match; a stored plan's
    id is in its document. Writing one removes the other a previous run may have left.

    With ``store`` (anything with ``add(request, document)``), each plan is stored as
    ``POST /plan`` stores it before it is written.
    """

    #: Failures the summary names (the rest are in their files).
    NAMED_ERRORS = 5

    def __init__(self, out_dir: Path, store: Any = None) -> None:
        self.out_dir = out_dir
        self.store = store
        self.tally = BatchTally(first_errors=[])

    def __call__(self, outcome: Outcome, request: PlanRequest | None) -> None:
        plan_path = self.out_dir / f"{outcome.line}.json"
        error_path = self.out_dir / f"{outcome.line}.error.json"
        if isinstance(outcome, Planned):
            text = outcome.text
            if self.store is not None and request is not None:
                text = encode_json(self.store.add(request, json.loads(text)))
            write_text(plan_path, text)
            error_path.unlink(missing_ok=True)
            self.tally.planned += 1
        else:
            write_text(error_path, json.dumps(outcome.as_dict(), ensure_ascii=False) + "\n")
            plan_path.unlink(missing_ok=True)
            self.tally.failed += 1
            errors = self.tally.first_errors
            if errors is not None and len(errors) < self.NAMED_ERRORS:
                errors.append(outcome)


def run_batch(
    client: Client,
    path: Path,
    folder: BatchFolder,
    limits: Limits,
    progress: Callable[[int, int], None] | None = None,
) -> BatchTally:
    """Plan every line of the JSON-lines file ``path`` on ``client``'s cluster into ``folder``,
    calling ``progress(done, total)`` after each line; the tally, timed from the first
    submission to the last result."""
    total = count_json_lines(path)
    if progress is not None:
        progress(0, total)
    started = time.perf_counter()

    def on_outcome(outcome: Outcome, request: PlanRequest | None) -> None:
        folder(outcome, request)
        if progress is not None:
            progress(folder.tally.done, total)

    plan_on_dask(client, read_json_lines(path), limits, on_outcome)
    folder.tally.seconds = time.perf_counter() - started
    return folder.tally
