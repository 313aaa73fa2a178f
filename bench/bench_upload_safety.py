"""Uploads under attack and under load, against a real ``curveplan serve`` on loopback.

    python bench/bench_upload_safety.py [--rounds 20]

1. Splices: two plans uploaded at once to the embedded mock, as ``embedded`` and as
   ``udpout:localhost:PORT``; after each round, the mission the vehicle holds (read over
   MAVLink) must be exactly one of those answered 200. Counts mixed missions and false 200s.
2. Port scan: an upload to a port that listens and to one that does not, neither allowed:
   the answers and their times (the same answer in about the same time tells nothing).
3. Reads against keyed uploads: 4 loops reading ``/autopilot/mission`` while 40 uploads run;
   counts the uploads answered 409.
4. ``/health`` while 50 uploads to 10 silent vehicles are in flight, against ``/health`` idle
   (the baseline, same run).

Prints; asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import re
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from service.schemas import paper_example  # noqa: E402

KEY = "bench-key-9d3e"
KEYED = {"Authorization": f"Bearer {KEY}"}


@contextmanager
def served(**settings: str) -> Iterator[str]:
    """A ``curveplan serve`` on a free port with these ``CURVEPLAN_*`` settings: its URL."""
    with tempfile.TemporaryDirectory() as store:
        env = os.environ | {
            "CURVEPLAN_DATABASE": f"{store}/plans.sqlite3",
            "CURVEPLAN_AUTOPILOT_ADDRESS": "udpin:127.0.0.1:0",
            "CURVEPLAN_API_KEYS": KEY,
            **{f"CURVEPLAN_{k.upper()}": v for k, v in settings.items()},
        }
        server = subprocess.Popen(
            [sys.executable, "-m", "service.cli", "serve", "--port", "0"],
            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        )
        try:
            for line in server.stdout:
                if found := re.search(r"http://127\.0\.0\.1:(\d+)", line):
                    break
            threading.Thread(target=server.stdout.read, daemon=True).start()  # drain the log
            yield f"http://127.0.0.1:{found[1]}"
        finally:
            server.terminate()
            server.wait(30)


def new_plan(http: httpx.Client, count: int = 20) -> tuple[str, list]:
    document = http.post(
        "/plan", json=paper_example() | {"waypoints": {"count": count}}, headers=KEYED
    ).json()
    return document["id"], document["mission"]["items"]


def splices(http: httpx.Client, rounds: int) -> None:
    gcs_port = http.get("/health").json()["autopilot"]["address"].rsplit(":", 1)[1]
    spellings = ["embedded", f"udpout:localhost:{gcs_port}"]
    plans = [new_plan(http, 20 + 7 * i) for i in range(2)]
    mixed = false_200 = both_200 = 0
    with ThreadPoolExecutor(2) as pool:
        for _ in range(rounds):
            answers = list(pool.map(
                lambda i: http.post(f"/plans/{plans[i][0]}/upload", headers=KEYED,
                                    json={"target": spellings[i]}), range(2)))
            held = http.get("/autopilot/mission", headers=KEYED).json()["items"]
            ok = [plans[i][1] for i, a in enumerate(answers) if a.status_code == 200]
            both_200 += len(ok) == 2
            mixed += all(_positions(held) != _positions(items) for items in ok)
            false_200 += sum(
                a.status_code == 200 and a.json()["verified"] is not True for a in answers
            )
    print(f"1. splices: {rounds} rounds, {mixed} mixed or unreported missions held, "
          f"{false_200} false 200s, {both_200} rounds with both uploads 200")


def _positions(items: list[dict]) -> list[tuple]:
    return [(item["seq"], item["command"], item["x"], item["y"]) for item in items]


def port_scan(http: httpx.Client, plan_id: str) -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as listening:
        listening.bind(("127.0.0.1", 0))
        for name, port in (("listening", listening.getsockname()[1]), ("closed", 9)):
            times, statuses = [], set()
            for _ in range(20):
                started = time.perf_counter()
                answer = http.post(f"/plans/{plan_id}/upload", headers=KEYED,
                                   json={"target": f"udpout:127.0.0.1:{port}", "timeout_s": 2})
                times.append(time.perf_counter() - started)
                statuses.add(answer.status_code)
            print(f"2. port scan, {name} port: answers {sorted(statuses)}, "
                  f"median {statistics.median(times) * 1e3:.1f} ms")


def reads_against_uploads(http: httpx.Client) -> None:
    plans = [new_plan(http, 10 + i % 5)[0] for i in range(40)]
    stop = threading.Event()
    reads: list[int] = []

    def read() -> None:
        with httpx.Client(base_url=str(http.base_url), timeout=30) as own:
            while not stop.is_set():
                reads.append(own.get("/autopilot/mission", headers=KEYED).status_code)

    readers = [threading.Thread(target=read) for _ in range(4)]
    for reader in readers:
        reader.start()
    statuses = [http.post(f"/plans/{p}/upload", json={}, headers=KEYED).status_code
                for p in plans]
    stop.set()
    for reader in readers:
        reader.join()
    print(f"3. reads against keyed uploads: {statuses.count(409)} of 40 uploads answered 409 "
          f"({statuses.count(200)} 200), {len(reads)} reads: {sorted(set(reads))}")


def health_under_load(url: str, http: httpx.Client, targets: list[str]) -> None:
    def health_ms(n: int) -> list[float]:
        times = []
        for _ in range(n):
            started = time.perf_counter()
            http.get("/health")
            times.append((time.perf_counter() - started) * 1e3)
        return times

    idle = health_ms(50)
    plans = [new_plan(http)[0] for _ in range(50)]

    def upload(i: int) -> int:
        with httpx.Client(base_url=url, timeout=60) as own:
            return own.post(f"/plans/{plans[i]}/upload", headers=KEYED,
                            json={"target": targets[i % 10], "timeout_s": 5}).status_code

    with ThreadPoolExecutor(50) as pool:
        running = [pool.submit(upload, i) for i in range(50)]
        time.sleep(0.5)
        loaded = health_ms(50)
        statuses = [f.result() for f in running]
    print(f"4. /health idle: median {statistics.median(idle):.1f} ms, max {max(idle):.1f} ms; "
          f"with 50 uploads to silent vehicles in flight: median "
          f"{statistics.median(loaded):.1f} ms, max {max(loaded):.1f} ms "
          f"(ratio {statistics.median(loaded) / statistics.median(idle):.2f}); the uploads "
          f"answered {sorted(set(statuses))}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=20)
    args = parser.parse_args()
    silent = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(10)]
    for sock in silent:
        sock.bind(("127.0.0.1", 0))
    targets = [f"udpout:127.0.0.1:{sock.getsockname()[1]}" for sock in silent]
    try:
        with served(autopilot_targets=",".join(targets)) as url, httpx.Client(
            base_url=url, timeout=60
        ) as http:
            splices(http, args.rounds)
            port_scan(http, new_plan(http)[0])
            reads_against_uploads(http)
            health_under_load(url, http, targets)
    finally:
        for sock in silent:
            sock.close()


if __name__ == "__main__":
    main()
