"""Plans computed in worker processes: the same documents and the same errors as in-process,
and a worker that dies costs no plan but its own request's, at worst."""

from __future__ import annotations

import asyncio
import multiprocessing
import os
import signal
from collections.abc import Callable, Iterator

import pytest
from fastapi.testclient import TestClient

from mavlink.errors import MavlinkError
from planner.errors import PlannerError
from service.app import create_app
from service.pipeline import Limits, make_plan
from service.plan_workers import PlanWorkers
from service.routes.plans import PlanCreate
from service.schemas import PlanRequest, paper_example
from service.settings import Settings
from tests.service.test_api_plans import BAD_REQUESTS, without_timings
from tests.service.worker_probes import STUCK_FLAG, die, stuck_once, what_the_worker_imported

# Plan documents compare exactly (==) here, floats and all: a worker runs the same pipeline on the
# same request as the test's own process, and must give the same document (determinism).


def plan(planner: PlanWorkers, request: PlanRequest) -> dict:
    return asyncio.run(planner.plan(request))


def raised(call: Callable[[], object]) -> Exception:
    """The planner's or the mission's error that ``call`` raises."""
    try:
        call()
    except (PlannerError, MavlinkError) as error:
        return error
    raise AssertionError("no error was raised")


@pytest.fixture(scope="module")
def pooled(tmp_path_factory) -> Iterator[TestClient]:
    """A started app planning in one worker process (started once for the module's tests)."""
    settings = Settings(
        database=tmp_path_factory.mktemp("pooled") / "plans.sqlite3",
        autopilot_embedded=False,
        planning_workers=1,
    )
    with TestClient(create_app(settings)) as client:
        yield client


def test_a_worker_plans_what_the_pipeline_plans_and_stops_with_the_planner():
    before = set(multiprocessing.active_children())
    request = PlanRequest.model_validate(paper_example() | {"objective": "combined"})
    with PlanWorkers(2, Limits()) as planner:
        workers = set(multiprocessing.active_children()) - before
        assert len(workers) == 2
        assert without_timings(plan(planner, request)) == without_timings(make_plan(request))
    assert not any(worker.is_alive() for worker in workers)


@pytest.mark.parametrize(
    ("body", "limits"),
    [
        (paper_example() | {"blocked": [12, 15]}, Limits()),  # unreachable goal
        (paper_example() | {"method": "permutation"}, Limits(max_permutation_paths=19)),
        (paper_example(), Limits(max_waypoints=5)),  # a curve error
        (paper_example() | {"mission": {"altitude_m": 1e30}}, Limits()),  # a mission error
    ],
    ids=["unreachable", "too many paths", "waypoint limit", "altitude"],
)
def test_an_error_crosses_from_the_worker_as_the_pipeline_raised_it(body, limits):
    request = PlanRequest.model_validate(body)
    in_process = raised(lambda: make_plan(request, limits))
    with PlanWorkers(1, limits) as planner:
        from_worker = raised(lambda: plan(planner, request))
    assert type(from_worker) is type(in_process)
    assert str(from_worker) == str(in_process)
    assert vars(from_worker) == vars(in_process)  # count, limit, field, reason


def test_a_plan_whose_worker_is_killed_is_planned_again_in_a_new_worker(tmp_path, monkeypatch):
    flag = tmp_path / "stuck.pid"
    monkeypatch.setenv(STUCK_FLAG, str(flag))
    request = PlanRequest.model_validate(paper_example())

    async def kill_the_stuck_worker_while_it_plans() -> dict:
        with PlanWorkers(1, Limits(), plan=stuck_once) as planner:
            planning = asyncio.ensure_future(planner.plan(request))
            while not flag.exists() or not flag.read_text():
                await asyncio.sleep(0.01)
            os.kill(int(flag.read_text()), signal.SIGKILL)
            return await planning

    document = asyncio.run(kill_the_stuck_worker_while_it_plans())
    assert without_timings(document) == without_timings(make_plan(request))


def test_an_api_request_reaches_the_worker_as_a_plain_plan_request():
    # Unpickling the API's PlanCreate would import the whole web app (and matplotlib) into
    # every worker: some 60 MB each.
    body = PlanCreate.model_validate(paper_example() | {"upload": {"target": "embedded"}})
    with PlanWorkers(1, Limits(), plan=what_the_worker_imported) as planner:
        assert plan(planner, body) == {"request": "PlanRequest", "web app": False}


def test_a_request_that_kills_its_workers_twice_is_a_503_and_the_service_lives_on(
    pooled, assert_problem
):
    working = pooled.app.state.plan_workers
    with PlanWorkers(1, Limits(), plan=die) as dying:
        pooled.app.state.plan_workers = dying
        try:
            problem = assert_problem(pooled.post("/plan", json=paper_example()), 503)
        finally:
            pooled.app.state.plan_workers = working
    assert problem["type"] == "urn:curveplan:problem:planner-unavailable"
    assert pooled.post("/plan", json=paper_example()).status_code == 201


def test_the_api_plans_in_workers_what_it_plans_in_process(pooled, client):
    request = paper_example() | {"objective": "time"}
    served = pooled.post("/plan", json=request)
    assert served.status_code == 201, served.text
    in_process = client.post("/plan", json=request).json()
    strip = ("id", "created_at", "timings_ms")
    assert {k: v for k, v in served.json().items() if k not in strip} == {
        k: v for k, v in in_process.items() if k not in strip
    }


@pytest.mark.parametrize("case", BAD_REQUESTS, ids=list(BAD_REQUESTS))
def test_a_bad_request_planned_in_a_worker_is_the_same_422(pooled, client, case):
    edit, _, _ = BAD_REQUESTS[case]
    request = paper_example()
    edit(request)
    from_worker, in_process = pooled.post("/plan", json=request), client.post("/plan", json=request)
    assert from_worker.status_code == 422
    assert from_worker.json() == in_process.json()
