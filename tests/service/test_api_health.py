"""``GET /health``: the version, the store and the embedded autopilot, each as it really is."""

from __future__ import annotations

from importlib.metadata import version

import pytest

from mavlink.gcs.client import MissionClient
from service.schemas import paper_example
from service.settings import Settings


def test_health_reports_the_version_and_the_stores_plan_count(client):
    first = client.get("/health")
    assert first.status_code == 200
    assert first.json() == {
        "status": "ok",
        "version": version("curveplan"),
        "store": {"ok": True, "plans": 0},
        "autopilot": {"embedded": False, "address": None, "state": "off"},
    }
    client.post("/plan", json=paper_example())
    assert client.get("/health").json()["store"] == {"ok": True, "plans": 1}


def test_health_is_503_degraded_when_the_store_fails(client):
    client.app.state.store.close()
    response = client.get("/health")
    assert response.status_code == 503
    assert response.json()["status"] == "degraded"
    assert response.json()["store"] == {"ok": False, "plans": None}


def test_the_embedded_autopilot_runs_while_the_app_runs_and_answers_mavlink(make_client):
    client = make_client(autopilot_embedded=True, autopilot_address="udpin:127.0.0.1:0")
    autopilot = client.get("/health").json()["autopilot"]
    assert autopilot["embedded"] is True
    assert autopilot["state"] == "running"
    kind, host, port = autopilot["address"].split(":")
    assert (kind, host) == ("udpin", "127.0.0.1")
    assert int(port) > 0  # the port the OS chose, not the 0 asked for
    # It is a real vehicle on that port: a ground station hears its heartbeat.
    with MissionClient.connect(f"udpout:127.0.0.1:{port}") as station:
        info = station.wait_vehicle(timeout=5.0)
    assert (info.system, info.component) == (1, 1)


def test_health_is_503_when_the_embedded_autopilot_has_stopped(make_client):
    client = make_client(autopilot_embedded=True, autopilot_address="udpin:127.0.0.1:0")
    client.app.state.autopilot.stop()
    response = client.get("/health")
    assert response.status_code == 503
    assert response.json()["status"] == "degraded"
    assert response.json()["autopilot"]["state"] == "stopped"


def test_the_embedded_autopilot_stops_with_the_app(make_client):
    client = make_client(autopilot_embedded=True, autopilot_address="udpin:127.0.0.1:0")
    autopilot = client.app.state.autopilot
    assert autopilot.wait(0) is True
    client.__exit__(None, None, None)
    assert autopilot.wait(0) is False


def test_a_malformed_autopilot_address_is_refused_when_the_settings_are_read(monkeypatch):
    monkeypatch.setenv("CURVEPLAN_AUTOPILOT_ADDRESS", "udpin:127.0.0.1")
    with pytest.raises(ValueError, match="autopilot_address"):
        Settings()
