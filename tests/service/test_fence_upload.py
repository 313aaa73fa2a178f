"""Uploads of a plan's mission, fence and rally points: each type downloaded back from the
vehicle with curveplan's client; a type the vehicle refuses named in the answer, with the types
before it kept, its own previous contents kept, and the types after it not sent. The same from
``curveplan upload`` of a ``.plan``."""

from __future__ import annotations

import json
import math

import pytest

from mavlink.gcs.client import MissionClient
from mavlink.mission import Mission, diff_items, mission_from_dict
from mavlink.mission.fence import as_vehicles_keep, build_fence, build_rally
from mavlink.mission.files import read_plan_file
from mavlink.mission.items import MissionType
from mavlink.mock.autopilot import MockAutopilot
from service.cli import main
from service.schemas import paper_example

from .zoned_requests import with_flavour, zoned_body

TYPES = {"mission": MissionType.MISSION, "fence": MissionType.FENCE, "rally": MissionType.RALLY}
#: Far from the plan's origin: a PX4 vehicle there refuses the plan's inclusion fence.
FAR_HOME = (47.5, 8.7, 500.0)


def kept(items) -> list:
    return [as_vehicles_keep(item) for item in items]


def planned(client, body: dict) -> tuple[str, dict[str, Mission | None]]:
    response = client.post("/plan", json=body)
    assert response.status_code == 201, response.text
    plan = response.json()
    return plan["id"], {
        kind: None if plan[kind] is None else mission_from_dict(plan[kind]) for kind in TYPES
    }


def downloaded(url: str) -> dict[str, list]:
    """Every type the vehicle at ``url`` holds, read over MAVLink as a ground station does."""
    with MissionClient.connect(url) as client:
        return {kind: client.download(mission_type) for kind, mission_type in TYPES.items()}


def assert_holds(held: dict[str, list], missions: dict[str, Mission]) -> None:
    """The vehicle holds each of ``missions`` (by what vehicles keep of fences and rally
    points; ``current`` is the vehicle's own)."""
    for kind, mission in missions.items():
        assert diff_items(kept(mission.items), kept(held[kind]), ignore={"current"}) == [], kind


def test_an_upload_puts_the_mission_fence_and_rally_on_the_vehicle(embedded):
    plan_id, missions = planned(embedded, zoned_body())
    response = embedded.post(f"/plans/{plan_id}/upload", json={"target": "embedded"})
    assert response.status_code == 200, response.text
    answer = response.json()
    # The answer before fences, unchanged: the flight plan's report at the top.
    assert answer["mission_type"] == 0
    assert answer["items"] == len(missions["mission"].items)
    reports = answer["reports"]
    assert reports["mission"] == {key: answer[key] for key in reports["mission"]}
    for kind, mission_type in TYPES.items():
        assert reports[kind]["mission_type"] == int(mission_type)
        assert reports[kind]["items"] == len(missions[kind].items)
        assert reports[kind]["verified"] is True
    assert_holds(downloaded(embedded.app.state.autopilot.gcs_url), missions)
    status = embedded.get(f"/plans/{plan_id}/upload").json()
    assert status["types"] == ["mission", "fence", "rally"]
    assert status["reports"] == reports
    assert status["report"] == answer
    assert status["failed"] is None
    assert status["done"] == status["total"] == sum(len(m.items) for m in missions.values())


def test_a_plan_without_a_fence_leaves_the_vehicles_fence_and_rally_points_alone(embedded):
    autopilot = embedded.app.state.autopilot
    old = zoned_body()
    old_fence = build_fence(return_point=old["fence"]["return_point"]).items
    old_rally = build_rally(old["rally"]).items
    autopilot.set_mission(MissionType.FENCE, list(old_fence))
    autopilot.set_mission(MissionType.RALLY, list(old_rally))
    plan_id, missions = planned(embedded, paper_example())
    answer = embedded.post(f"/plans/{plan_id}/upload", json={}).json()
    assert answer["reports"]["fence"] is None
    assert answer["reports"]["rally"] is None
    held = downloaded(autopilot.gcs_url)
    assert_holds(held, {"mission": missions["mission"]})
    assert kept(held["fence"]) == kept(old_fence)
    assert held["rally"] == list(old_rally)
    assert embedded.get(f"/plans/{plan_id}/upload").json()["types"] == ["mission"]


def test_post_plan_with_an_upload_sends_the_fence_and_rally_too(embedded):
    body = zoned_body() | {"upload": {"target": "embedded"}}
    response = embedded.post("/plan", json=body)
    assert response.status_code == 201, response.text
    upload = response.json()["upload"]
    assert upload["state"] == "succeeded"
    assert {kind: report["items"] for kind, report in upload["reports"].items()} == {
        kind: len(response.json()[kind]["items"]) for kind in TYPES
    }


#: What a PX4 vehicle holds from an earlier plan.
OLD_FENCE = build_fence(return_point=(47.39, 8.54, 20.0), flavour="px4")
OLD_RALLY = build_rally([(47.39, 8.54, 25.0)], flavour="px4")


def vehicle_with_old_fence(flavour: str, **options) -> MockAutopilot:
    """A started mock autopilot holding a fence and rally points of an earlier plan."""
    mock = MockAutopilot("udpin:127.0.0.1:0", flavour=flavour, **options).start()
    mock.set_mission(MissionType.FENCE, list(OLD_FENCE.items))
    mock.set_mission(MissionType.RALLY, list(OLD_RALLY.items))
    return mock


def circle_polygon(count: int) -> list[list[float]]:
    """A ``count``-sided polygon of radius 2 m around node 7 (off the optimum), in metres."""
    turns = [2 * math.pi * k / count for k in range(count)]
    return [[-20 + 2 * math.cos(turn), 10 + 2 * math.sin(turn)] for turn in turns]


REFUSALS = {
    # PX4 (since 1.15) takes no fence whose inclusion zones leave its home out.
    "inclusion fence without home": ({"home": FAR_HOME}, zoned_body(), "MAV_MISSION_ERROR"),
    # PX4's dataman holds 64 fence items.
    "more than 64 fence items": (
        {}, zoned_body(zones=[{"kind": "exclusion", "polygon_m": circle_polygon(70)}]),
        "MAV_MISSION_NO_SPACE",
    ),
}


@pytest.mark.parametrize("case", REFUSALS, ids=list(REFUSALS))
def test_a_fence_the_vehicle_refuses_is_named_and_the_vehicle_keeps_its_old_one(
    allowing, assert_problem, case
):
    options, body, result = REFUSALS[case]
    mock = vehicle_with_old_fence("px4", **options)
    try:
        client = allowing(mock.gcs_url)
        plan_id, missions = planned(client, with_flavour(body, "px4"))
        response = client.post(f"/plans/{plan_id}/upload", json={"target": mock.gcs_url})
        problem = assert_problem(response, 502)
        assert problem["type"] == "urn:curveplan:problem:mission-rejected"
        detail = problem["detail"]
        assert detail.startswith("fence: "), detail
        assert result in detail
        assert f"uploaded before it: mission ({len(missions['mission'].items)} items)" in detail
        assert detail.endswith("not uploaded: rally"), detail
        held = downloaded(mock.gcs_url)
    finally:
        mock.stop()
    assert_holds(held, {"mission": missions["mission"]})  # the mission sent first stays
    assert held["fence"] == list(OLD_FENCE.items)  # the refused fence replaced nothing
    assert held["rally"] == list(OLD_RALLY.items)  # and the rally points were not sent
    status = client.get(f"/plans/{plan_id}/upload").json()
    assert (status["state"], status["failed"]) == ("failed", "fence")
    assert status["reports"]["mission"]["verified"] is True
    assert status["reports"]["fence"] is None
    assert status["problem"]["detail"] == detail


def test_a_refused_mission_ends_the_upload_before_its_fence(allowing, assert_problem):
    with MockAutopilot("udpin:127.0.0.1:0", capacity=5) as small:
        client = allowing(small.gcs_url)
        plan_id, _ = planned(client, zoned_body())
        problem = assert_problem(
            client.post(f"/plans/{plan_id}/upload", json={"target": small.gcs_url}), 502
        )
        assert problem["detail"].startswith("mission: ")
        assert problem["detail"].endswith("not uploaded: fence, rally")
        assert small.mission(MissionType.FENCE) == []
        assert client.get(f"/plans/{plan_id}/upload").json()["failed"] == "mission"


@pytest.fixture(scope="module")
def plan_files(tmp_path_factory):
    """``curveplan plan --out`` of the zoned request, for each flavour: its ``.plan`` files."""
    out = tmp_path_factory.mktemp("zoned")
    files = {}
    for flavour in ("ardupilot", "px4"):
        request = out / f"{flavour}.json"
        request.write_text(json.dumps(with_flavour(zoned_body(), flavour)))
        assert main(["plan", str(request), "--out", str(out / flavour)]) == 0
        files[flavour] = out / flavour / "mission.plan"
    return files


@pytest.mark.parametrize("flavour", ["ardupilot", "px4"])
def test_curveplan_upload_of_a_plan_file_sends_all_three_types(plan_files, capsys, flavour):
    path = plan_files[flavour]
    with MockAutopilot("udpin:127.0.0.1:0", flavour=flavour) as mock:
        status = main(["upload", str(path), "--target", mock.gcs_url, "--verify"])
        held = downloaded(mock.gcs_url)
    out, err = capsys.readouterr()
    assert status == 0, err
    read = read_plan_file(path)
    assert_holds(held, {"mission": read.mission, "fence": read.fence, "rally": read.rally})
    reports = json.loads(out)["reports"]
    assert [reports[kind]["verified"] for kind in TYPES] == [True, True, True]


def test_curveplan_upload_says_which_type_the_vehicle_refused(plan_files, capsys):
    mock = vehicle_with_old_fence("px4", home=FAR_HOME)
    try:
        status = main(["upload", str(plan_files["px4"]), "--target", mock.gcs_url])
        held = {kind: mock.mission(t) for kind, t in TYPES.items()}
    finally:
        mock.stop()
    out, err = capsys.readouterr()
    assert status == 1
    assert out == ""
    (line,) = err.splitlines()
    assert line.startswith("curveplan upload: fence: "), line
    assert "MAV_MISSION_ERROR" in line, line
    assert line.endswith("not uploaded: rally"), line
    assert held["mission"] == list(read_plan_file(plan_files["px4"]).mission.items)
    assert (held["fence"], held["rally"]) == (list(OLD_FENCE.items), list(OLD_RALLY.items))


def test_an_inclusion_zone_around_home_is_taken_by_px4(allowing):
    # The refusal above is the vehicle's home, not the fence: at the plan's origin it is taken.
    mock = vehicle_with_old_fence("px4")
    try:
        client = allowing(mock.gcs_url)
        plan_id, missions = planned(client, with_flavour(zoned_body(), "px4"))
        response = client.post(f"/plans/{plan_id}/upload", json={"target": mock.gcs_url})
        assert response.status_code == 200, response.text
        assert_holds(downloaded(mock.gcs_url), missions)
    finally:
        mock.stop()
