"""Two replicas on PostgreSQL against one on SQLite: POST /plan under load, in one run.

    python bench/bench_replicas.py [--load 3000] [--clients 32]

The paper's request, ``--load`` times over ``--clients`` keep-alive connections (the minimal
client of bench/bench_api.py), against:

- one ``curveplan serve`` on its SQLite file (the embedded default): the baseline;
- two ``curveplan serve`` replicas on one throwaway PostgreSQL database (started here, on
  loopback, as the tests start it), the connections spread over both as a load balancer would.

Each row: requests per second, errors, p50 and p99 latency. Every replica has the default
planning workers. On a 2-core machine the two replicas, their workers, PostgreSQL and the load
generator share the same two cores, so the aim is parity (within 20 %), not a gain. Figures
only, no assertions.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import sys
import tempfile
from pathlib import Path

from bench_api import Server, percentile, timed_load

from service.schemas import paper_example

# The tests' throwaway PostgreSQL (tests/postgres_server.py): the same server the suite uses.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from tests.postgres_server import throwaway_postgres


def row(name: str, urls: list[str], body: bytes, total: int, clients: int) -> float:
    rate, errors, latencies = asyncio.run(timed_load(urls, "POST", "/plan", body, total, clients))
    p50, p99 = (percentile(latencies, q) * 1000 for q in (50, 99))
    print(f"   {name:44}{rate:8.0f}{errors:8d}{p50:9.1f}{p99:9.1f}")
    return rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--load", type=int, default=3000, help="requests a row")
    parser.add_argument("--clients", type=int, default=32, help="concurrent connections")
    args = parser.parse_args()
    body = json.dumps(paper_example()).encode()
    print(f"POST /plan (paper 4x4), {args.clients} connections, {args.load} requests a row")
    print(f"   {'':44}{'req/s':>8}{'errors':>8}{'p50 ms':>9}{'p99 ms':>9}")
    with tempfile.TemporaryDirectory() as folder, throwaway_postgres() as postgres:
        single = Server(Path(folder) / "plans.sqlite3")
        try:
            sqlite_rate = row("one replica, SQLite (baseline)", [single.url], body, args.load,
                              args.clients)
        finally:
            single.stop()
        database = postgres.create_database()
        replicas = [Server(database) for _ in range(2)]
        try:
            urls = [replica.url for replica in replicas]
            pg_rate = row("two replicas, one PostgreSQL", urls, body, args.load, args.clients)
            row("one of them alone, PostgreSQL", urls[:1], body, args.load, args.clients)
        finally:
            for replica in replicas:
                replica.stop()
    print(f"   ratio two replicas on PostgreSQL / one on SQLite: {pg_rate / sqlite_rate:.2f}")


if __name__ == "__main__":
    main()
