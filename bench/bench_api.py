"""The REST API's speed: POST /plan in-process and over loopback, and a 300 x 300 grid end to end.

    python bench/bench_api.py [--requests 500] [--load 3000] [--clients 32]

Three figures, each beside a baseline measured in the same run, and the ratio:

1. ``POST /plan`` for the paper's 4x4 request through the app in-process (FastAPI's TestClient):
   p50 and p99 latency (targets: p50 <= 10 ms, p99 <= 30 ms), against ``make_plan`` alone (the
   pipeline without HTTP, validation or the store).
2. The same request against a real ``uvicorn`` server on 127.0.0.1 (started here on a free port,
   stopped at the end) with 32 concurrent clients: requests per second, errors and the CPU per
   request of the server and of its planning workers (target: >= 300 req/s, no error), against
   ``GET /health`` on the same server (HTTP alone) and against a server that plans in its own
   process (``CURVEPLAN_PLANNING_WORKERS=0``). The load comes from a minimal keep-alive client,
   and once more from ``httpx.AsyncClient``, whose own CPU use on a 2-core machine caps what it
   can measure.
3. A 300 x 300 grid sent as dense arrays, answered end to end over loopback (target <= 1 s),
   against ``make_plan`` of the same request in-process.

Figures only, no assertions. The machine is shared: keep the counts modest.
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

import httpx
import numpy as np
from fastapi.testclient import TestClient

from service.app import create_app
from service.pipeline import make_plan
from service.schemas import PlanRequest, paper_example
from service.settings import Settings


def percentile(samples: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(samples), q))


def dense_request(rows: int, cols: int, seed: int = 0) -> dict:
    """The paper's request on a ``rows x cols`` grid with seeded integer weights as dense arrays."""
    rng = np.random.default_rng(seed)
    arrays = {
        objective: {d: rng.integers(1, 10, size=(rows, cols)).tolist() for d in ("N", "W")}
        for objective in ("distance", "time")
    }
    request = paper_example() | {
        "grid": {"rows": rows, "cols": cols, "cell_size_m": 1.0},
        "weights": {"arrays": arrays},
        "method": "auto",
    }
    del request["start"], request["goal"]  # node 1 to the far corner
    return request


def time_calls(call, count: int) -> list[float]:
    """Milliseconds of each of ``count`` calls (after a warm-up of 20)."""
    for _ in range(20):
        call()
    samples = []
    for _ in range(count):
        started = time.perf_counter()
        call()
        samples.append((time.perf_counter() - started) * 1000.0)
    return samples


def bench_in_process(count: int, store_dir: Path) -> None:
    body = paper_example()
    request = PlanRequest.model_validate(body)
    settings = Settings(database=store_dir / "in-process.sqlite3", autopilot_embedded=False)
    with TestClient(create_app(settings)) as client:

        def post() -> None:
            response = client.post("/plan", json=body)
            if response.status_code != 201:
                raise RuntimeError(response.text)

        api = time_calls(post, count)
    pipeline = time_calls(lambda: make_plan(request), count)
    print(f"1. POST /plan, paper 4x4, in-process, {count} requests")
    print(f"   {'':22}{'p50 ms':>10}{'p99 ms':>10}")
    print(f"   {'POST /plan':22}{percentile(api, 50):10.2f}{percentile(api, 99):10.2f}"
          "   (targets 10 / 30)")
    print(f"   {'make_plan (baseline)':22}{percentile(pipeline, 50):10.2f}"
          f"{percentile(pipeline, 99):10.2f}")
    print(f"   ratio API / pipeline: p50 {percentile(api, 50) / percentile(pipeline, 50):.1f}x, "
          f"p99 {percentile(api, 99) / percentile(pipeline, 99):.1f}x")


class Server:
    """``curveplan``'s API under uvicorn in a child process, on a port the OS chose."""

    def __init__(self, store: Path | str, **settings: str) -> None:
        env = os.environ | {
            "CURVEPLAN_DATABASE": str(store),
            "CURVEPLAN_AUTOPILOT_EMBEDDED": "false",
        } | {f"CURVEPLAN_{name.upper()}": value for name, value in settings.items()}
        # As `curveplan serve` runs it: info logging, the access log on (to /dev/null here).
        code = "from service.app import serve; serve(port=0)"
        self.process = subprocess.Popen(
            [sys.executable, "-c", code],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        for line in self.process.stderr:
            found = re.search(r"http://127\.0\.0\.1:(\d+)", line)
            if found:
                self.url = f"http://127.0.0.1:{found[1]}"
                break
        else:
            raise RuntimeError("the server did not start")

    def cpu_seconds(self) -> tuple[float, float]:
        """CPU seconds so far of the server process and of its planning workers together."""
        workers = sum(cpu_seconds(child) for child in children(self.process.pid))
        return cpu_seconds(self.process.pid), workers

    def stop(self) -> None:
        self.process.terminate()
        self.process.wait(timeout=30)


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of process ``pid`` so far (Linux ``/proc``)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def children(pid: int) -> list[int]:
    """The processes ``pid`` started (its planning workers), from Linux ``/proc``."""
    found = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(child) for child in found.read_text().split()] if found.exists() else []


async def httpx_load(url: str, method: str, path: str, body: bytes | None, total: int,
                     clients: int) -> tuple[float, int]:
    """``total`` requests over ``clients`` concurrent httpx connections: (requests/s, errors)."""
    remaining, errors = clients, 0
    headers = {"content-type": "application/json"}
    limits = httpx.Limits(max_connections=clients, max_keepalive_connections=clients)
    async with httpx.AsyncClient(base_url=url, limits=limits, timeout=60) as http:

        async def worker() -> None:
            nonlocal remaining, errors
            while remaining > 0:
                remaining -= 1
                try:
                    response = await http.request(method, path, content=body, headers=headers)
                    errors += response.status_code >= 400
                except httpx.HTTPError:
                    errors += 1

        await asyncio.gather(*(worker() for _ in range(clients)))  # one each: connect, warm up
        remaining, errors = total, 0
        started = time.perf_counter()
        await asyncio.gather(*(worker() for _ in range(clients)))
        elapsed = time.perf_counter() - started
    return total / elapsed, errors


async def raw_load(url: str, method: str, path: str, body: bytes | None, total: int,
                   clients: int) -> tuple[float, int]:
    """The same load from a minimal HTTP/1.1 keep-alive client (a request written as bytes, the
    answer read by its Content-Length), so that on a 2-core machine the load generator leaves
    the server the CPU that httpx's own machinery would take."""
    rate, errors, _ = await timed_load([url], method, path, body, total, clients)
    return rate, errors


async def timed_load(urls: list[str], method: str, path: str, body: bytes | None, total: int,
                     clients: int) -> tuple[float, int, list[float]]:
    """:func:`raw_load` spread over ``urls`` (client ``i`` talks to ``urls[i % len(urls)]``, as
    a load balancer would spread connections): requests per second, errors, and each request's
    latency in seconds."""
    payload = body or b""
    remaining, errors, latencies = clients, 0, []

    async def worker(url: str) -> None:
        nonlocal remaining, errors
        host, port = url.removeprefix("http://").split(":")
        request = (
            f"{method} {path} HTTP/1.1\r\nhost: {host}\r\ncontent-type: application/json\r\n"
            f"content-length: {len(payload)}\r\n\r\n"
        ).encode() + payload
        reader, writer = await asyncio.open_connection(host, int(port))
        try:
            while remaining > 0:
                remaining -= 1
                sent = time.perf_counter()
                writer.write(request)
                head = await reader.readuntil(b"\r\n\r\n")
                length = re.search(rb"(?im)^content-length: *(\d+)", head)
                await reader.readexactly(int(length[1]) if length else 0)
                latencies.append(time.perf_counter() - sent)
                errors += int(head[9:12]) >= 400
        except (OSError, asyncio.IncompleteReadError):
            errors += 1
        finally:
            writer.close()

    targets = [urls[i % len(urls)] for i in range(clients)]
    await asyncio.gather(*(worker(url) for url in targets))  # one each: warm up
    remaining, errors, latencies = total, 0, []
    started = time.perf_counter()
    await asyncio.gather(*(worker(url) for url in targets))
    return total / (time.perf_counter() - started), errors, latencies


def bench_server(server: Server, in_process: Server, total: int, clients: int) -> None:
    body = json.dumps(paper_example()).encode()
    print(f"\n2. uvicorn on loopback, {clients} concurrent clients, {total} requests a row; "
          f"planning workers: {Settings().planning_workers} (the default)")
    rows = [
        ("POST /plan, minimal client", server, raw_load, "POST", "/plan", body),
        ("GET /health, minimal (baseline)", server, raw_load, "GET", "/health", None),
        ("POST /plan, httpx.AsyncClient", server, httpx_load, "POST", "/plan", body),
        ("POST /plan, no workers", in_process, raw_load, "POST", "/plan", body),
    ]
    print(f"   {'':34}{'req/s':>8}{'errors':>8}{'CPU ms/req: server':>20}{'workers':>9}")
    rates = {}
    for name, target, run, method, path, payload in rows:
        cpu = target.cpu_seconds()
        rate, errors = asyncio.run(run(target.url, method, path, payload, total, clients))
        server_ms, workers_ms = ((a - b) * 1000 / (total + clients)
                                 for a, b in zip(target.cpu_seconds(), cpu, strict=True))
        rates[name] = rate
        print(f"   {name:34}{rate:8.0f}{errors:8d}{server_ms:20.2f}{workers_ms:9.2f}")
    print("   (target: POST /plan >= 300 req/s, 0 errors; \"no workers\": "
          "CURVEPLAN_PLANNING_WORKERS=0, plans in a thread of the server)")
    plans = rates["POST /plan, minimal client"]
    print(f"   ratio POST /plan / GET /health: "
          f"{plans / rates['GET /health, minimal (baseline)']:.2f}; "
          f"workers / no workers: {plans / rates['POST /plan, no workers']:.2f}")


def bench_big_grid(server: Server, size: int) -> None:
    request = dense_request(size, size)
    body = json.dumps(request).encode()
    with httpx.Client(base_url=server.url, timeout=120) as http:
        http.get("/health")  # connection made before the clock starts
        started = time.perf_counter()
        response = http.post("/plan", content=body, headers={"content-type": "application/json"})
        elapsed = time.perf_counter() - started
    status = response.status_code
    started = time.perf_counter()
    make_plan(PlanRequest.model_validate_json(body))
    in_process = time.perf_counter() - started
    print(f"\n3. {size} x {size} grid as dense arrays ({len(body) / 1e6:.1f} MB of JSON)")
    print(f"   {'POST /plan end to end':28}{elapsed * 1000:10.0f} ms   status {status}"
          "   (target <= 1000 ms)")
    print(f"   {'parse + make_plan (baseline)':28}{in_process * 1000:10.0f} ms")
    print(f"   ratio: {elapsed / in_process:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--requests", type=int, default=500, help="in-process POST /plan count")
    parser.add_argument("--load", type=int, default=3000, help="requests against the server")
    parser.add_argument("--clients", type=int, default=32, help="concurrent clients")
    parser.add_argument("--grid", type=int, default=300, help="side of the dense-array grid")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="curveplan-bench-") as folder:
        store_dir = Path(folder)
        bench_in_process(args.requests, store_dir)
        server = Server(store_dir / "served.sqlite3")
        in_process = Server(store_dir / "in-process.sqlite3", planning_workers="0")
        try:
            bench_server(server, in_process, args.load, args.clients)
            bench_big_grid(server, args.grid)
        finally:
            server.stop()
            in_process.stop()


if __name__ == "__main__":
    main()
