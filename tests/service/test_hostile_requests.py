"""Requests written to hurt: JSON nested past what the parser follows, numbers longer than it
converts, more curve samples than the service draws; and the HTTP methods every path must
answer (HEAD, OPTIONS, a 405's ``Allow``). Each is a problem document naming the field, never a
500. (The request schema's own bounds, and names that are no text, are in test_schemas.py; bodies
too large, too slow or without a key in test_request_guards.py.)"""

from __future__ import annotations

import json

import pytest

from service.schemas import paper_example
from service.settings import Settings


@pytest.mark.parametrize(
    "text",
    [
        "[" * 100_000 + "]" * 100_000,
        '{"grid": ' + "[" * 100_000 + "]" * 100_000 + "}",
        json.dumps(paper_example()).replace('"start": 1', '"start": ' + "1" * 5000),
    ],
    ids=["nested 100 000 deep", "a field nested 100 000 deep", "a 5000-digit number"],
)
def test_json_the_parser_cannot_read_is_a_422_about_the_body(client, assert_problem, text):
    response = client.post(
        "/plan", content=text.encode("ascii"), headers={"content-type": "application/json"}
    )
    problem = assert_problem(response, 422, "request")
    assert problem["type"] == "urn:curveplan:problem:invalid-request"
    assert "malformed JSON" in problem["detail"]


def test_profile_samples_beyond_the_setting_are_a_422_naming_the_limit(make_client, assert_problem):
    client = make_client(max_profile_samples=300)
    request = paper_example()
    request["curve"]["profile_samples"] = 301
    problem = assert_problem(client.post("/plan", json=request), 422, "curve.profile_samples")
    assert "limit of 300" in problem["detail"]
    request["curve"]["profile_samples"] = 300
    assert len(client.post("/plan", json=request).json()["curve"]["profile"]) == 300


def test_the_profile_limit_is_read_from_the_environment(monkeypatch):
    assert Settings().limits().max_profile_samples == 10_000
    monkeypatch.setenv("CURVEPLAN_MAX_PROFILE_SAMPLES", "500")
    assert Settings().limits().max_profile_samples == 500


# ----------------------------------------------------------------- HTTP methods


@pytest.fixture
def plan_id(client) -> str:
    return client.post("/plan", json=paper_example()).json()["id"]


def concrete(path: str, plan_id: str) -> str:
    """A path of the OpenAPI document with its parameters filled in."""
    return (
        path.replace("{plan_id}", plan_id)
        .replace("mission.{fmt}", "mission.waypoints")
        .replace("{name}.{fmt}", "grid.svg")
    )


def documented_paths(client) -> dict[str, set[str]]:
    return {
        path: {method.upper() for method in operations}
        for path, operations in client.get("/openapi.json").json()["paths"].items()
    }


def test_head_answers_every_get_route_as_get_does_without_a_body(client, plan_id):
    paths = [p for p, methods in documented_paths(client).items() if "GET" in methods]
    assert "/health" in paths
    for path in [*paths, "/openapi.json", "/no/such/path"]:
        url = concrete(path, plan_id)
        got, head = client.get(url), client.head(url)
        assert (head.status_code, url) == (got.status_code, url)
        assert head.headers == got.headers, url  # Content-Length included
        assert head.content == b"", url


def test_options_and_405_list_every_method_of_the_path(client, plan_id):
    for path, methods in documented_paths(client).items():
        url = concrete(path, plan_id)
        expected = methods | {"OPTIONS"} | ({"HEAD"} if "GET" in methods else set())
        options = client.options(url)
        assert options.status_code == 204, url
        assert set(options.headers["allow"].split(", ")) == expected, url
        not_allowed = client.patch(url)
        assert not_allowed.status_code == 405, url
        assert set(not_allowed.headers["allow"].split(", ")) == expected, url
    # The path schemathesis caught: GET and DELETE are two routes of one path.
    assert client.put(f"/plans/{plan_id}").headers["allow"] == "GET, HEAD, DELETE, OPTIONS"
    assert client.options("/no/such/path").status_code == 404
