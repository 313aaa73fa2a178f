"""API keys: off by default; when configured, creating and deleting need one, reading does not,
and no key ever shows in an answer or a log line."""

from __future__ import annotations

import json
import logging
import os
import re
import subprocess
import sys

import httpx
import pytest

from service import security
from service.schemas import paper_example
from service.settings import Settings

API_KEY = "test-key-3f9c1d7e0b2a4c6e"
OTHER_KEY = "second-key-8a1b2c3d4e5f6071"


def bearer(key: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {key}"}


def test_without_configured_keys_nothing_asks_for_one(client):
    created = client.post("/plan", json=paper_example())
    assert created.status_code == 201
    assert client.delete(f"/plans/{created.json()['id']}").status_code == 204


@pytest.fixture
def locked(make_client):
    return make_client(api_keys=[API_KEY, OTHER_KEY])


def test_creating_without_a_key_is_a_401_with_a_bearer_challenge(locked, assert_problem):
    response = locked.post("/plan", json=paper_example())
    problem = assert_problem(response, 401, "authorization", where="header")
    assert response.headers["www-authenticate"] == "Bearer"
    assert problem["type"] == "urn:curveplan:problem:unauthorized"
    assert locked.get("/plans").json()["total"] == 0


@pytest.mark.parametrize(
    "header",
    [
        f"Bearer {API_KEY[:-1]}",  # all but the last character
        f"Bearer {API_KEY}x",  # one too many
        f"Bearer {API_KEY.upper()}",
        f"Basic {API_KEY}",  # the right secret in the wrong scheme
        "Bearer",
        API_KEY,
    ],
)
def test_a_wrong_or_malformed_key_is_a_401(locked, assert_problem, header):
    response = locked.post("/plan", json=paper_example(), headers={"Authorization": header})
    assert_problem(response, 401, "authorization", where="header")
    assert response.headers["www-authenticate"].startswith("Bearer")
    assert locked.get("/plans").json()["total"] == 0


def test_a_wrong_key_is_told_apart_from_a_missing_one(locked):
    response = locked.post("/plan", json=paper_example(), headers=bearer("guess"))
    assert response.headers["www-authenticate"] == 'Bearer error="invalid_token"'


@pytest.mark.parametrize("key", [API_KEY, OTHER_KEY])
def test_any_configured_key_creates_and_deletes(locked, key):
    created = locked.post("/plan", json=paper_example(), headers=bearer(key))
    assert created.status_code == 201
    plan_id = created.json()["id"]
    assert locked.delete(f"/plans/{plan_id}").status_code == 401
    assert locked.get(f"/plans/{plan_id}").status_code == 200  # still there
    assert locked.delete(f"/plans/{plan_id}", headers=bearer(key)).status_code == 204


def test_reading_needs_no_key(locked):
    plan = locked.post("/plan", json=paper_example(), headers=bearer(API_KEY)).json()
    for path in ("/plans", f"/plans/{plan['id']}", f"/plans/{plan['id']}/request", "/health"):
        assert locked.get(path).status_code == 200, path


def test_keys_from_the_environment_are_comma_separated(monkeypatch):
    monkeypatch.setenv("CURVEPLAN_API_KEYS", f" {API_KEY}, {OTHER_KEY} ")
    keys = [key.get_secret_value() for key in Settings().api_keys]
    assert keys == [API_KEY, OTHER_KEY]


def test_a_key_that_no_header_could_carry_is_refused_without_showing_it(monkeypatch):
    monkeypatch.setenv("CURVEPLAN_API_KEYS", "good-key,bad key with spaces")
    with pytest.raises(ValueError, match="api key #2") as caught:
        Settings()
    assert "bad key" not in str(caught.value)


def test_every_configured_key_is_compared_in_constant_time(monkeypatch):
    calls = []

    def recording_compare(a, b):
        calls.append((a, b))
        return a == b

    monkeypatch.setattr(security.hmac, "compare_digest", recording_compare)
    assert security.key_is_accepted("k1", ["k1", "k2", "k3"]) is True
    assert len(calls) == 3  # no early exit on the first match
    assert security.key_is_accepted("k4", ["k1", "k2", "k3"]) is False


def test_no_key_shows_in_answers_or_log_lines(make_client, caplog):
    caplog.set_level(logging.DEBUG)
    client = make_client(api_keys=[API_KEY], signing_key="signing-secret-77")
    answers = [
        client.post("/plan", json=paper_example(), headers=bearer(API_KEY)),
        client.post("/plan", json=paper_example(), headers=bearer(API_KEY[:-2] + "zz")),
        client.post("/plan", json={"grid": 1}, headers=bearer(API_KEY)),
        client.delete("/plans/unknown", headers=bearer(API_KEY)),
        client.get("/health"),
        client.get("/openapi.json"),
    ]
    seen = caplog.text + repr(client.app.state.settings)
    seen += "".join(answer.text + json.dumps(dict(answer.headers)) for answer in answers)
    for secret in (API_KEY, API_KEY[:-2], "signing-secret-77"):
        assert secret not in seen


def test_a_served_api_logs_no_key(tmp_path):
    """A real server (uvicorn's access log at its most verbose) never prints the key."""
    env = os.environ | {
        "CURVEPLAN_API_KEYS": API_KEY,
        "CURVEPLAN_DATABASE": str(tmp_path / "plans.sqlite3"),
        "CURVEPLAN_AUTOPILOT_EMBEDDED": "false",
    }
    code = "from service.app import serve; serve(port=0, log_level='trace')"
    server = subprocess.Popen(
        [sys.executable, "-c", code],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,  # uvicorn's access log goes to stdout, the rest to stderr
        text=True,
    )
    try:
        port = None
        for line in server.stdout:
            found = re.search(r"http://127\.0\.0\.1:(\d+)", line)
            if found:
                port = int(found[1])
                break
        assert port is not None, "the server did not start"
        with httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=30) as http:
            assert http.post("/plan", json=paper_example(), headers=bearer(API_KEY)).is_success
            wrong = http.post("/plan", json=paper_example(), headers=bearer("x" + API_KEY))
            assert wrong.status_code == 401
            assert http.post("/plan", json={}, headers=bearer(API_KEY)).status_code == 422
    finally:
        server.terminate()
        log = server.communicate(timeout=30)[0]
    assert "POST /plan" in log  # the access log did record the requests
    assert API_KEY not in log
