"""The app's lifespan: what it sets up once, before the first request, and undoes at the end."""

from __future__ import annotations

import gc

from fastapi.testclient import TestClient

from service.app import create_app
from service.schemas import paper_example
from service.settings import Settings


def test_what_exists_once_the_app_started_is_out_of_the_collectors_way_until_it_stops(
    settings: Settings,
):
    frozen_before = gc.get_freeze_count()
    with TestClient(create_app(settings)) as client:
        # The imports and the started app: full collections while it serves skip them.
        assert gc.get_freeze_count() > frozen_before
        assert client.post("/plan", json=paper_example()).status_code == 201
    assert gc.get_freeze_count() == 0  # thawed: a stopped app leaves nothing frozen
