"""``/plan`` and ``/plans``: plan, list, read, delete; and every bad input answered as a problem."""

from __future__ import annotations

import json

import pytest

from service.cli import main as cli_main
from service.pipeline import Limits, make_plan
from service.plan_workers import PlanWorkers
from service.schemas import PlanRequest, paper_example

# Plan documents compare exactly (==) in this file, floats and all, because each comparison is
# of a plan with itself: stored and read back (the store must be lossless), or planned twice from
# the same request by the same pipeline in this process (determinism). Known answers are sums of
# the paper's integer weights, exact in floating point in any order.


def without_timings(document: dict) -> dict:
    return {k: v for k, v in document.items() if k not in ("id", "created_at", "timings_ms")}


def test_post_plan_answers_201_with_the_stored_plans_location(client):
    response = client.post("/plan", json=paper_example())
    assert response.status_code == 201, response.text
    plan = response.json()
    assert response.headers["location"] == f"/plans/{plan['id']}"
    assert client.get(response.headers["location"]).json() == plan  # stored and read back


def test_post_plan_answers_the_document_curveplan_plan_prints(client, tmp_path, capsys):
    request_file = tmp_path / "request.json"
    request_file.write_text(json.dumps(paper_example() | {"objective": "time"}))
    assert cli_main(["plan", str(request_file)]) == 0
    printed = json.loads(capsys.readouterr().out)

    served = client.post("/plan", json=paper_example() | {"objective": "time"}).json()
    assert without_timings(served) == without_timings(printed)  # one pipeline: determinism
    assert list(served)[:2] == ["id", "created_at"]
    assert set(served["timings_ms"]) == set(printed["timings_ms"])


def test_post_plan_finds_the_papers_combined_ties(client):
    plan = client.post("/plan", json=paper_example()).json()
    assert sorted(tuple(p["nodes"]) for p in plan["ties"]) == [
        (1, 2, 6, 10, 11, 15, 16),
        (1, 5, 6, 10, 11, 15, 16),
    ]
    assert plan["tie_count"] == 2


def test_the_stored_request_reads_back_with_every_default_filled_in(client):
    plan = client.post("/plan", json=paper_example()).json()
    response = client.get(f"/plans/{plan['id']}/request")
    assert response.status_code == 200
    stored = response.json()
    assert PlanRequest.model_validate(stored) == PlanRequest.model_validate(paper_example())
    assert stored["tie_cap"] == 16  # a default the example leaves out
    # ... and planning it again gives the same plan.
    again = client.post("/plan", json=stored).json()
    assert without_timings(again) == without_timings(plan)  # determinism


def test_plans_are_listed_newest_first_page_by_page(client):
    ids = [client.post("/plan", json=paper_example()).json()["id"] for _ in range(5)]
    seen, cursor = [], None
    while True:
        params = {"limit": 2} | ({"cursor": cursor} if cursor else {})
        page = client.get("/plans", params=params).json()
        assert page["total"] == 5
        assert len(page["items"]) <= 2
        seen += [item["id"] for item in page["items"]]
        cursor = page["next_cursor"]
        if cursor is None:
            break
    assert seen == ids[::-1]


def test_a_listing_summarises_each_plan(client):
    plan = client.post("/plan", json=paper_example() | {"objective": "distance"}).json()
    (item,) = client.get("/plans").json()["items"]
    assert item == {
        "id": plan["id"],
        "created_at": plan["created_at"],
        "grid": {"rows": 4, "cols": 4},
        "objective": plan["objective"],
        "method": plan["method"],
        "costs": plan["path"]["costs"],
        "path_nodes": 7,
        "tie_count": plan["tie_count"],
    }
    assert plan["path"]["costs"]["distance"] == 20  # the paper's Figure 3: integer weights


def test_an_empty_store_lists_nothing(client):
    assert client.get("/plans").json() == {"items": [], "next_cursor": None, "total": 0}


@pytest.mark.parametrize(
    ("params", "field"),
    [
        ({"limit": 0}, "limit"),
        ({"limit": 101}, "limit"),
        ({"limit": "ten"}, "limit"),
        ({"cursor": "-3"}, "cursor"),
        ({"cursor": "9" * 19}, "cursor"),
    ],
)
def test_a_bad_listing_parameter_is_a_422_naming_it(client, params, field, assert_problem):
    assert_problem(client.get("/plans", params=params), 422, field, where="query")


def test_delete_removes_the_plan_and_then_it_is_not_found(client, assert_problem):
    plan = client.post("/plan", json=paper_example()).json()
    response = client.delete(f"/plans/{plan['id']}")
    assert response.status_code == 204
    assert response.content == b""
    assert_problem(client.get(f"/plans/{plan['id']}"), 404, "plan_id", where="path")
    assert_problem(client.get(f"/plans/{plan['id']}/request"), 404, "plan_id", where="path")
    assert_problem(client.delete(f"/plans/{plan['id']}"), 404, "plan_id", where="path")
    assert client.get("/plans").json()["total"] == 0


def test_an_unknown_plan_is_a_404_problem(client, assert_problem):
    problem = assert_problem(client.get("/plans/no-such-plan"), 404, "plan_id", where="path")
    assert problem["type"] == "urn:curveplan:problem:plan-not-found"
    assert "no-such-plan" in problem["detail"]
    assert problem["instance"] == "/plans/no-such-plan"


def test_an_overlong_plan_id_is_a_422_naming_it(client, assert_problem):
    assert_problem(client.get("/plans/" + "x" * 65), 422, "plan_id", where="path")


def _set_edge(index: int, **fields):
    def edit(request):
        request["weights"]["edges"][index].update(fields)

    return edit


# (edit of the paper's request, the field the problem must name, the problem type)
BAD_REQUESTS = {
    "unknown node": (_set_edge(0, to=17), "weights.edges[0].to", "invalid-request"),
    "negative weight": (
        _set_edge(2, cost={"distance": -1, "time": 5}),
        "weights.edges[2].cost.distance",
        "invalid-request",
    ),
    "string weight": (
        _set_edge(2, cost={"distance": "far", "time": 5}),
        "weights.edges[2].cost.distance",
        "invalid-request",
    ),
    "missing objective": (_set_edge(4, cost={"distance": 5}), "weights.edges[4].cost", None),
    "unknown start": (lambda r: r.update(start=99), "start", "invalid-request"),
    "unreachable goal": (lambda r: r.update(blocked=[12, 15]), "goal", "invalid-request"),
    "unknown objective": (lambda r: r.update(objective="fuel"), "objective", "invalid-request"),
    "misspelt field": (lambda r: r.update(objectve="time"), "objectve", "invalid-request"),
    "zero rows": (lambda r: r["grid"].update(rows=0), "grid.rows", "invalid-request"),
    "two weight forms": (
        lambda r: r["weights"].update(random={"seed": 1}),
        "weights",
        "invalid-request",
    ),
    "unknown method": (lambda r: r.update(method="guess"), "method", "invalid-request"),
    "sums beyond the largest float": (
        lambda r: [edge.update(cost={"distance": 1e308, "time": 1e308})
                   for edge in r["weights"]["edges"]],
        "weights",
        "invalid-request",
    ),
    # Beyond float32, where the mission's geodesy overflowed.
    "origin aloft": (lambda r: r["origin"].update(alt_m=1e39), "origin.alt_m", "invalid-request"),
    # Squared distances overflowed and left infinities in the document.
    "height beyond overflow": (
        lambda r: r["grid"].update(up_m=[[1e300] * 4] * 4), "grid.up_m[0][0]", "invalid-request"
    ),
    "permutations over the limit": (
        lambda r: r.update(
            grid={"rows": 16, "cols": 16},
            weights={"random": {"seed": 1}},
            method="permutation",
            goal=None,  # the far corner, node 256
        ),
        "method",
        "too-many-paths",
    ),
}


@pytest.mark.parametrize("case", BAD_REQUESTS, ids=list(BAD_REQUESTS))
def test_a_bad_request_is_a_422_problem_naming_the_field_and_nothing_is_stored(
    client, case, assert_problem
):
    edit, field, kind = BAD_REQUESTS[case]
    request = paper_example()
    edit(request)
    problem = assert_problem(client.post("/plan", json=request), 422)
    fields = [error["field"] for error in problem["errors"]]
    assert any(f == field or f.startswith(field + ".") for f in fields), problem
    assert problem["detail"].startswith(problem["errors"][0]["field"])
    if kind is not None:
        assert problem["type"] == f"urn:curveplan:problem:{kind}"
    assert client.get("/plans").json()["total"] == 0


def test_too_many_permutation_paths_names_the_count_and_suggests_dp(client):
    request = paper_example() | {
        "grid": {"rows": 16, "cols": 16},
        "weights": {"random": {"seed": 1}},
        "method": "permutation",
        "goal": None,
    }
    problem = client.post("/plan", json=request).json()
    assert "155117520" in problem["detail"]  # C(30, 15) paths on 16 x 16
    assert "dp" in problem["errors"][0]["reason"]


def test_the_permutation_limit_comes_from_the_settings(make_client, assert_problem):
    client = make_client(max_permutation_paths=19)  # the paper's 4x4 grid has C(6, 3) = 20
    problem = assert_problem(
        client.post("/plan", json=paper_example() | {"method": "permutation"}), 422, "method"
    )
    assert "19" in problem["detail"]
    assert client.post("/plan", json=paper_example() | {"method": "dp"}).status_code == 201


def test_a_grid_over_the_node_limit_is_a_422_naming_the_grid(make_client, assert_problem):
    client = make_client(max_grid_nodes=100)
    random = {"random": {"seed": 2}}
    request = paper_example() | {"grid": {"rows": 20, "cols": 20}, "weights": random, "goal": None}
    problem = assert_problem(client.post("/plan", json=request), 422, "grid")
    assert "400 nodes" in problem["detail"]
    assert "limit of 100" in problem["detail"]
    small = paper_example() | {"grid": {"rows": 10, "cols": 10}, "weights": random, "goal": None}
    assert client.post("/plan", json=small).status_code == 201


def test_malformed_json_is_a_422_about_the_request(client, assert_problem):
    response = client.post(
        "/plan", content=b'{"grid": {"rows": 4,', headers={"content-type": "application/json"}
    )
    problem = assert_problem(response, 422, "request")
    assert "malformed JSON" in problem["detail"]


def test_a_body_that_is_not_utf8_is_a_422_about_the_request(client, assert_problem):
    response = client.post(
        "/plan", content=b'{"grid": "\xff\xfe"}', headers={"content-type": "application/json"}
    )
    problem = assert_problem(response, 422, "request")
    assert "not UTF-8" in problem["detail"]


def test_a_missing_body_is_a_422_asking_for_one(client, assert_problem):
    problem = assert_problem(client.post("/plan"), 422, "request")
    assert "JSON body is required" in problem["detail"]


def test_a_body_that_is_not_an_object_is_a_422(client, assert_problem):
    assert_problem(client.post("/plan", json=[1, 2, 3]), 422, "request")


def test_an_unknown_route_and_a_wrong_method_are_problems(client, assert_problem):
    assert_problem(client.get("/no/such/thing"), 404)
    response = client.put("/plans")
    assert_problem(response, 405)
    assert response.headers["allow"] == "GET, HEAD, OPTIONS"  # HEAD and OPTIONS: every path


def test_plans_survive_a_restart_of_the_app(make_client):
    first = make_client()
    plan = first.post("/plan", json=paper_example()).json()
    first.__exit__(None, None, None)  # the app shuts down: the store closes

    second = make_client()
    assert second.get(f"/plans/{plan['id']}").json() == plan
    assert [item["id"] for item in second.get("/plans").json()["items"]] == [plan["id"]]
    request = second.get(f"/plans/{plan['id']}/request").json()
    assert PlanRequest.model_validate(request) == PlanRequest.model_validate(paper_example())


def test_a_bug_is_a_500_problem_that_tells_nothing_of_the_internals(make_client, assert_problem):
    def broken(request, limits):
        raise RuntimeError("internal secret: /srv/curveplan/private.py line 42")

    client = make_client()
    client.app.state.plan_workers = PlanWorkers(0, Limits(), plan=broken)
    client_without_raise = type(client)(client.app, raise_server_exceptions=False)
    response = client_without_raise.post("/plan", json=paper_example())
    problem = assert_problem(response, 500)
    assert "secret" not in response.text
    assert problem["type"] == "urn:curveplan:problem:internal-error"


def test_the_plan_document_matches_the_pipelines_for_the_same_request(client):
    request = paper_example() | {"objective": "combined", "method": "dp"}
    plan = client.post("/plan", json=request).json()
    expected = make_plan(PlanRequest.model_validate(request))
    assert without_timings(plan) == without_timings(expected)  # one pipeline: determinism


def test_a_browser_gets_the_plan_list_as_html_and_other_clients_json(client):
    plan = client.post("/plan", json=paper_example()).json()
    page = client.get("/plans", headers={"Accept": "text/html,application/xhtml+xml,*/*;q=0.8"})
    assert page.status_code == 200
    assert page.headers["content-type"].startswith("text/html")
    assert page.headers["vary"] == "Accept"
    assert f"plans/{plan['id']}/view" in page.text
    listing = client.get("/plans", headers={"Accept": "application/json"})
    assert listing.json()["total"] == 1
    assert listing.headers["vary"] == "Accept"


def test_a_degenerate_curve_is_a_422_not_a_server_error(client, assert_problem):
    request = paper_example()
    request["grid"]["cell_size_m"] = 5e-324  # the smallest float: a curve of no length
    problem = assert_problem(client.post("/plan", json=request), 422)
    assert problem["type"] == "urn:curveplan:problem:invalid-request"
    assert problem["errors"][0]["field"] == "grid.cell_size_m"


def test_the_waypoint_limit_comes_from_the_settings(make_client, assert_problem):
    client = make_client(max_waypoints=5)  # the paper's curve at 2 m spacing needs 24
    problem = assert_problem(client.post("/plan", json=paper_example()), 422)
    assert problem["errors"][0]["field"].startswith("waypoints")
    assert "5" in problem["detail"]
    few = paper_example() | {"waypoints": {"count": 5}}
    assert client.post("/plan", json=few).status_code == 201
