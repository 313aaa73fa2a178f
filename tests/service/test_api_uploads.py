"""A stored plan's mission: its files, uploads to autopilots (the embedded mock and others), and
what the embedded autopilot holds afterwards, read back over MAVLink."""

from __future__ import annotations

import socket
import threading
import time

import pytest

from mavlink.mission import Mission, diff_items, item_from_dict, mission_from_dict
from mavlink.mission.files import loads_plan, loads_waypoints
from mavlink.mock.autopilot import MockAutopilot
from mavlink.protocol.faults import Faults
from service.schemas import paper_example

# Missions compare exactly here (==, diff_items): a MissionItem holds lat/lon as the wire's int32
# and params and z as the float32 it carries, and the wire, the JSON documents and the mission
# files must all give them back bit for bit.


def planned(client, headers=None, **changes) -> tuple[str, Mission]:
    """POST /plan of the paper's request (with top-level ``changes``): the id and the mission."""
    response = client.post("/plan", json=paper_example() | changes, headers=headers)
    assert response.status_code == 201, response.text
    plan = response.json()
    return plan["id"], mission_from_dict(plan["mission"])


def held_items(answer: dict):
    return [item_from_dict(item) for item in answer["items"]]


@pytest.fixture
def slow_autopilot():
    """A mock autopilot whose every answer takes 40 ms: an upload of 40 items takes seconds."""
    with MockAutopilot("udpin:127.0.0.1:0", send_faults=Faults(delay=0.04)) as autopilot:
        yield autopilot


def test_an_upload_to_the_embedded_autopilot_is_what_it_then_holds(embedded):
    plan_id, mission = planned(embedded)
    response = embedded.post(f"/plans/{plan_id}/upload", json={"target": "embedded"})
    assert response.status_code == 200, response.text
    report = response.json()
    assert report["items"] == len(mission.items)
    assert report["verified"] is True
    assert report["acknowledged"] is True
    assert report["target"] == embedded.app.state.autopilot.gcs_url

    held = embedded.get("/autopilot/mission")
    assert held.status_code == 200
    answer = held.json()
    assert answer["count"] == len(mission.items)
    assert answer["address"] == embedded.app.state.autopilot.url
    assert diff_items(mission.items, held_items(answer), ignore={"current"}) == []


def test_the_embedded_autopilot_holds_only_home_before_any_upload(embedded):
    answer = embedded.get("/autopilot/mission").json()
    assert answer["flavour"] == "ardupilot"
    assert answer["count"] == 1  # ArduPilot keeps home at seq 0
    assert answer["items"][0]["seq"] == 0


def test_a_finished_upload_shows_its_report(embedded):
    plan_id, mission = planned(embedded)
    report = embedded.post(f"/plans/{plan_id}/upload", json={}).json()  # embedded by default
    status = embedded.get(f"/plans/{plan_id}/upload").json()
    assert status["state"] == "succeeded"
    assert status["done"] == status["total"] == len(mission.items)
    assert status["report"] == report  # the stored report, read back unchanged
    assert status["problem"] is None
    assert status["finished_at"] >= status["started_at"]


def test_an_upload_signed_with_the_services_key_reaches_a_signing_autopilot(make_client):
    client = make_client(
        autopilot_embedded=True,
        autopilot_address="udpin:127.0.0.1:0",
        signing_key="a shared passphrase",
    )
    plan_id, mission = planned(client)
    assert client.post(f"/plans/{plan_id}/upload", json={}).json()["verified"] is True
    answer = client.get("/autopilot/mission").json()
    assert diff_items(mission.items, held_items(answer), ignore={"current"}) == []
    assert client.app.state.autopilot.rejected_frames == 0


def test_an_upload_to_another_allowed_autopilot_by_url(allowing):
    with MockAutopilot("udpin:127.0.0.1:0", flavour="ardupilot") as vehicle:
        client = allowing(vehicle.gcs_url)
        plan_id, mission = planned(client)
        response = client.post(f"/plans/{plan_id}/upload", json={"target": vehicle.gcs_url})
        assert response.status_code == 200, response.text
        assert diff_items(mission.items, vehicle.mission(), ignore={"current"}) == []


def test_a_second_upload_waits_its_turn_while_the_first_shows_progress(
    allowing, slow_autopilot, assert_problem
):
    client = allowing(slow_autopilot.gcs_url)
    first_id, mission = planned(client, waypoints={"count": 40})
    second_id, second_mission = planned(client, waypoints={"count": 41})
    third_id, _ = planned(client, waypoints={"count": 42})
    target = {"target": slow_autopilot.gcs_url, "verify": False}
    answers = {}

    def upload(name: str, plan_id: str) -> None:
        answers[name] = client.post(f"/plans/{plan_id}/upload", json=target)

    first = threading.Thread(target=upload, args=("first", first_id))
    first.start()
    second = None
    try:
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            status = client.get(f"/plans/{first_id}/upload")
            if status.status_code == 200 and status.json()["done"] > 0:
                break
            time.sleep(0.01)
        progress = status.json()
        assert progress["state"] == "running"
        assert 0 < progress["done"] < progress["total"] == len(mission.items)

        second = threading.Thread(target=upload, args=("second", second_id))
        second.start()
        again = client.post(f"/plans/{first_id}/upload", json=target)  # the same plan, again
        assert assert_problem(again, 409)["type"] == "urn:curveplan:problem:upload-in-progress"
        # One whose time limit passes while it waits in line is turned away, and says why.
        impatient = client.post(
            f"/plans/{third_id}/upload", json=target | {"timeout_s": 0.3}
        )
        problem = assert_problem(impatient, 409)
        assert problem["type"] == "urn:curveplan:problem:link-busy"
        assert "time limit" in problem["detail"]
    finally:
        first.join(timeout=60)
        if second is not None:
            second.join(timeout=60)
    assert answers["first"].status_code == 200, answers["first"].text
    assert answers["second"].status_code == 200, answers["second"].text
    assert client.get(f"/plans/{second_id}/upload").json()["state"] == "succeeded"
    # The second ran after the first, whole: the vehicle holds its mission, not a mix.
    assert slow_autopilot.mission() == list(second_mission.items)


def test_an_autopilot_that_never_answers_is_a_504_within_the_timeout(allowing, assert_problem):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as silent:
        silent.bind(("127.0.0.1", 0))
        target = f"udpout:127.0.0.1:{silent.getsockname()[1]}"
        client = allowing(target)
        plan_id, _ = planned(client)
        started = time.monotonic()
        response = client.post(
            f"/plans/{plan_id}/upload", json={"target": target, "timeout_s": 0.5}
        )
        elapsed = time.monotonic() - started
    problem = assert_problem(response, 504)
    assert problem["type"] == "urn:curveplan:problem:autopilot-timeout"
    assert elapsed < 5
    status = client.get(f"/plans/{plan_id}/upload").json()
    assert status["state"] == "failed"
    assert status["problem"]["status"] == 504


def test_a_refused_upload_is_a_502_naming_the_mav_mission_result(allowing, assert_problem):
    with MockAutopilot("udpin:127.0.0.1:0", capacity=5) as small:
        client = allowing(small.gcs_url)
        plan_id, mission = planned(client)
        assert len(mission.items) > 5
        response = client.post(f"/plans/{plan_id}/upload", json={"target": small.gcs_url})
        problem = assert_problem(response, 502)
        assert problem["type"] == "urn:curveplan:problem:mission-rejected"
        assert "MAV_MISSION_NO_SPACE" in problem["detail"]
        assert len(small.mission()) == 1  # only home: the vehicle kept what it had


@pytest.mark.parametrize("target", ["udpout:127.0.0.1", "carrier-pigeon:coop:1", "tcp::5760"])
def test_a_malformed_target_is_a_422_naming_it(client, assert_problem, target):
    plan_id, _ = planned(client)
    response = client.post(f"/plans/{plan_id}/upload", json={"target": target})
    assert_problem(response, 422, "target")


def test_the_embedded_target_without_an_embedded_autopilot_is_a_422(client, assert_problem):
    plan_id, _ = planned(client)
    response = client.post(f"/plans/{plan_id}/upload", json={"target": "embedded"})
    problem = assert_problem(response, 422, "target")
    assert "CURVEPLAN_AUTOPILOT_EMBEDDED" in problem["detail"]


@pytest.mark.parametrize(
    ("body", "field"),
    [
        ({"timeout_s": 0}, "timeout_s"),
        ({"timeout_s": 5e-324}, "timeout_s"),  # the smallest double: no resend could fit in it
        ({"timeout_s": 0.2}, "timeout_s"),  # shorter than one mission item's wait (0.25 s)
        ({"timeout_s": 601}, "timeout_s"),
        ({"verify": "yes"}, "verify"),
        ({"target": ""}, "target"),
        ({"retries": 3}, "retries"),
    ],
)
def test_a_bad_upload_request_is_a_422_naming_the_field(client, assert_problem, body, field):
    plan_id, _ = planned(client)
    assert_problem(client.post(f"/plans/{plan_id}/upload", json=body), 422, field)


def test_a_timeout_too_short_for_one_resend_names_the_smallest_accepted(client, assert_problem):
    plan_id, _ = planned(client)
    response = client.post(f"/plans/{plan_id}/upload", json={"timeout_s": 5e-324})
    problem = assert_problem(response, 422, "timeout_s")
    assert "0.25" in problem["detail"], problem


def test_uploading_a_plan_without_a_mission_is_a_409(client, assert_problem):
    request = paper_example()
    del request["origin"]
    plan_id = client.post("/plan", json=request).json()["id"]
    problem = assert_problem(client.post(f"/plans/{plan_id}/upload", json={}), 409)
    assert problem["type"] == "urn:curveplan:problem:no-mission"
    assert "origin" in problem["detail"]


def test_uploads_of_unknown_plans_are_404(client, assert_problem):
    assert_problem(client.post("/plans/nope/upload", json={}), 404, "plan_id", where="path")
    assert_problem(client.get("/plans/nope/upload"), 404, "plan_id", where="path")


def test_a_plan_never_uploaded_has_no_upload_to_show(client, assert_problem):
    plan_id, _ = planned(client)
    problem = assert_problem(client.get(f"/plans/{plan_id}/upload"), 404)
    assert problem["type"] == "urn:curveplan:problem:no-upload"


def test_a_deleted_plans_upload_is_gone_with_it(embedded, assert_problem):
    plan_id, _ = planned(embedded)
    embedded.post(f"/plans/{plan_id}/upload", json={})
    embedded.delete(f"/plans/{plan_id}")
    assert_problem(embedded.get(f"/plans/{plan_id}/upload"), 404, "plan_id", where="path")


def test_uploads_need_the_api_key_when_one_is_configured(make_client, assert_problem):
    client = make_client(
        api_keys=["upload-key-0123"],
        autopilot_embedded=True,
        autopilot_address="udpin:127.0.0.1:0",
    )
    key = {"Authorization": "Bearer upload-key-0123"}
    plan_id, _ = planned(client, headers=key)
    assert_problem(client.post(f"/plans/{plan_id}/upload", json={}), 401)
    authorised = client.post(f"/plans/{plan_id}/upload", json={}, headers=key)
    assert authorised.status_code == 200
    # The upload's status names the vehicle, and what the vehicle holds is the vehicle's:
    # reading either needs the key too.
    assert_problem(client.get(f"/plans/{plan_id}/upload"), 401)
    assert_problem(client.get("/autopilot/mission"), 401)
    assert client.get(f"/plans/{plan_id}/upload", headers=key).status_code == 200
    assert client.get("/autopilot/mission", headers=key).status_code == 200


def test_the_autopilot_mission_without_an_embedded_autopilot_is_a_404(client, assert_problem):
    problem = assert_problem(client.get("/autopilot/mission"), 404)
    assert problem["type"] == "urn:curveplan:problem:no-embedded-autopilot"


@pytest.mark.parametrize(
    ("fmt", "media_type", "read"),
    [
        ("waypoints", "text/plain; charset=utf-8", loads_waypoints),
        ("plan", "application/json", loads_plan),
    ],
)
def test_mission_files_read_back_to_the_stored_mission(client, fmt, media_type, read):
    plan_id, mission = planned(client)
    response = client.get(f"/plans/{plan_id}/mission.{fmt}")
    assert response.status_code == 200
    assert response.headers["content-type"] == media_type
    assert response.headers["content-disposition"] == (
        f'attachment; filename="curveplan-{plan_id}.{fmt}"'
    )
    assert read(response.text) == mission


def test_the_geojson_file_has_a_point_per_positioned_item(client):
    plan_id, mission = planned(client)
    response = client.get(f"/plans/{plan_id}/mission.geojson")
    assert response.headers["content-type"] == "application/geo+json"
    collection = response.json()
    assert collection["type"] == "FeatureCollection"
    (curve,) = [f for f in collection["features"] if f["geometry"]["type"] == "LineString"]
    assert curve["properties"]["name"] == "curve"
    assert len(curve["geometry"]["coordinates"]) == paper_example()["curve"]["profile_samples"]
    points = [f for f in collection["features"] if f["geometry"]["type"] == "Point"]
    positioned = [item for item in mission.items if (item.x, item.y) != (0, 0)]
    # Exact: from the items' int32s, one division and one rounding, as the file writes them.
    assert [p["geometry"]["coordinates"] for p in points] == [
        [round(item.lon_deg, 8), round(item.lat_deg, 8)] for item in positioned
    ]


def test_mission_files_of_a_plan_without_a_mission_or_of_no_plan_are_404(client, assert_problem):
    request = paper_example()
    del request["origin"]
    plan_id = client.post("/plan", json=request).json()["id"]
    problem = assert_problem(client.get(f"/plans/{plan_id}/mission.plan"), 404)
    assert problem["type"] == "urn:curveplan:problem:no-mission"
    assert_problem(client.get("/plans/nope/mission.plan"), 404, "plan_id", where="path")
    assert_problem(client.get(f"/plans/{plan_id}/mission.kml"), 422, "fmt", where="path")


def test_post_plan_with_an_upload_needs_an_origin(client, assert_problem):
    request = paper_example() | {"upload": {"target": "embedded"}}
    del request["origin"]
    assert_problem(client.post("/plan", json=request), 422, "origin")
    assert client.get("/plans").json()["total"] == 0


def test_post_plan_with_a_malformed_upload_target_stores_nothing(client, assert_problem):
    request = paper_example() | {"upload": {"target": "udpout:nowhere"}}
    assert_problem(client.post("/plan", json=request), 422, "upload.target")
    assert client.get("/plans").json()["total"] == 0


def test_post_plan_with_an_upload_plans_stores_and_flies_it(embedded):
    response = embedded.post("/plan", json=paper_example() | {"upload": {"target": "embedded"}})
    assert response.status_code == 201, response.text
    plan = response.json()
    upload = plan["upload"]
    assert upload["state"] == "succeeded"
    assert upload["report"]["verified"] is True
    assert upload["done"] == upload["total"] == len(plan["mission"]["items"])
    assert "upload" not in embedded.get(f"/plans/{plan['id']}").json()  # not part of the plan
    assert "upload" not in embedded.get(f"/plans/{plan['id']}/request").json()
    held = held_items(embedded.get("/autopilot/mission").json())
    assert diff_items(mission_from_dict(plan["mission"]).items, held, ignore={"current"}) == []


def test_post_plan_whose_upload_fails_still_stores_the_plan_and_says_why(allowing):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as silent:
        silent.bind(("127.0.0.1", 0))
        target = f"udpout:127.0.0.1:{silent.getsockname()[1]}"
        client = allowing(target)
        upload = {"target": target, "timeout_s": 0.5}
        response = client.post("/plan", json=paper_example() | {"upload": upload})
    assert response.status_code == 201
    plan = response.json()
    assert plan["upload"]["state"] == "failed"
    assert plan["upload"]["problem"]["type"] == "urn:curveplan:problem:autopilot-timeout"
    assert client.get(f"/plans/{plan['id']}").status_code == 200
