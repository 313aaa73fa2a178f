"""Two ``curveplan serve`` replicas on one PostgreSQL database are one service to their clients:
what one stores the other serves at once, concurrent writes through both lose and duplicate
nothing, and a replica killed mid-write loses no plan it acknowledged."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator

import httpx
import pytest

from service.schemas import paper_example

from .serving import Replica, serving_replicas

#: Concurrent clients of the two replicas, and the plans each creates.
CLIENTS = 32
PLANS_PER_CLIENT = 3


@pytest.fixture
def replicas(postgres_database: str) -> Iterator[list[Replica]]:
    """Two replicas on a fresh database, each planning in one worker process, no embedded
    autopilot (it is per replica and would need a port each)."""
    settings = {
        "database": postgres_database,
        "planning_workers": "1",
        "autopilot_embedded": "false",
    }
    with serving_replicas(2, settings) as started:
        yield started


def listed_ids(http: httpx.Client) -> list[str]:
    """Every plan id ``GET /plans`` lists, page after page, in order."""
    ids: list[str] = []
    cursor = None
    while True:
        params = {"limit": 100} | ({"cursor": cursor} if cursor else {})
        page = http.get("/plans", params=params)
        assert page.status_code == 200, page.text
        ids += [item["id"] for item in page.json()["items"]]
        cursor = page.json()["next_cursor"]
        if cursor is None:
            return ids


def test_a_plan_made_through_one_replica_is_served_and_deleted_through_the_other(replicas):
    one, other = replicas
    with (
        httpx.Client(base_url=one.url, timeout=30) as first,
        httpx.Client(base_url=other.url, timeout=30) as second,
    ):
        created = first.post("/plan", json=paper_example())
        assert created.status_code == 201, created.text
        plan = created.json()

        read = second.get(f"/plans/{plan['id']}")
        assert read.status_code == 200, other.tail()
        assert read.json() == plan
        assert listed_ids(second) == [plan["id"]]
        page = second.get(f"/plans/{plan['id']}/view")
        assert page.status_code == 200
        assert plan["id"] in page.text
        figure = second.get(f"/plans/{plan['id']}/figures/grid.svg")
        assert figure.status_code == 200
        assert figure.headers["content-type"].startswith("image/svg+xml")

        assert second.delete(f"/plans/{plan['id']}").status_code == 204
        assert first.get(f"/plans/{plan['id']}").status_code == 404
        assert listed_ids(first) == []


def test_concurrent_clients_of_both_replicas_lose_and_duplicate_no_plan(replicas):
    answers: list[tuple[int, str | None]] = []
    lock = threading.Lock()
    go = threading.Barrier(CLIENTS)

    def client(number: int) -> None:
        replica = replicas[number % len(replicas)]
        with httpx.Client(base_url=replica.url, timeout=60) as http:
            go.wait()
            for _ in range(PLANS_PER_CLIENT):
                response = http.post("/plan", json=paper_example())
                plan_id = response.json().get("id") if response.status_code == 201 else None
                with lock:
                    answers.append((response.status_code, plan_id))

    threads = [threading.Thread(target=client, args=(n,)) for n in range(CLIENTS)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()

    assert [status for status, _ in answers] == [201] * CLIENTS * PLANS_PER_CLIENT
    created = [plan_id for _, plan_id in answers]
    assert len(set(created)) == len(created)
    for replica in replicas:
        with httpx.Client(base_url=replica.url, timeout=30) as http:
            listed = listed_ids(http)
            assert len(listed) == len(set(listed)), "a plan listed twice"
            assert set(listed) == set(created)
            assert http.get("/plans", params={"limit": 1}).json()["total"] == len(created)


def test_a_replica_killed_mid_writes_loses_no_plan_it_acknowledged(replicas):
    victim, survivor = replicas
    acknowledged: dict[str, list[str]] = {victim.url: [], survivor.url: []}
    refused: dict[str, list[str]] = {victim.url: [], survivor.url: []}
    lock = threading.Lock()
    stop = threading.Event()

    def client(replica: Replica) -> None:
        with httpx.Client(base_url=replica.url, timeout=30) as http:
            while not stop.is_set():
                try:
                    response = http.post("/plan", json=paper_example())
                except httpx.TransportError as exc:  # the victim, once killed
                    with lock:
                        refused[replica.url].append(type(exc).__name__)
                    time.sleep(0.01)
                    continue
                with lock:
                    if response.status_code == 201:
                        acknowledged[replica.url].append(response.json()["id"])
                    else:
                        refused[replica.url].append(str(response.status_code))

    def count(replica: Replica) -> int:
        with lock:
            return len(acknowledged[replica.url])

    def wait_for(replica: Replica, plans: int) -> None:
        deadline = time.monotonic() + 20
        while count(replica) < plans:
            assert time.monotonic() < deadline, replica.tail()
            time.sleep(0.01)

    threads = [threading.Thread(target=client, args=(r,)) for r in replicas for _ in range(3)]
    for thread in threads:
        thread.start()
    try:
        wait_for(victim, 10)
        victim.kill()  # with requests in flight: some POSTs to it get no answer
        wait_for(survivor, count(survivor) + 10)  # writes go on through the survivor
    finally:
        stop.set()
        for thread in threads:
            thread.join()

    assert refused[survivor.url] == []
    assert refused[victim.url], "the victim was killed after every write had ended"
    with httpx.Client(base_url=survivor.url, timeout=30) as http:
        listed = listed_ids(http)
        assert len(listed) == len(set(listed))
        for plan_id in acknowledged[victim.url] + acknowledged[survivor.url]:
            assert plan_id in listed
            assert http.get(f"/plans/{plan_id}").status_code == 200
