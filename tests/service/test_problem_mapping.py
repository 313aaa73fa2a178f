"""service.problems.mapping maps errors by type and attribute (``field``, ``reason``), never by
reading their message: an error whose message does not even name its field still answers with
the right field."""

from __future__ import annotations

import pytest

from mavlink.errors import (
    InvalidInput,
    InvalidLinkUrl,
    InvalidMission,
    LinkError,
    MavlinkError,
    MissionResult,
    rejection,
)
from mavlink.mission import MissionError
from mavlink.mission.files.common import MissionFileError
from mavlink.mission.geo import GeoError
from planner.errors import (
    CurveError,
    GridError,
    PlannerError,
    TooManyPathsError,
    UnreachableError,
)
from service.problems.mapping import mavlink_problem


def _reworded(error: Exception, message: str) -> Exception:
    """``error`` with its message replaced by one that names no field."""
    error.args = (message,)
    return error


# Every input error class a request can trigger, raised with a message that hides its field.
INPUT_ERRORS = [
    _reworded(PlannerError("objective", "unknown objective"), "no field here"),
    _reworded(GridError("weights.edges[3].cost.time", "must be finite"), "no field here"),
    _reworded(UnreachableError("goal", "unreachable"), "no field here"),
    _reworded(CurveError("waypoints.count", "must be >= 2"), "no field here"),
    _reworded(GeoError("origin.lat", "must be within [-90, 90] degrees"), "no field here"),
    _reworded(MissionError("mission.speed_mps", "must be > 0"), "no field here"),
    InvalidMission("items[2].seq", "is 3", message="the numbering is off"),
    MissionFileError(None, "line 4", "expected 12 columns"),
]


@pytest.mark.parametrize("error", INPUT_ERRORS, ids=lambda e: type(e).__name__)
def test_an_input_error_answers_with_its_field_not_its_message(raising_client, error):
    assert isinstance(error, ValueError)
    assert error.field
    assert error.reason
    assert error.field not in str(error) or isinstance(error, MissionFileError)
    response = raising_client(error).post("/fail")
    assert response.status_code == 422
    problem = response.json()
    assert problem["type"] == "urn:curveplan:problem:invalid-request"
    assert problem["detail"] == str(error)
    assert problem["errors"] == [{"field": error.field, "in": "body", "reason": error.reason}]


def test_too_many_paths_answers_by_type(raising_client):
    error = _reworded(TooManyPathsError("method", "too many", count=9, limit=1), "hidden")
    problem = raising_client(error).post("/fail").json()
    assert problem["type"] == "urn:curveplan:problem:too-many-paths"
    assert problem["errors"] == [{"field": "method", "in": "body", "reason": "too many"}]


def test_an_input_error_about_no_one_field_is_about_the_request():
    error = MissionFileError("upload.plan", "", "not a mission file")
    problem = mavlink_problem(error).document("/plan")
    assert problem["errors"] == [
        {"field": "request", "in": "body", "reason": "not a mission file"}
    ]


def test_a_malformed_link_url_names_the_request_field_that_gave_it():
    error = InvalidLinkUrl("tcp:h:x", "port must be an integer, got 'x'")
    problem = mavlink_problem(error, target_field="target").document("/plans/p/upload")
    assert problem["status"] == 422
    assert problem["errors"] == [{"field": "target", "in": "body", "reason": str(error)}]


@pytest.mark.parametrize(
    ("error", "status", "kind"),
    [
        (LinkError("cannot open tcp:h:1"), 502, "link-error"),
        (rejection(MissionResult.NO_SPACE, "no space"), 502, "mission-rejected"),
        (MavlinkError("something new"), 502, "autopilot-error"),
        (InvalidInput("x", "bad"), 422, "invalid-request"),
    ],
)
def test_mavlink_errors_answer_by_branch(raising_client, error, status, kind):
    response = raising_client(error).post("/fail")
    assert response.status_code == status
    problem = response.json()
    assert problem["type"] == f"urn:curveplan:problem:{kind}"
    assert problem["detail"] == str(error)
    if status != 422:
        assert "errors" not in problem or not problem["errors"]
