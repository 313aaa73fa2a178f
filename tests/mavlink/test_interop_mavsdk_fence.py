"""Fences and rally points with MAVSDK 4, an independent MAVLink implementation, on loopback UDP.

* MAVSDK's MissionRaw (as a ground station) uploads and downloads fence and rally items to and
  from curveplan's mock autopilot, of both flavours.
* curveplan's client uploads, downloads and clears fence and rally items on MAVSDK's autopilot
  side (MissionRawServer, which takes all three mission types, each apart).
* MAVSDK's Geofence plugin uploads, downloads and clears a fence on the mock.
* MAVSDK's ``import_qgroundcontrol_mission`` reads curveplan's ``.plan`` into the same fence and
  rally items (but the return point: MAVSDK's importer does not read ``breachReturn``).

Every peer listens on 127.0.0.1 and is destroyed at the end of its test.
"""

from __future__ import annotations

import asyncio
from pathlib import Path

import pytest

from mavlink.gcs.client import MissionClient
from mavlink.mission import Mission
from mavlink.mission.fence import (
    FenceCircle,
    FencePolygon,
    as_vehicles_keep,
    build_fence,
    build_rally,
)
from mavlink.mission.files import write_plan
from mavlink.mission.items import Command, MissionItem, MissionType
from mavlink.mock.autopilot import MockAutopilot

from .conftest import item_from, make_items, square_mission
from .test_interop_mavsdk import free_udp_port, mavsdk_ground_station, to_mavsdk

pytest.importorskip(
    "mavsdk.asyncio", reason="needs MAVSDK 4 (pip install 'mavsdk>=4'), the native binding"
)
from mavsdk.asyncio import ComponentType, Configuration, Mavsdk
from mavsdk.asyncio.plugins.geofence import GeofenceAsync
from mavsdk.asyncio.plugins.mission_raw_server import MissionRawServerAsync
from mavsdk.plugins import geofence as mavsdk_geofence

pytestmark = pytest.mark.interop

#: Around the mock's home, so that PX4's check that an inclusion fence holds home passes.
AROUND_HOME = [(47.40, 8.54), (47.40, 8.55), (47.39, 8.55), (47.39, 8.54)]
EXCLUDED = (47.3975, 8.545, 20.0)


def fence_and_rally(flavour: str) -> tuple[Mission, Mission]:
    fence = build_fence(
        [FencePolygon(AROUND_HOME)],
        [FenceCircle(*EXCLUDED, inclusion=False)],
        return_point=(47.398, 8.546, 30.0),
        flavour=flavour,
    )
    return fence, build_rally([(47.3979, 8.5457, 40.0), (47.3981, 8.5459, 45.0)], flavour=flavour)


def items_of(flavour: str) -> tuple[list[MissionItem], list[MissionItem]]:
    fence, rally = fence_and_rally(flavour)
    return list(fence.items), list(rally.items)


def e7(lat: float, lon: float) -> tuple[int, int]:
    return round(lat * 1e7), round(lon * 1e7)


def kept(items: list[MissionItem]) -> list[MissionItem]:
    return [as_vehicles_keep(item) for item in items]


@pytest.mark.parametrize("flavour", ["ardupilot", "px4"])
def test_mavsdk_uploads_fence_and_rally_to_the_mock_and_downloads_them(flavour) -> None:
    fence, rally = items_of(flavour)

    async def ground_station(url: str) -> tuple[list, list]:
        async with mavsdk_ground_station(url) as plugin:
            await plugin.upload_geofence([to_mavsdk(item) for item in fence])
            await plugin.upload_rally_points([to_mavsdk(item) for item in rally])
            return await plugin.download_geofence(), await plugin.download_rallypoints()

    with MockAutopilot("udpin:127.0.0.1:0", flavour=flavour) as mock:
        mock.set_mission(MissionType.MISSION, make_items(3))
        got_fence, got_rally = asyncio.run(asyncio.wait_for(ground_station(mock.gcs_url), 20))
        stored_fence, stored_rally = (
            mock.mission(MissionType.FENCE),
            mock.mission(MissionType.RALLY),
        )
        assert mock.mission() == make_items(3)
    assert [item_from(raw) for raw in got_rally] == stored_rally == rally
    assert [item_from(raw) for raw in got_fence] == stored_fence
    if flavour == "ardupilot":  # its fence altitudes are not kept
        assert stored_fence[-1].z == 0.0
        assert kept(stored_fence) == kept(fence)
    else:
        assert stored_fence == fence


def test_curveplan_uploads_fence_and_rally_to_mavsdks_autopilot_side() -> None:
    fence, rally = items_of("px4")
    mission = make_items(4)
    port = free_udp_port()

    async def autopilot() -> tuple[list, list]:
        config = Configuration.create_with_component_type(ComponentType.AUTOPILOT)
        async with Mavsdk(config) as sdk:
            await sdk.add_any_connection(f"udpin://127.0.0.1:{port}")
            server = MissionRawServerAsync(await sdk.server_component())
            incoming = server.subscribe_incoming_mission()
            arrivals: list = []

            async def collect() -> None:
                async for result, plan in incoming:
                    arrivals.append((result.name, [item_from(raw) for raw in plan.mission_items]))

            collecting = asyncio.ensure_future(collect())

            def ground_station() -> list:
                with MissionClient.connect(f"udpout:127.0.0.1:{port}") as client:
                    reports = [
                        client.upload(mission),
                        client.upload(fence, MissionType.FENCE),
                        client.upload(rally, MissionType.RALLY),
                    ]
                    held = [client.download(t) for t in MissionType if t != MissionType.ALL]
                    client.clear(MissionType.FENCE)
                    after = [client.download(t) for t in MissionType if t != MissionType.ALL]
                    return [reports, held, after]

            outcome = await asyncio.get_running_loop().run_in_executor(None, ground_station)
            for _ in range(50):  # the last arrival may trail the client's return
                if len(arrivals) == 3:
                    break
                await asyncio.sleep(0.05)
            collecting.cancel()
            server.destroy()
            return outcome, arrivals

    (reports, held, after), arrivals = asyncio.run(asyncio.wait_for(autopilot(), 40))
    assert [(r.mission_type, r.verified) for r in reports] == [
        (MissionType.MISSION, True),
        (MissionType.FENCE, True),
        (MissionType.RALLY, True),
    ]
    assert arrivals == [("SUCCESS", mission), ("SUCCESS", fence), ("SUCCESS", rally)]
    assert held == [mission, fence, rally]
    assert after == [mission, [], rally]  # each type apart: a fence cleared, the others kept


@pytest.mark.parametrize("flavour", ["ardupilot", "px4"])
def test_mavsdks_geofence_plugin_uploads_downloads_and_clears_on_the_mock(flavour) -> None:
    point = mavsdk_geofence.Point
    polygon = mavsdk_geofence.Polygon(
        [point(lat, lon) for lat, lon in AROUND_HOME], mavsdk_geofence.FenceType.INCLUSION
    )
    circle = mavsdk_geofence.Circle(
        point(*EXCLUDED[:2]), EXCLUDED[2], mavsdk_geofence.FenceType.EXCLUSION
    )

    async def ground_station(url: str, mock: MockAutopilot) -> tuple[list, object]:
        config = Configuration.create_with_component_type(ComponentType.GROUND_STATION)
        async with Mavsdk(config) as sdk:
            await sdk.add_any_connection(url.replace("udpout:", "udpout://"))
            system = await sdk.first_autopilot(timeout_s=5.0)
            plugin = GeofenceAsync(system)
            await plugin.upload_geofence(mavsdk_geofence.GeofenceData([polygon], [circle]))
            stored = mock.mission(MissionType.FENCE)
            downloaded = await plugin.download_geofence()
            await plugin.clear_geofence()
            return stored, downloaded

    with MockAutopilot("udpin:127.0.0.1:0", flavour=flavour) as mock:
        stored, downloaded = asyncio.run(asyncio.wait_for(ground_station(mock.gcs_url, mock), 20))
        assert mock.mission(MissionType.FENCE) == []
    ours = build_fence([FencePolygon(AROUND_HOME)], [FenceCircle(*EXCLUDED, inclusion=False)])
    assert kept(stored) == kept(list(ours.items))
    (got_polygon,) = downloaded.polygons
    # MAVSDK multiplies the wire's integers by 1e-7: compared as the wire carries them.
    assert [e7(p.latitude_deg, p.longitude_deg) for p in got_polygon.points] == [
        e7(*vertex) for vertex in AROUND_HOME
    ]
    assert got_polygon.fence_type == mavsdk_geofence.FenceType.INCLUSION
    (got_circle,) = downloaded.circles
    assert e7(got_circle.point.latitude_deg, got_circle.point.longitude_deg) == e7(*EXCLUDED[:2])
    assert (got_circle.radius, got_circle.fence_type) == (
        EXCLUDED[2],
        mavsdk_geofence.FenceType.EXCLUSION,
    )


@pytest.mark.parametrize("flavour", ["ardupilot", "px4"])
def test_mavsdk_imports_curveplans_plan_with_the_same_fence_and_rally(
    flavour, tmp_path: Path
) -> None:
    fence, rally = fence_and_rally(flavour)
    mission = square_mission(flavour=flavour)
    path = tmp_path / "zones.plan"
    write_plan(path, mission, fence=fence, rally=rally)

    async def imports(url: str):
        async with mavsdk_ground_station(url) as plugin:
            return await plugin.import_qgroundcontrol_mission(str(path))

    with MockAutopilot("udpin:127.0.0.1:0", flavour=flavour) as mock:
        imported = asyncio.run(asyncio.wait_for(imports(mock.gcs_url), 20))
    theirs_fence = [item_from(raw) for raw in imported.geofence_items]
    theirs_rally = [item_from(raw) for raw in imported.rally_items]
    # MAVSDK's importer reads no breachReturn: the fence without its return point.
    assert fence.items[-1].command == Command.NAV_FENCE_RETURN_POINT
    assert kept(theirs_fence) == kept(list(fence.items[:-1]))
    assert kept(theirs_rally) == kept(list(rally.items))
    assert [(i.x, i.y) for i in theirs_fence] == [(i.x, i.y) for i in fence.items[:-1]]
    # The mission beside them as the corpus test compares it (ArduPilot's home item aside).
    theirs = [item_from(raw) for raw in imported.mission_items]
    ours = list(mission.items)
    if flavour == "ardupilot":
        theirs, ours = theirs[1:], ours[1:]
    assert [(i.command, i.x, i.y, i.z) for i in theirs] == [
        (i.command, i.x, i.y, i.z) for i in ours
    ]
