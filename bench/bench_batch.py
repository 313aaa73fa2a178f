"""``curveplan batch`` on Dask against the service's own worker pool, on the same requests.

    python bench/bench_batch.py            # 10,000 paper-size requests, 200 at 300 x 300
    python bench/bench_batch.py --quick    # 1,000 and 40

Three figures, each beside its baseline from the same run:

1. Plans per second of ``curveplan batch`` (the command itself, in a child process, on a
   ``LocalCluster`` of 1 and then 2 worker processes) for N paper-size requests (4 x 4, random
   weights, a seed each) and for M requests at 300 x 300 (random weights), against the
   service's planning workers (:class:`service.plan_workers.PlanWorkers`, 1 and 2 processes)
   planning the same requests with all their slots busy, as ``POST /batches`` without a
   scheduler would, each document written to a file as the command writes it.
2. The scaling from 1 to 2 workers of each (the aim: >= 1.7x for the 300 x 300 requests on two
   cores; the client, the scheduler and the workers share those two cores).
3. Dask's own cost per task: N no-op tasks through a 1-worker cluster, submitted and gathered as
   ``curveplan batch`` submits (a bounded window, ``as_completed``), and all at once
   (``client.map``); time / N.

The command's own summary gives its plans/s (first submission to last result); the wall time,
which adds the cluster's start and the file's validation, is shown beside it. Figures only, no
assertions. The machine is shared: read the ratios of one run.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from distributed import Client, as_completed

from service.batch import TASKS_PER_THREAD, local_cluster, write_text
from service.pipeline import Limits
from service.plan_workers import QUEUED_PER_WORKER, PlanWorkers
from service.schemas import PlanRequest, paper_example
from service.store import encode_json

SUMMARY = re.compile(r"(\d+) planned, (\d+) failed in ([\d.]+) s: ([\d.]+) plans/s")


def paper_requests(count: int) -> list[dict]:
    """The paper's 4x4 request, random weights with a seed each (no two alike)."""
    base = paper_example()
    return [base | {"weights": {"random": {"objectives": ["distance", "time"], "seed": seed}}}
            for seed in range(count)]


def large_requests(count: int, side: int = 300) -> list[dict]:
    """Requests at ``side x side``, random weights with a seed each, corner to corner."""
    base = paper_example() | {"grid": {"rows": side, "cols": side, "cell_size_m": 1.0},
                              "method": "auto", "start": 1, "goal": side * side}
    return [base | {"weights": {"random": {"objectives": ["distance", "time"], "seed": seed}}}
            for seed in range(count)]


def run_command(requests: Path, out: Path, workers: int) -> tuple[float, float, int]:
    """``curveplan batch`` in a child process: (its plans/s, wall seconds, failed lines)."""
    started = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "service.cli", "batch", str(requests), "--out", str(out),
         "--workers", str(workers)],
        capture_output=True, text=True, env=os.environ | {"PYTHONWARNINGS": "ignore"},
    )
    wall = time.perf_counter() - started
    found = SUMMARY.search(done.stderr)
    if found is None:
        raise RuntimeError(f"curveplan batch failed ({done.returncode}): {done.stderr}")
    return float(found.group(4)), wall, int(found.group(2))


def run_workers(bodies: list[dict], out: Path, workers: int) -> float:
    """Plans/s of the service's own worker pool on ``bodies``, every slot busy, each document
    written as the command writes it (validation excluded, as the command's figure excludes
    it)."""
    requests = [PlanRequest.model_validate(body) for body in bodies]
    out.mkdir(parents=True, exist_ok=True)

    async def plan_all(pool: PlanWorkers) -> None:
        queue = iter(enumerate(requests, start=1))

        async def worker() -> None:
            for line, request in queue:
                document = await pool.plan(request)
                write_text(out / f"{line}.json", encode_json(document))

        await asyncio.gather(*(worker() for _ in range(QUEUED_PER_WORKER * workers)))

    async def timed() -> float:
        # Made in the event loop: its slots are an anyio limiter, bound to the running loop.
        with PlanWorkers(workers, Limits()) as pool:
            started = time.perf_counter()
            await plan_all(pool)
            return len(requests) / (time.perf_counter() - started)

    return asyncio.run(timed())


def noop(value: int) -> int:
    return value


def task_overhead_ms(count: int) -> tuple[float, float]:
    """Milliseconds per no-op task on a 1-worker cluster: (windowed as the command submits, all
    at once with ``client.map``)."""
    with local_cluster(1) as cluster, Client(cluster) as client:
        client.gather(client.map(noop, range(100), pure=False))  # warm
        started = time.perf_counter()
        pending = as_completed()
        for value in range(count):
            while pending.count() >= TASKS_PER_THREAD:
                next(pending)
            pending.add(client.submit(noop, value, pure=False))
        for _ in pending:
            pass
        windowed = (time.perf_counter() - started) / count * 1000
        started = time.perf_counter()
        client.gather(client.map(noop, range(count), pure=False))
        mapped = (time.perf_counter() - started) / count * 1000
    return windowed, mapped


def bench_case(name: str, bodies: list[dict], folder: Path) -> None:
    slug = re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-")
    requests = folder / f"{slug}.jsonl"
    requests.write_text("".join(json.dumps(body) + "\n" for body in bodies))
    print(f"{name}: {len(bodies)} requests")
    print(f"   {'':34}{'1 worker':>12}{'2 workers':>12}{'1 -> 2':>9}")
    command, walls = [], []
    for workers in (1, 2):
        rate, wall, failed = run_command(requests, folder / f"{slug}-dask-{workers}", workers)
        if failed:
            print(f"   ({failed} lines failed with {workers} workers)")
        command.append(rate)
        walls.append(len(bodies) / wall)
    pool = [run_workers(bodies, folder / f"{slug}-pool-{w}", w) for w in (1, 2)]
    rows = [("curveplan batch (Dask), plans/s", command),
            ("  the same, wall clock incl. start", walls),
            ("PlanWorkers (baseline), plans/s", pool)]
    for label, (one, two) in rows:
        print(f"   {label:34}{one:12.1f}{two:12.1f}{two / one:8.2f}x")
    print(f"   Dask / PlanWorkers: {command[0] / pool[0]:.2f}x with 1 worker, "
          f"{command[1] / pool[1]:.2f}x with 2")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1,000 and 40 requests")
    parser.add_argument("--small", type=int, help="paper-size requests (default 10,000)")
    parser.add_argument("--large", type=int, help="300 x 300 requests (default 200)")
    args = parser.parse_args()
    small = args.small or (1_000 if args.quick else 10_000)
    large = args.large or (40 if args.quick else 200)
    print(f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory(prefix="curveplan-bench-batch-") as name:
        folder = Path(name)
        bench_case("1. paper-size (4 x 4)", paper_requests(small), folder)
        bench_case("1. 300 x 300", large_requests(large), folder)
    windowed, mapped = task_overhead_ms(small)
    print(f"3. Dask per task ({small} no-op tasks, 1 worker): {windowed:.2f} ms windowed "
          f"({TASKS_PER_THREAD} in flight), {mapped:.2f} ms all at once (client.map)")


if __name__ == "__main__":
    main()
