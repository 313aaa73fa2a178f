"""What one maximal request body costs the server: memory and time of a dense-array POST /plan.

    python bench/bench_body.py [--kinds int1,float6,float17] [--parallel 1] [--workers 1]

A body of ``CURVEPLAN_MAX_BODY_BYTES`` (32 MiB by default) of valid ``weights.arrays`` is sent
to a real ``curveplan serve`` on 127.0.0.1 (started here, stopped at the end); for each kind of
number the body is made of, it prints:

- the time from the first byte sent to the answer,
- the server process's peak resident memory while it handled the request, above what it held
  before (``VmHWM`` after resetting it through ``/proc/<pid>/clear_refs``), and that peak as a
  multiple of the body size (the figure README.md quotes beside ``MAX_BODY_BYTES``),
- each planning worker's peak the same way (the worker plans from numpy arrays it receives).

Kinds of body, as JSON spells the numbers: ``int1`` one-digit integers (``7,``: 2 bytes a
number, the worst case for memory per byte), ``float6`` six decimals (``3.141593,``),
``float17`` Python's shortest repr of random floats (``0.8444218515250481,``).

Figures only, no assertions; Linux only (reads ``/proc``). Each kind starts a fresh server, so
one kind's garbage does not flatter the next.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx
import numpy as np

from service.schemas import paper_example

MIB = 1024 * 1024
#: Bytes a body may have (the service's default ``max_body_bytes``).
MAX_BODY_BYTES = 32 * MIB
#: Nodes a grid may have (the service's default ``max_grid_nodes``).
MAX_GRID_NODES = 4_000_000
#: Directions and objectives of the arrays: the paper's monotone moves, two objectives.
DIRECTIONS = ("N", "W")
OBJECTIVES = ("distance", "time")


def number_text(kind: str, count: int, rng: np.random.Generator) -> list[str]:
    if kind == "int1":
        return [str(v) for v in rng.integers(1, 10, size=count)]
    if kind == "float6":
        return [f"{v:.6f}" for v in rng.uniform(0.5, 9.5, size=count)]
    if kind == "float17":
        return [repr(float(v)) for v in rng.random(count)]
    raise SystemExit(f"unknown kind {kind!r}")


def dense_body(kind: str, limit: int = MAX_BODY_BYTES) -> tuple[bytes, int, int]:
    """The largest square-ish grid of ``kind`` numbers whose request body fits in ``limit``
    (and whose nodes fit in :data:`MAX_GRID_NODES`): the body, rows, cols."""
    rng = np.random.default_rng(0)
    sample = number_text(kind, 10_000, rng)
    per_number = sum(len(s) + 1 for s in sample) / len(sample)  # the comma after each
    arrays = len(DIRECTIONS) * len(OBJECTIVES)
    nodes = min(MAX_GRID_NODES, int(limit * 0.995 / (arrays * per_number)))
    cols = int(nodes**0.5)
    rows = nodes // cols
    while True:
        body = _encode(kind, rows, cols, rng)
        if len(body) <= limit:
            return body, rows, cols
        rows -= max(1, rows // 200)


def _encode(kind: str, rows: int, cols: int, rng: np.random.Generator) -> bytes:
    def array() -> str:
        numbers = number_text(kind, rows * cols, rng)
        return "[" + ",".join(
            "[" + ",".join(numbers[r * cols:(r + 1) * cols]) + "]" for r in range(rows)
        ) + "]"

    arrays = ",".join(
        f'"{objective}":{{' + ",".join(f'"{d}":{array()}' for d in DIRECTIONS) + "}"
        for objective in OBJECTIVES
    )
    head = {
        k: v for k, v in paper_example().items() if k not in ("grid", "weights", "goal")
    } | {"grid": {"rows": rows, "cols": cols}, "method": "dp", "waypoints": {"count": 100}}
    text = json.dumps(head)[:-1] + ', "weights": {"arrays": {' + arrays + "}}}"
    return text.encode()


def _status(pid: int, field: str) -> int:
    """A ``/proc/<pid>/status`` figure in bytes (``VmHWM``, ``VmRSS``)."""
    text = Path(f"/proc/{pid}/status").read_text()
    return int(re.search(rf"^{field}:\s+(\d+) kB", text, re.M)[1]) * 1024


def _reset_peak(pid: int) -> None:
    Path(f"/proc/{pid}/clear_refs").write_text("5")  # 5: reset the peak RSS to the current one


def _workers(pid: int) -> list[int]:
    """The planning workers among ``pid``'s children (not multiprocessing's resource tracker)."""
    path = Path(f"/proc/{pid}/task/{pid}/children")
    children = [int(p) for p in path.read_text().split()] if path.exists() else []
    return [
        child for child in children
        if b"resource_tracker" not in Path(f"/proc/{child}/cmdline").read_bytes()
    ]


def start_server(tmp: Path, workers: int) -> tuple[subprocess.Popen, str]:
    env = os.environ | {
        "CURVEPLAN_DATABASE": str(tmp / "plans.sqlite3"),
        "CURVEPLAN_AUTOPILOT_EMBEDDED": "false",
        "CURVEPLAN_PLANNING_WORKERS": str(workers),
    }
    server = subprocess.Popen(
        [sys.executable, "-m", "service.cli", "serve", "--port", "0"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )
    for line in server.stdout:
        if found := re.search(r"http://127\.0\.0\.1:(\d+)", line):
            # Drain the log, so a full pipe never blocks the server.
            threading.Thread(target=server.stdout.read, daemon=True).start()
            return server, f"http://127.0.0.1:{found[1]}"
    raise SystemExit("the server did not start")


def measure(kind: str, parallel: int, workers: int) -> None:
    body, rows, cols = dense_body(kind)
    with tempfile.TemporaryDirectory() as tmp:
        server, url = start_server(Path(tmp), workers)
        try:
            with httpx.Client(base_url=url, timeout=600) as http:
                assert http.get("/health").status_code == 200
            time.sleep(0.5)
            pids = [server.pid, *_workers(server.pid)]
            before = {pid: _status(pid, "VmRSS") for pid in pids}
            for pid in pids:
                _reset_peak(pid)
            answers: list[tuple[int, float]] = []

            def post() -> None:
                started = time.perf_counter()
                with httpx.Client(base_url=url, timeout=600) as http:
                    status = http.post(
                        "/plan", content=body, headers={"content-type": "application/json"}
                    ).status_code
                answers.append((status, time.perf_counter() - started))

            threads = [threading.Thread(target=post) for _ in range(parallel)]
            started = time.perf_counter()
            for thread in threads:
                thread.start()
            for thread in threads:
                thread.join()
            elapsed = time.perf_counter() - started
            peaks = {pid: _status(pid, "VmHWM") - before[pid] for pid in pids}
        finally:
            server.terminate()
            server.wait(timeout=30)
    statuses = sorted({status for status, _ in answers})
    size = len(body)
    server_peak = peaks[server.pid]
    arrays = len(DIRECTIONS) * len(OBJECTIVES)
    print(
        f"{kind:8} {size / MIB:4.1f} MiB ({rows} x {cols} x {arrays} numbers, "
        f"{size / (rows * cols * arrays):4.1f} B each) x{parallel}: {statuses} in {elapsed:5.1f} s;"
        f" server peak +{server_peak / MIB:5.0f} MiB = {server_peak / size / parallel:4.1f} x body"
        + "".join(f"; worker +{peaks[pid] / MIB:.0f} MiB" for pid in pids if pid != server.pid)
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kinds", default="int1,float6,float17")
    parser.add_argument("--parallel", type=int, default=1)
    parser.add_argument("--workers", type=int, default=1)
    args = parser.parse_args()
    for kind in args.kinds.split(","):
        measure(kind, args.parallel, args.workers)


if __name__ == "__main__":
    main()
