"""Requests written to hurt: text that is no text, numbers past what numpy holds, JSON nested
past what the parser follows, sizes past any sense, bodies sent without a key; and the HTTP
methods every path must answer (HEAD, OPTIONS, a 405's ``Allow``). Each is a problem document
naming the field, never a 500, and none costs the server more than its headers when it can be
refused from them."""

from __future__ import annotations

import json
from typing import Any

import anyio
import pytest

from service.app import create_app
from service.schemas import MAX_RANDOM_WEIGHT, PlanRequest, paper_example
from service.settings import Settings

API_KEY = "hostile-key-7c2e9a41"


def post_raw(client, text: str):
    """POST ``text`` as the body: a lone surrogate escape (``\\ud800``) must reach the server as
    JSON spells it, which ``json=`` (it encodes to UTF-8 first) cannot send."""
    return client.post(
        "/plan", content=text.encode("ascii"), headers={"content-type": "application/json"}
    )


def random_grid(**random: Any) -> dict:
    return paper_example() | {
        "grid": {"rows": 3, "cols": 3},
        "weights": {"random": {"seed": 1} | random},
        "goal": None,
    }


# A lone surrogate as JSON writes it: valid JSON, but no character UTF-8 can encode.
SURROGATE = "\\ud800"

# (the body with a lone surrogate put in, the field the problem must name)
SURROGATE_BODIES = {
    "objective drawn": (
        json.dumps(random_grid(objectives=["distance", "SURROGATE"])),
        "weights.random.objectives[1]",
    ),
    "cost name": (
        json.dumps(paper_example()).replace('"time"', '"timeSURROGATE"', 1),
        "weights.edges[0].cost",
    ),
    "weighted objective name": (
        json.dumps(paper_example() | {"objective": {"weighted": {"distance": 1, "SURROGATE": 1}}}),
        "objective.weighted",
    ),
    "objective asked for": (json.dumps(paper_example() | {"objective": "SURROGATE"}), "objective"),
    "array objective": (
        json.dumps(
            paper_example()
            | {"weights": {"arrays": {"SURROGATE": {"N": [[1] * 4] * 4, "W": [[1] * 4] * 4}}}}
        ),
        "weights.arrays",
    ),
    "unknown field": (json.dumps(paper_example() | {"SURROGATE": 1}), ""),
}


@pytest.mark.parametrize("case", SURROGATE_BODIES, ids=list(SURROGATE_BODIES))
def test_a_lone_surrogate_in_any_name_is_a_422_naming_the_field(client, assert_problem, case):
    text, field = SURROGATE_BODIES[case]
    response = post_raw(client, text.replace("SURROGATE", SURROGATE))
    problem = assert_problem(response, 422)
    assert problem["type"] == "urn:curveplan:problem:invalid-request"
    assert any(error["field"].startswith(field) for error in problem["errors"]), problem
    response.content.decode("utf-8")  # the answer itself is text
    assert client.get("/plans").json()["total"] == 0


def test_the_surrogate_is_named_in_the_reason_as_an_escape(client):
    text = json.dumps(random_grid(objectives=["SURROGATE"])).replace("SURROGATE", SURROGATE)
    (error,) = post_raw(client, text).json()["errors"]
    assert error["field"] == "weights.random.objectives[0]"
    assert "'\\ud800'" in error["reason"]
    assert "lone surrogate" in error["reason"]


@pytest.mark.parametrize(
    ("random", "field"),
    [
        ({"high": 2**63}, "weights.random.high"),  # numpy's generator stops at 2**63 - 1
        ({"high": 2**64 + 1}, "weights.random.high"),
        ({"low": 2**63, "high": 2**63}, "weights.random.low"),
        ({"high": MAX_RANDOM_WEIGHT + 1}, "weights.random.high"),
        ({"low": 5, "high": 4}, "weights.random"),
        ({"seed": 2**80}, "weights.random.seed"),
    ],
)
def test_random_weights_beyond_what_the_planner_represents_are_a_422(
    client, assert_problem, random, field
):
    assert_problem(client.post("/plan", json=random_grid(**random)), 422, field)


def test_the_largest_random_weight_plans_exact_integer_costs(client):
    low = MAX_RANDOM_WEIGHT - 1
    plan = client.post("/plan", json=random_grid(low=low, high=MAX_RANDOM_WEIGHT)).json()
    costs = plan["path"]["costs"]
    # Exact, as the bound promises: four edges of weights low or low + 1, summed in float64.
    assert all(float(c).is_integer() and 4 * low <= c <= 4 * (low + 1) for c in costs.values())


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
    problem = assert_problem(post_raw(client, text), 422, "request")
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


# Sizes the request schema leaves without a bound of its own, each with what bounds it instead.
# A new list, map or text field must get a bound, or a line here saying what bounds it.
BOUNDED_ELSEWHERE = {
    "grid.up_m": "the body size; then checked against rows x cols",
    "grid.up_m[]": "the body size; then checked against cols",
    "weights.edges": "the body size (an edge is some 40 bytes)",
    "weights.arrays.*.*": "the body size; then checked against rows x cols",
    "weights.arrays.*.*[]": "the body size; then checked against cols",
    "blocked": "the body size (an id is at least 2 bytes)",
}


def _unbounded(schema: dict, defs: dict, path: str, found: list[str]) -> None:
    """The paths in ``schema`` of lists, maps and texts without a maximum size."""
    if "$ref" in schema:
        schema = defs[schema["$ref"].rsplit("/", 1)[1]]
    for branch in schema.get("anyOf", []):
        _unbounded(branch, defs, path, found)
    kind = schema.get("type")
    limit = {"array": "maxItems", "object": "maxProperties", "string": "maxLength"}.get(kind)
    # A model (no additionalProperties map) has the size its fields give it.
    is_map = isinstance(schema.get("additionalProperties"), dict)
    fixed = "enum" in schema or "const" in schema or (kind == "object" and not is_map)
    if limit and limit not in schema and not fixed:
        found.append(path)
    if kind == "array" and "items" in schema:
        _unbounded(schema["items"], defs, path + "[]", found)
    for name, field in schema.get("properties", {}).items():
        _unbounded(field, defs, f"{path}.{name}".lstrip("."), found)
    extra = schema.get("additionalProperties")
    if isinstance(extra, dict):
        _unbounded(extra, defs, path + ".*", found)
    names = schema.get("propertyNames")
    if isinstance(names, dict):
        _unbounded(names, defs, path + ".<name>", found)


def test_every_size_a_request_sets_has_a_bound():
    schema = PlanRequest.model_json_schema()
    found: list[str] = []
    _unbounded(schema, schema.get("$defs", {}), "", found)
    assert sorted(set(found)) == sorted(BOUNDED_ELSEWHERE)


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


# ----------------------------------------------------------------- the key before the body


async def _never(_: int) -> dict:
    await anyio.sleep_forever()
    raise AssertionError("unreachable")


async def _call_asgi(app, method: str, path: str, headers: dict[str, str], chunk=_never) -> dict:
    """Send ``app`` a request whose body comes as ``chunk(n)`` gives its n-th message (by
    default never); the answer, and how often the app asked for the body. An app that waited
    for a body that never comes would wait for ever: the timeout says so."""
    reads = 0
    answer: dict[str, Any] = {"body": b""}

    async def receive() -> dict:
        nonlocal reads
        reads += 1
        return await chunk(reads)

    async def send(message: dict) -> None:
        if message["type"] == "http.response.start":
            answer["status"] = message["status"]
            answer["headers"] = {k.decode(): v.decode() for k, v in message["headers"]}
        else:
            answer["body"] += message.get("body", b"")

    scope = {
        "type": "http", "asgi": {"version": "3.0"}, "http_version": "1.1", "method": method,
        "scheme": "http", "path": path, "raw_path": path.encode(), "root_path": "",
        "query_string": b"", "server": ("testserver", 80), "client": ("127.0.0.1", 5000),
        "headers": [(k.lower().encode(), v.encode()) for k, v in headers.items()],
    }  # fmt: skip
    with anyio.fail_after(10):
        await app(scope, receive, send)
    return answer | {"reads": reads}


@pytest.fixture
def locked_app(settings):
    return create_app(Settings(**settings.model_dump() | {"api_keys": [API_KEY]}))


@pytest.mark.parametrize(
    "framing",
    [{"Content-Length": str(31 * 1024 * 1024)}, {"Transfer-Encoding": "chunked"}],
    ids=["content-length", "chunked"],
)
@pytest.mark.parametrize("authorization", [None, "Bearer wrong-key"], ids=["no key", "wrong key"])
@pytest.mark.parametrize("path", ["/plan", "/plans/some-plan/upload", "/no/such/route"])
def test_a_body_without_an_accepted_key_is_refused_before_it_is_read(
    locked_app, framing, authorization, path
):
    headers = {"Content-Type": "application/json"} | framing
    if authorization is not None:
        headers["Authorization"] = authorization
    answer = anyio.run(_call_asgi, locked_app, "POST", path, headers)
    assert answer["reads"] == 0
    assert answer["status"] == 401
    assert answer["headers"]["connection"] == "close"  # the unread body cannot be read past
    problem = json.loads(answer["body"])
    assert problem["type"] == "urn:curveplan:problem:unauthorized"
    assert problem["errors"][0]["field"] == "authorization"


def test_the_early_401_is_the_routes_own(make_client, locked_app):
    """The same document and challenge as the route's key check gives (DELETE has no body, so
    the route's own check answers it)."""
    client = make_client(api_keys=[API_KEY])
    route_401 = client.delete("/plans/some-plan")
    early = anyio.run(
        _call_asgi, locked_app, "DELETE", "/plans/some-plan", {"Content-Length": "10"}
    )
    assert json.loads(early["body"]) == route_401.json()
    assert early["headers"]["www-authenticate"] == route_401.headers["www-authenticate"]


def test_with_the_key_the_body_is_read_and_a_stalled_one_is_a_408(settings):
    app = create_app(
        Settings(**settings.model_dump() | {"api_keys": [API_KEY], "body_idle_timeout_s": 0.2})
    )
    headers = {"Content-Length": "10", "Authorization": f"Bearer {API_KEY}"}
    answer = anyio.run(_call_asgi, app, "POST", "/plan", headers)
    assert answer["reads"] == 1  # the key let it in: the body was asked for, and never came
    assert answer["status"] == 408
    assert answer["headers"]["connection"] == "close"
    problem = json.loads(answer["body"])
    assert problem["type"] == "urn:curveplan:problem:body-timeout"
    assert problem["errors"][0]["field"] == "request"
    assert "0.2 s" in problem["detail"]


def test_a_body_trickling_past_the_total_timeout_is_a_408(settings):
    app = create_app(
        Settings(**settings.model_dump() | {"body_idle_timeout_s": 0.2, "body_timeout_s": 0.5})
    )

    async def trickle(_: int) -> dict:
        await anyio.sleep(0.05)  # never a pause the idle timeout sees
        return {"type": "http.request", "body": b" ", "more_body": True}

    answer = anyio.run(
        _call_asgi, app, "POST", "/plan", {"Transfer-Encoding": "chunked"}, trickle
    )
    assert answer["status"] == 408
    assert 5 <= answer["reads"] <= 11  # about 0.5 s of 0.05 s chunks
    assert "within 0.5 s" in json.loads(answer["body"])["detail"]


def test_with_the_key_a_plan_is_made(make_client):
    client = make_client(api_keys=[API_KEY])
    response = client.post(
        "/plan", json=paper_example(), headers={"Authorization": f"Bearer {API_KEY}"}
    )
    assert response.status_code == 201


def test_without_keys_configured_nothing_is_asked(client):
    assert client.post("/plan", json=paper_example()).status_code == 201
