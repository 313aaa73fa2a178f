"""Two replicas never upload to one autopilot link at once: a link another process holds (by
its PostgreSQL advisory lock) is a 409 naming it, and free again once that process ends, even by
SIGKILL; other links, and this replica's own transfers to the link, are not held up."""

from __future__ import annotations

import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager

import psycopg
import pytest
from fastapi.testclient import TestClient

from mavlink.gcs.vehicles import vehicle_at
from mavlink.mock.autopilot import MockAutopilot
from mavlink.protocol.faults import Faults
from service.link_locks import (
    LINK_LOCK_CLASS,
    LinkHeldElsewhere,
    PostgresLinkLocks,
    link_key,
    link_locks_for,
)
from service.store import PlanStore
from service.store.postgres import LOCK_CLASS

from .test_api_uploads import planned

#: Another replica, as far as the link is concerned: the service's own lock code in a process
#: of its own, on the same database, holding ``target`` until its stdin closes.
HOLDER = """
import sys
from service.link_locks import link_locks_for
from service.store import PlanStore

with PlanStore(sys.argv[1]) as store, link_locks_for(store) as locks, locks.hold(sys.argv[2]):
    print("held", flush=True)
    sys.stdin.read()
"""


def canonical(url: str) -> str:
    """The URL as the service keys its lock: the vehicle's canonical spelling."""
    return vehicle_at(url).url


@contextmanager
def holder(database: str, target: str) -> Iterator[subprocess.Popen]:
    """A process holding ``target``'s link lock on ``database``, once it holds it; ended
    (stdin closed, or killed if it lingers) at the end unless the test ended it."""
    process = subprocess.Popen(
        [sys.executable, "-c", HOLDER, database, canonical(target)],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        line = process.stdout.readline()
        assert line == "held\n", process.stderr.read()
        yield process
    finally:
        if process.poll() is None:
            process.kill()
        process.wait()


def end_normally(process: subprocess.Popen) -> None:
    process.stdin.close()
    assert process.wait(timeout=10) == 0, process.stderr.read()


def lock_holders(database: str) -> int:
    """Sessions holding a link lock on ``database`` (what an operator reads in ``pg_locks``)."""
    with psycopg.connect(database) as connection:
        return connection.execute(
            "SELECT count(*) FROM pg_locks WHERE locktype = 'advisory' "
            "AND classid::bigint = %s AND objsubid = 2 AND granted",
            (LINK_LOCK_CLASS,),
        ).fetchone()[0]


def wait_until_no_holder(database: str) -> None:
    """The server drops a dead session's locks once it sees the connection gone."""
    deadline = time.monotonic() + 10
    while lock_holders(database):
        assert time.monotonic() < deadline, "the dead holder's lock was never dropped"
        time.sleep(0.02)


@pytest.fixture
def on_postgres(make_client, postgres_database) -> Callable[..., TestClient]:
    """``on_postgres(*urls)``: a replica on the test's PostgreSQL database that may upload to
    the vehicles at ``urls``."""
    return lambda *urls: make_client(database=postgres_database, autopilot_targets=list(urls))


def test_an_upload_to_a_link_another_replica_holds_is_a_409_until_it_ends(
    on_postgres, postgres_database, assert_problem
):
    with MockAutopilot("udpin:127.0.0.1:0") as vehicle:
        client = on_postgres(vehicle.gcs_url)
        plan_id, mission = planned(client)
        before = vehicle.mission()
        body = {"target": vehicle.gcs_url}
        with holder(postgres_database, vehicle.gcs_url) as other:
            refused = client.post(f"/plans/{plan_id}/upload", json=body)
            problem = assert_problem(refused, 409)
            assert problem["type"] == "urn:curveplan:problem:link-busy"
            assert canonical(vehicle.gcs_url) in problem["detail"]
            assert "another replica" in problem["detail"]
            assert vehicle.mission() == before  # nothing was sent
            # Refused before it began: there is no upload of the plan to show.
            assert client.get(f"/plans/{plan_id}/upload").status_code == 404

            end_normally(other)
            uploaded = client.post(f"/plans/{plan_id}/upload", json=body)
        assert uploaded.status_code == 200, uploaded.text
        assert vehicle.mission() == list(mission.items)
    assert lock_holders(postgres_database) == 0  # released when the transfer ended


def test_the_link_of_a_replica_killed_while_holding_it_is_free_again(
    on_postgres, postgres_database, assert_problem
):
    with MockAutopilot("udpin:127.0.0.1:0") as vehicle:
        client = on_postgres(vehicle.gcs_url)
        plan_id, mission = planned(client)
        body = {"target": vehicle.gcs_url}
        with holder(postgres_database, vehicle.gcs_url) as other:
            assert_problem(client.post(f"/plans/{plan_id}/upload", json=body), 409)
            other.kill()  # SIGKILL: no unlock, the process just vanishes
            other.wait()
            wait_until_no_holder(postgres_database)
            uploaded = client.post(f"/plans/{plan_id}/upload", json=body)
        assert uploaded.status_code == 200, uploaded.text
        assert vehicle.mission() == list(mission.items)


def test_a_link_held_elsewhere_does_not_hold_up_uploads_to_another(
    on_postgres, postgres_database, assert_problem
):
    with (
        MockAutopilot("udpin:127.0.0.1:0") as held,
        MockAutopilot("udpin:127.0.0.1:0") as free,
    ):
        client = on_postgres(held.gcs_url, free.gcs_url)
        plan_id, mission = planned(client)
        with holder(postgres_database, held.gcs_url):
            to_free = client.post(f"/plans/{plan_id}/upload", json={"target": free.gcs_url})
            assert to_free.status_code == 200, to_free.text
            to_held = client.post(f"/plans/{plan_id}/upload", json={"target": held.gcs_url})
            assert_problem(to_held, 409)
        assert free.mission() == list(mission.items)


def test_uploads_of_one_replica_to_one_link_take_turns_while_other_replicas_are_kept_off(
    on_postgres, postgres_database
):
    with MockAutopilot("udpin:127.0.0.1:0", send_faults=Faults(delay=0.02)) as vehicle:
        client = on_postgres(vehicle.gcs_url)
        plans = [planned(client, waypoints={"count": count}) for count in (20, 21)]
        body = {"target": vehicle.gcs_url, "verify": False}
        answers = {}

        def upload(plan_id: str) -> None:
            answers[plan_id] = client.post(f"/plans/{plan_id}/upload", json=body)

        uploads = [threading.Thread(target=upload, args=(plan_id,)) for plan_id, _ in plans]
        for thread in uploads:
            thread.start()
        try:
            deadline = time.monotonic() + 10
            while not lock_holders(postgres_database):
                assert time.monotonic() < deadline, "no upload took the link's lock"
                time.sleep(0.01)
            # Another replica (a session of its own on the same database) is kept off.
            with (
                PlanStore(postgres_database) as store,
                link_locks_for(store) as elsewhere,
                pytest.raises(LinkHeldElsewhere),
                elsewhere.hold(canonical(vehicle.gcs_url)),
            ):
                pass
        finally:
            for thread in uploads:
                thread.join(timeout=60)
        assert [answers[plan_id].status_code for plan_id, _ in plans] == [200, 200]
        assert vehicle.mission() in ([list(m.items) for _, m in plans])
    assert lock_holders(postgres_database) == 0


def test_the_lock_key_is_sha256_of_the_canonical_url_and_its_class_is_the_links_own(
    postgres_database,
):
    """What an operator computes in SQL to find which replica holds a link in ``pg_locks``."""
    url = canonical("udpout:localhost:14550")
    assert url == "udpout:127.0.0.1:14550"
    with psycopg.connect(postgres_database) as connection:
        in_sql = connection.execute(
            "SELECT ('x' || left(encode(sha256(convert_to(%s, 'UTF8')), 'hex'), 8))"
            "::bit(32)::int",
            (url,),
        ).fetchone()[0]
    assert link_key(url) == in_sql
    assert LINK_LOCK_CLASS != LOCK_CLASS


def test_with_sqlite_there_is_one_replica_and_nothing_to_lock(tmp_path):
    with PlanStore(tmp_path / "plans.sqlite3") as store:
        one, another = link_locks_for(store), link_locks_for(store)
        assert not isinstance(one, PostgresLinkLocks)
        with one.hold("udpout:127.0.0.1:14550"), another.hold("udpout:127.0.0.1:14550"):
            pass


def test_the_served_app_takes_link_locks_on_postgresql(make_client, postgres_database):
    client = make_client(database=postgres_database)
    assert isinstance(client.app.state.transfer_pool.link_locks, PostgresLinkLocks)
