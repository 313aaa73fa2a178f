"""An app with the problem handlers answers every error it raises as a problem document, and
logs the failures that are the service's, not the client's."""

from __future__ import annotations

import logging
import sqlite3

from service.plan_workers import PlanningUnavailableError


def test_a_failing_store_is_a_503_to_retry_and_what_failed_is_logged_not_answered(
    raising_client, caplog
):
    client = raising_client(sqlite3.OperationalError("disk I/O error at /srv/plans.sqlite3"))
    with caplog.at_level(logging.ERROR):
        response = client.post("/fail")
    assert response.status_code == 503
    assert response.headers["retry-after"] == "1"
    assert response.json()["type"] == "urn:curveplan:problem:store-unavailable"
    assert "/srv" not in response.text
    assert "plan store failed on POST /fail" in caplog.text
    assert "disk I/O error" in caplog.text


def test_dead_planning_workers_are_a_503_to_retry_and_logged(raising_client, caplog):
    client = raising_client(PlanningUnavailableError("the planning workers died twice"))
    with caplog.at_level(logging.ERROR):
        response = client.post("/fail")
    assert response.status_code == 503
    assert response.headers["retry-after"] == "1"
    assert response.json()["detail"] == "the planning workers died twice"
    assert "planning failed on POST /fail" in caplog.text


def test_every_invalid_field_is_named_and_the_detail_counts_the_rest(client, assert_problem):
    response = client.post("/plan", json={"grid": {"rows": 0, "cols": 0}})
    problem = assert_problem(response, 422)
    assert [error["field"] for error in problem["errors"]] == ["grid.rows", "grid.cols", "weights"]
    assert problem["detail"] == (
        "grid.rows: Input should be greater than or equal to 1 (and 2 more)"
    )


def test_an_http_error_of_the_framework_is_about_blank_with_its_status(raising_client):
    response = raising_client(RuntimeError()).get("/no/such/route")
    assert response.status_code == 404
    assert response.json() == {
        "type": "about:blank", "title": "Not Found", "status": 404, "detail": "Not Found",
        "instance": "/no/such/route", "errors": [],
    }
