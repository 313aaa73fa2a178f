"""POST /plan under wrk: the paper's request from 32 keep-alive connections to ``curveplan serve``.

    apt-get install wrk
    python bench/bench_wrk.py [--duration 10] [--connections 32] [--threads 2]
                              [--planning-workers N]

Starts the API as ``curveplan serve`` runs it (bench/bench_api.py's :class:`Server`: uvicorn on
127.0.0.1, a port the OS chose, a store of its own in a temporary folder, the embedded autopilot
off so that no fixed UDP port is taken), checks that one POST /plan answers 201, then runs

    wrk -t2 -c32 -d10s --latency -s post_plan.lua http://127.0.0.1:PORT/plan

with a Lua script that sends the paper's request (``service.schemas.paper_example()``) as JSON.
Target on the 2-core machine: >= 300 requests/s and p99 <= 150 ms, every answer a 2xx.

Printed beside them, from the same run: the CPU milliseconds per request of the server process
and of its planning workers, and the baseline, the in-process cost of one paper plan
(``service.pipeline.make_plan`` on the validated request), with the throughput it implies on
one core and the ratio of the server's throughput to it. A run in which wrk saw any non-2xx
answer or socket error says so loudly and exits 1. Figures only, no assertions on speed.

To compare with another checkout (run the bench from there, so that both the bench's baseline
and the server import it): ``cd /tmp/other && PYTHONPATH=/tmp/other python
/work/main/bench/bench_wrk.py``; the first line names the ``service`` package in use.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from collections import deque
from dataclasses import dataclass
from pathlib import Path

from bench_api import Server

import service
from service.pipeline import make_plan
from service.schemas import PlanRequest, paper_example

TARGET_RATE = 300.0
TARGET_P99_MS = 150.0

_UNIT_MS = {"us": 1e-3, "ms": 1.0, "s": 1e3, "m": 60e3}


@dataclass(frozen=True)
class WrkResult:
    """What one wrk run reports: throughput, latency percentiles and the failures it counted."""

    requests: int
    rate: float
    percentiles_ms: dict[int, float]
    non_2xx: int
    socket_errors: dict[str, int]

    @property
    def failures(self) -> int:
        return self.non_2xx + sum(self.socket_errors.values())


def lua_script(body: str) -> str:
    """A wrk script that POSTs ``body`` as JSON; the body sits in a Lua long string whose
    level is chosen so that no closing bracket inside the body can end it early."""
    level = 0
    while f"]{'=' * level}]" in body:
        level += 1
    fence = "=" * level
    return (
        'wrk.method = "POST"\n'
        f"wrk.body = [{fence}[{body}]{fence}]\n"
        'wrk.headers["Content-Type"] = "application/json"\n'
    )


def duration_ms(text: str) -> float:
    """wrk's spelling of a duration (``812.00us``, ``9.54ms``, ``1.02s``, ``1.50m``) in ms."""
    found = re.fullmatch(r"([\d.]+)(us|ms|s|m)", text)
    if found is None:
        raise ValueError(f"not a wrk duration: {text!r}")
    return float(found[1]) * _UNIT_MS[found[2]]


def parse_wrk(output: str) -> WrkResult:
    """The figures of ``wrk --latency`` output; :class:`ValueError` when one is missing."""
    rate = re.search(r"^Requests/sec:\s+([\d.]+)", output, re.M)
    total = re.search(r"^\s*(\d+) requests in ", output, re.M)
    if rate is None or total is None:
        raise ValueError(f"wrk's output has no request count or rate:\n{output}")
    percentiles = {
        int(share): duration_ms(value)
        for share, value in re.findall(r"^\s+(50|75|90|99)%\s+(\S+)", output, re.M)
    }
    if not {50, 90, 99} <= percentiles.keys():
        raise ValueError(f"wrk's output has no latency distribution (--latency):\n{output}")
    non_2xx = re.search(r"Non-2xx or 3xx responses:\s+(\d+)", output)
    sockets = re.search(
        r"Socket errors: connect (\d+), read (\d+), write (\d+), timeout (\d+)", output
    )
    socket_errors = dict(
        zip(("connect", "read", "write", "timeout"),
            (int(n) for n in sockets.groups()) if sockets else (0, 0, 0, 0), strict=True)
    )
    return WrkResult(int(total[1]), float(rate[1]), percentiles,
                     int(non_2xx[1]) if non_2xx else 0, socket_errors)


def in_process_plan_ms(count: int) -> float:
    """Median milliseconds of ``make_plan`` on the validated paper request (after a warm-up)."""
    request = PlanRequest.model_validate(paper_example())
    for _ in range(10):
        make_plan(request)
    samples = []
    for _ in range(count):
        started = time.perf_counter()
        make_plan(request)
        samples.append((time.perf_counter() - started) * 1000.0)
    return sorted(samples)[len(samples) // 2]


def drain(stream: object, kept: deque[str]) -> None:
    """Read the server's stderr to its end, keeping the last lines: an unread pipe would fill
    with error logs and stall the server mid-run."""
    for line in stream:  # type: ignore[attr-defined]
        kept.append(line.rstrip())


def check_one_plan(url: str, body: bytes) -> None:
    """One POST /plan before the load: it must be a 201 holding a plan, or the run is void."""
    request = urllib.request.Request(
        f"{url}/plan", data=body, headers={"Content-Type": "application/json"}, method="POST"
    )
    with urllib.request.urlopen(request, timeout=60) as answer:
        document = json.loads(answer.read())
        if answer.status != 201 or "path" not in document:
            raise SystemExit(f"POST /plan answered {answer.status}, not a plan: {document}")


def run_wrk(url: str, script: Path, threads: int, connections: int, seconds: int) -> str:
    command = ["wrk", f"-t{threads}", f"-c{connections}", f"-d{seconds}s", "--latency",
               "-s", str(script), f"{url}/plan"]
    print("   $", " ".join(command))
    done = subprocess.run(command, capture_output=True, text=True, timeout=seconds + 120)
    if done.returncode != 0:
        raise SystemExit(f"wrk failed ({done.returncode}):\n{done.stdout}{done.stderr}")
    return done.stdout


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=int, default=10, help="seconds of load")
    parser.add_argument("--connections", type=int, default=32)
    parser.add_argument("--threads", type=int, default=2, help="wrk's threads")
    parser.add_argument("--planning-workers", type=int, default=None,
                        help="CURVEPLAN_PLANNING_WORKERS of the server (default: its default)")
    parser.add_argument("--baseline-plans", type=int, default=300,
                        help="in-process make_plan calls for the baseline")
    args = parser.parse_args()
    if shutil.which("wrk") is None:
        print("wrk is not installed: apt-get install wrk", file=sys.stderr)
        return 2
    print(f"service package: {Path(service.__file__).parent}")
    body = json.dumps(paper_example())
    settings = {} if args.planning_workers is None else {
        "planning_workers": str(args.planning_workers)}
    with tempfile.TemporaryDirectory(prefix="curveplan-wrk-") as folder:
        script = Path(folder) / "post_plan.lua"
        script.write_text(lua_script(body))
        server = Server(Path(folder) / "plans.sqlite3", **settings)
        errors: deque[str] = deque(maxlen=20)
        threading.Thread(target=drain, args=(server.process.stderr, errors), daemon=True).start()
        try:
            check_one_plan(server.url, body.encode())
            cpu_before = server.cpu_seconds()
            output = run_wrk(server.url, script, args.threads, args.connections, args.duration)
            cpu_after = server.cpu_seconds()
        finally:
            server.stop()
    result = parse_wrk(output)
    server_ms, workers_ms = ((after - before) * 1000.0 / max(result.requests, 1)
                             for after, before in zip(cpu_after, cpu_before, strict=True))
    plan_ms = in_process_plan_ms(args.baseline_plans)
    p = result.percentiles_ms
    print(f"\nPOST /plan (paper 4x4), wrk {args.threads} threads, {args.connections} connections, "
          f"{args.duration} s: {result.requests} requests")
    print(f"   {'':30}{'measured':>10}{'target':>10}")
    print(f"   {'requests/s':30}{result.rate:10.1f}{f'>= {TARGET_RATE:.0f}':>10}"
          f"   {'met' if result.rate >= TARGET_RATE else 'NOT MET'}")
    print(f"   {'p50 ms':30}{p[50]:10.2f}")
    print(f"   {'p90 ms':30}{p[90]:10.2f}")
    print(f"   {'p99 ms':30}{p[99]:10.2f}{f'<= {TARGET_P99_MS:.0f}':>10}"
          f"   {'met' if p[99] <= TARGET_P99_MS else 'NOT MET'}")
    print(f"   {'non-2xx answers':30}{result.non_2xx:10d}{'0':>10}")
    print(f"   {'socket errors':30}{sum(result.socket_errors.values()):10d}{'0':>10}"
          f"   {result.socket_errors}")
    print(f"   CPU ms per request: server {server_ms:.2f}, planning workers {workers_ms:.2f}")
    print(f"\n   baseline: make_plan in-process, median of {args.baseline_plans}: {plan_ms:.2f} ms"
          f" = {1000.0 / plan_ms:.0f} plans/s on one core")
    print(f"   ratio server requests/s / in-process plans/s: {result.rate * plan_ms / 1000.0:.2f}")
    if result.failures:
        print(f"\n!!! {result.failures} FAILED REQUESTS: {result.non_2xx} non-2xx answers, "
              f"socket errors {result.socket_errors}; the figures above are not valid !!!")
        if errors:
            print("   the server's last log lines:\n   " + "\n   ".join(errors))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
