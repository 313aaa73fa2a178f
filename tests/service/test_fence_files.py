"""A plan's fence and rally points in its mission files: the ``.plan`` (read back by mavlink's
reader and by MAVSDK's QGroundControl importer) and the GeoJSON map, from the API and from
``curveplan plan --out``."""

from __future__ import annotations

import asyncio
import json
from dataclasses import fields

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mavlink.mission import fence_zones, mission_from_dict, rally_points
from mavlink.mission.fence import as_vehicles_keep
from mavlink.mission.files import loads_plan_file, read_plan_file
from mavlink.mission.items import Command, MissionItem
from mavlink.mock.autopilot import MockAutopilot
from service.cli import main

from .zoned_requests import AROUND_GRID, RALLY, RETURN_POINT, lat_lon, with_flavour, zoned_body


def planned(client, body: dict) -> dict:
    response = client.post("/plan", json=body)
    assert response.status_code == 201, response.text
    return response.json()


def document_missions(plan: dict):
    return tuple(mission_from_dict(plan[key]) for key in ("mission", "fence", "rally"))


@pytest.mark.parametrize("flavour", ["ardupilot", "px4"])
def test_the_plan_file_reads_back_to_the_plans_mission_fence_and_rally(client, flavour):
    plan = planned(client, with_flavour(zoned_body(), flavour))
    response = client.get(f"/plans/{plan['id']}/mission.plan")
    assert response.status_code == 200
    found: list = []
    read = loads_plan_file(response.text, on_warning=found.append)
    assert found == []
    # Exact (==): the items' int32 positions and float32 params, the flavour, no home.
    assert (read.mission, read.fence, read.rally) == document_missions(plan)
    section = response.json()["geoFence"]
    assert [polygon["inclusion"] for polygon in section["polygons"]] == [True]
    assert section["breachReturn"] == RETURN_POINT
    assert response.json()["rallyPoints"]["points"] == RALLY


def test_a_plan_without_zones_writes_empty_sections_and_reads_back_none(client):
    plan = planned(client, zoned_body(zones=[], fence={}, rally=[]))
    read = loads_plan_file(client.get(f"/plans/{plan['id']}/mission.plan").text)
    assert (read.fence, read.rally) == (None, None)
    assert read.mission == mission_from_dict(plan["mission"])


def test_the_waypoints_file_holds_the_flight_plan_alone(client):
    plan = planned(client, zoned_body())
    text = client.get(f"/plans/{plan['id']}/mission.waypoints").text
    commands = {int(line.split("\t")[3]) for line in text.splitlines()[1:]}
    assert commands.isdisjoint({Command.NAV_FENCE_RETURN_POINT, Command.NAV_RALLY_POINT})


def test_the_geojson_map_shows_the_fences_zones_and_the_rally_points(client):
    plan = planned(client, zoned_body())
    collection = client.get(f"/plans/{plan['id']}/mission.geojson").json()
    by_kind: dict[str, list] = {}
    for feature in collection["features"]:
        by_kind.setdefault(feature["properties"].get("kind"), []).append(feature)
    (inclusion,) = by_kind["inclusion"]
    ring = inclusion["geometry"]["coordinates"][0]
    assert ring[0] == ring[-1]
    assert [[lat, lon] for lon, lat in ring[:-1]] == [
        [round(lat, 8), round(lon, 8)] for lat, lon in
        fence_zones(mission_from_dict(plan["fence"])).polygons[0].vertices
    ]
    (circle,) = by_kind["exclusion"]
    assert circle["properties"]["radius_m"] == 3.0
    (back,) = by_kind["return_point"]
    assert back["geometry"]["coordinates"] == [RETURN_POINT[1], RETURN_POINT[0]]
    assert [f["geometry"]["coordinates"] for f in by_kind["rally_point"]] == [
        [lon, lat] for lat, lon, _ in RALLY
    ]
    assert by_kind[None][0]["properties"]["name"] == "curve"  # the flown curve stays first


points = st.lists(
    st.tuples(st.floats(47.39, 47.41), st.floats(8.53, 8.56), st.floats(-500, 10_000)),
    min_size=1, max_size=10,
)


@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(rally=points, return_point=points.map(lambda found: found[0]),
       radius=st.floats(0.01, 4.0))  # larger would reach the nodes around node 7
def test_any_rally_points_and_return_point_read_back_as_the_plan_has_them(
    client, rally, return_point, radius
):
    body = zoned_body(rally=[list(p) for p in rally], fence={"return_point": list(return_point)})
    body["zones"][2]["circle_m"] = body["zones"][2]["circle_m"] | {"radius_m": radius}
    plan = planned(client, body)
    read = loads_plan_file(client.get(f"/plans/{plan['id']}/mission.plan").text)
    _, fence, rally_mission = document_missions(plan)
    assert (read.fence, read.rally) == (fence, rally_mission)
    assert len(rally_points(read.rally)) == len(rally)


def test_curveplan_plan_out_writes_the_fence_and_rally_into_its_files(tmp_path):
    request = tmp_path / "request.json"
    request.write_text(json.dumps(zoned_body()))
    assert main(["plan", str(request), "--out", str(tmp_path / "out")]) == 0
    document = json.loads((tmp_path / "out" / "plan.json").read_text())
    read = read_plan_file(tmp_path / "out" / "mission.plan")
    assert (read.mission, read.fence, read.rally) == document_missions(document)
    geojson = json.loads((tmp_path / "out" / "mission.geojson").read_text())
    kinds = [f["properties"].get("kind") for f in geojson["features"]]
    assert {"inclusion", "exclusion", "return_point", "rally_point"} <= set(kinds)


def as_item(raw: object) -> MissionItem:
    """The item of a MAVSDK MissionItem, read by the names the two share."""
    return MissionItem(**{field.name: getattr(raw, field.name) for field in fields(MissionItem)})


@pytest.mark.interop
@pytest.mark.parametrize("flavour", ["ardupilot", "px4"])
def test_mavsdk_imports_the_plans_file_with_its_fence_and_rally(client, tmp_path, flavour):
    mavsdk = pytest.importorskip("mavsdk.asyncio", reason="needs MAVSDK 4, the native binding")
    from mavsdk.asyncio.plugins.mission_raw import MissionRawAsync

    body = with_flavour(zoned_body(), flavour)
    # A second polygon, an exclusion one in WGS84, so that two polygons follow each other.
    body["zones"].append({"kind": "exclusion", "polygon": [lat_lon(-25, 18), lat_lon(-28, 18),
                                                           lat_lon(-28, 21)]})
    plan = planned(client, body)
    path = tmp_path / "curveplan.plan"
    path.write_text(client.get(f"/plans/{plan['id']}/mission.plan").text)

    async def imported(url: str):
        config = mavsdk.Configuration.create_with_component_type(
            mavsdk.ComponentType.GROUND_STATION
        )
        async with mavsdk.Mavsdk(config) as sdk:
            await sdk.add_any_connection(url.replace("udpout:", "udpout://"))
            system = await sdk.first_autopilot(timeout_s=5.0)
            assert system is not None, "MAVSDK did not discover the mock autopilot"
            return await MissionRawAsync(system).import_qgroundcontrol_mission(str(path))

    with MockAutopilot("udpin:127.0.0.1:0", flavour=flavour) as mock:  # MAVSDK needs a system
        theirs = asyncio.run(asyncio.wait_for(imported(mock.gcs_url), 20))
    _, fence, rally = document_missions(plan)
    # MAVSDK's importer reads no breachReturn: the fence without its return point.
    assert fence.items[-1].command == Command.NAV_FENCE_RETURN_POINT
    ours_fence = [as_vehicles_keep(item) for item in fence.items[:-1]]
    assert [as_vehicles_keep(as_item(raw)) for raw in theirs.geofence_items] == ours_fence
    assert [as_vehicles_keep(as_item(raw)) for raw in theirs.rally_items] == [
        as_vehicles_keep(item) for item in rally.items
    ]
    assert len(AROUND_GRID) + 3 + 1 == len(ours_fence)  # two polygons and the circle
