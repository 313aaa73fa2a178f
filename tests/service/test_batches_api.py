"""``POST /batches`` and ``GET /batches/{id}``: accepted at once, planned in the background (in
the service's own workers, or on a real Dask cluster the test starts), every plan readable at
``/plans/{id}``, bad bodies refused naming the line, and a cap on batches in flight."""

from __future__ import annotations

import json
import logging
import time
from datetime import UTC, datetime, timedelta

import pytest
from distributed import LocalCluster

from service.schemas import paper_example
from service.store import PlanStore
from service.store.batch_records import BatchLine

PAPER = paper_example()
UNREACHABLE = PAPER | {"blocked": [2, 5]}
#: Some 0.2 s of planning: a batch of these is still running when the next request arrives.
SLOW = PAPER | {
    "grid": {"rows": 300, "cols": 300, "cell_size_m": 1.0},
    "weights": {"random": {"objectives": ["distance", "time"], "seed": 1}},
    "method": "auto",
    "start": 1,
    "goal": 90_000,
}
NDJSON = {"content-type": "application/x-ndjson"}
#: The scheduler's health routes on a free loopback port, not on 8787 (which may be taken).
LOOPBACK_HTTP = {"dashboard_address": "127.0.0.1:0"}


def finished(client, accepted: dict, timeout_s: float = 60.0) -> dict:
    """The batch's status once it is done (polled, as a client would)."""
    deadline = time.monotonic() + timeout_s
    while True:
        response = client.get(accepted["status"])
        assert response.status_code == 200, response.text
        status = response.json()
        if status["state"] == "done" or time.monotonic() > deadline:
            return status
        time.sleep(0.02)


def test_a_batch_is_accepted_then_planned_and_each_plan_is_readable(client):
    response = client.post("/batches", json=[PAPER, UNREACHABLE, PAPER | {"objective": "time"}])
    assert response.status_code == 202, response.text
    accepted = response.json()
    assert accepted["total"] == 3
    assert accepted["status"] == f"/batches/{accepted['id']}" == response.headers["location"]

    status = finished(client, accepted)
    assert (status["state"], status["total"], status["done"], status["failed"]) == (
        "done", 3, 3, 1)
    assert [plan["line"] for plan in status["plans"]] == [1, 3]
    (error,) = status["errors"]
    assert error["line"] == 2
    assert error["field"] == "goal"
    assert "unreachable" in error["reason"]
    for plan, request in zip(status["plans"], (PAPER, PAPER | {"objective": "time"}), strict=True):
        stored = client.get(f"/plans/{plan['id']}")
        assert stored.status_code == 200
        assert stored.json()["id"] == plan["id"]
        assert client.get(f"/plans/{plan['id']}/request").json()["objective"] == (
            request["objective"])
    assert client.get("/plans").json()["total"] == 2


def test_json_lines_are_accepted_and_known_by_their_line(client):
    body = "\n".join([json.dumps(PAPER), "", json.dumps(UNREACHABLE)]) + "\n"
    response = client.post("/batches", content=body, headers=NDJSON)
    assert response.status_code == 202, response.text
    status = finished(client, response.json())
    assert [plan["line"] for plan in status["plans"]] == [1]
    assert [error["line"] for error in status["errors"]] == [3]  # line 2 is blank


@pytest.mark.parametrize(
    ("body", "headers", "field", "says"),
    [
        (json.dumps([PAPER, PAPER, PAPER | {"grid": {"rows": 0, "cols": 4}}]), {},
         "line 3: grid.rows", "greater than or equal to 1"),
        (json.dumps(PAPER) + "\n{not json\n", NDJSON, "line 2: request", "malformed JSON"),
        (json.dumps(PAPER), {}, "request", "must be a JSON array"),
        ("[]", {}, "request", "holds no plan request"),
        ("[" + ",".join([json.dumps(PAPER)] * 4) + "]", {}, "request",
         "holds 4 plan requests, more than the 3"),
    ],
    ids=["invalid-field", "invalid-json-line", "not-an-array", "empty", "too-many"],
)
def test_a_bad_body_is_refused_whole_naming_the_line(make_client, assert_problem, body, headers,
                                                     field, says):
    client = make_client(max_batch_requests=3)
    response = client.post("/batches", content=body,
                           headers={"content-type": "application/json"} | headers)
    problem = assert_problem(response, 422, field)
    assert says in problem["detail"]
    assert client.get("/plans").json()["total"] == 0  # nothing was planned


def test_a_body_of_another_media_type_is_415(client, assert_problem):
    response = client.post("/batches", content="x", headers={"content-type": "text/plain"})
    assert_problem(response, 415, "content-type", where="header")


def test_beyond_the_batches_in_flight_the_next_is_429_with_retry_after(make_client,
                                                                        assert_problem):
    client = make_client(max_batches_in_flight=1)
    first = client.post("/batches", json=[SLOW, SLOW])
    assert first.status_code == 202, first.text
    refused = client.post("/batches", json=[PAPER])
    problem = assert_problem(refused, 429)
    assert problem["type"] == "urn:curveplan:problem:batches-busy"
    assert int(refused.headers["retry-after"]) >= 1
    # A cap, not a ban: once the first is done, the next is accepted.
    assert finished(client, first.json())["done"] == 2
    assert client.post("/batches", json=[PAPER]).status_code == 202


def test_a_batch_posted_through_one_replica_is_followed_through_another(make_client,
                                                                        postgres_database):
    taker = make_client(database=postgres_database)
    other = make_client(database=postgres_database)
    response = taker.post("/batches", json=[PAPER, UNREACHABLE, PAPER | {"objective": "time"}])
    assert response.status_code == 202, response.text
    accepted = response.json()
    early = other.get(accepted["status"])  # at once, not only when it is done
    assert early.status_code == 200, early.text
    assert early.json()["total"] == 3

    status = finished(other, accepted)
    assert status == taker.get(accepted["status"]).json()
    assert (status["state"], status["done"], status["failed"]) == ("done", 3, 1)
    assert [plan["line"] for plan in status["plans"]] == [1, 3]
    assert [error["line"] for error in status["errors"]] == [2]
    for plan in status["plans"]:
        assert other.get(f"/plans/{plan['id']}").json()["id"] == plan["id"]


def test_a_batch_whose_replica_stopped_is_reported_stalled(make_client, tmp_path):
    database = str(tmp_path / "replicas.sqlite3")
    client = make_client(database=database)
    # A replica that took a batch two minutes ago, planned one line, then died.
    two_minutes_ago = datetime.now(UTC) - timedelta(minutes=2)
    with PlanStore(database, clock=lambda: two_minutes_ago) as gone:
        batch = gone.create_batch(3, owner="gone-replica")
        gone.record_batch_lines(batch.id, [BatchLine(1, plan_id="plan-1")])
    status = client.get(f"/batches/{batch.id}").json()
    assert (status["state"], status["done"], status["total"]) == ("stalled", 1, 3)
    assert status["updated_at"] == batch.updated_at  # when it last moved
    assert status["plans"] == [{"line": 1, "id": "plan-1"}]


def test_an_unknown_batch_is_404(client, assert_problem):
    assert_problem(client.get("/batches/no-such-batch"), 404, "batch_id", where="path")


def test_a_batch_needs_the_api_key_when_keys_are_set(make_client, assert_problem):
    client = make_client(api_keys=["k1"])
    assert_problem(client.post("/batches", json=[PAPER]), 401)
    accepted = client.post("/batches", json=[PAPER], headers={"Authorization": "Bearer k1"})
    assert accepted.status_code == 202


@pytest.fixture(scope="module")
def scheduler():
    """A real Dask cluster of one worker process on loopback, for the service to plan on."""
    with LocalCluster(processes=True, host="127.0.0.1", n_workers=1, threads_per_worker=1,
                      dashboard_address=None, silence_logs=logging.ERROR,
                      scheduler_kwargs=LOOPBACK_HTTP) as cluster:
        yield cluster.scheduler_address


def test_with_a_dask_scheduler_set_the_batch_is_planned_on_its_cluster(make_client, scheduler):
    client = make_client(dask_scheduler=scheduler)
    requests = [PAPER, UNREACHABLE, *[PAPER | {"objective": "distance"}] * 5]
    response = client.post("/batches", json=requests)
    assert response.status_code == 202, response.text
    status = finished(client, response.json())
    assert (status["done"], status["failed"]) == (7, 1)
    assert [error["line"] for error in status["errors"]] == [2]
    for plan in status["plans"]:
        document = client.get(f"/plans/{plan['id']}").json()
        assert document["objective"] == ("combined" if plan["line"] == 1 else "distance")
    # The plan is the one POST /plan makes of the same request.
    posted = client.post("/plan", json=PAPER).json()
    batched = client.get(f"/plans/{status['plans'][0]['id']}").json()
    ignored = {"id", "created_at", "timings_ms"}
    assert {k: v for k, v in batched.items() if k not in ignored} == {
        k: v for k, v in posted.items() if k not in ignored}
