"""What a request must show before the server spends anything on its body: an accepted key
(401 from the headers alone), a body that keeps arriving (408), and one within the size limit
(413, from a declared length without reading a byte)."""

from __future__ import annotations

import json
from typing import Any

import anyio
import pytest

from service.app import create_app
from service.schemas import paper_example
from service.settings import Settings

API_KEY = "guards-key-7c2e9a41"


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


# ----------------------------------------------------------------- the size limit


def test_a_body_over_the_limit_is_a_413_before_it_is_parsed(make_client, assert_problem):
    client = make_client(max_body_bytes=1024)
    body = json.dumps(paper_example()).encode()
    assert len(body) > 1024
    problem = assert_problem(
        client.post("/plan", content=body, headers={"content-type": "application/json"}),
        413,
        "request",
    )
    assert problem["type"] == "urn:curveplan:problem:body-too-large"
    assert "1024" in problem["detail"]
    # Not JSON at all: refused by its size alone, never parsed.
    assert_problem(client.post("/plan", content=b"x" * 5000), 413)


def test_a_chunked_body_over_the_limit_is_a_413(make_client, assert_problem):
    client = make_client(max_body_bytes=1024)
    chunks = [b'{"grid": {"rows": 4, "cols": 4}, "blocked": [', b"1, " * 600, b"2]}"]
    response = client.post(
        "/plan", content=iter(chunks), headers={"content-type": "application/json"}
    )
    assert "content-length" not in {k.lower() for k in response.request.headers}
    assert_problem(response, 413, "request")


def test_a_body_within_the_limit_is_planned(make_client):
    body = json.dumps(paper_example()).encode()
    client = make_client(max_body_bytes=len(body))
    response = client.post("/plan", content=body, headers={"content-type": "application/json"})
    assert response.status_code == 201


def test_a_declared_length_over_the_limit_is_a_413_before_a_byte_is_read(settings):
    app = create_app(Settings(**settings.model_dump() | {"max_body_bytes": 1024}))
    answer = anyio.run(_call_asgi, app, "POST", "/plan", {"Content-Length": "1025"})
    assert answer["reads"] == 0
    assert answer["status"] == 413
    assert answer["headers"]["connection"] == "close"
    assert json.loads(answer["body"])["type"] == "urn:curveplan:problem:body-too-large"
