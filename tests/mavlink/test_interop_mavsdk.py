"""MAVSDK, an independent MAVLink implementation, on both ends of loopback UDP.

* MAVSDK as the ground station uploads to (and downloads from) curveplan's mock autopilot.
* MAVSDK as the autopilot (its MissionRawServer) receives an upload from curveplan's client.

Every peer listens on 127.0.0.1 and is destroyed at the end of its test.
"""

from __future__ import annotations

import asyncio
import socket
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

import pytest

from mavlink.gcs.client import MissionClient
from mavlink.mission.items import MissionItem, MissionType
from mavlink.mock.autopilot import MockAutopilot

from .conftest import item_fields, item_from, make_items

# Missions compare exactly (==) here: a MissionItem holds lat/lon as the wire's int32 and params
# and z as the float32 it carries, so a transfer must give them back bit for bit.

pytest.importorskip(
    "mavsdk.asyncio", reason="needs MAVSDK 4 (pip install 'mavsdk>=4'), the native binding"
)
from mavsdk.asyncio import ComponentType, Configuration, Mavsdk
from mavsdk.asyncio.plugins.mission_raw import MissionRawAsync
from mavsdk.asyncio.plugins.mission_raw_server import MissionRawServerAsync
from mavsdk.plugins.mission_raw import MissionItem as RawItem

pytestmark = pytest.mark.interop


def to_mavsdk(item: MissionItem) -> RawItem:
    return RawItem(**item_fields(item))


@asynccontextmanager
async def mavsdk_ground_station(url: str) -> AsyncIterator[MissionRawAsync]:
    """MAVSDK as a ground station that has found the mock autopilot at ``url``: its MissionRaw."""
    config = Configuration.create_with_component_type(ComponentType.GROUND_STATION)
    async with Mavsdk(config) as sdk:
        await sdk.add_any_connection(url.replace("udpout:", "udpout://"))
        system = await sdk.first_autopilot(timeout_s=5.0)
        assert system is not None, "MAVSDK did not discover the mock autopilot"
        yield MissionRawAsync(system)


def free_udp_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


#: MissionRaw's upload and download calls for each mission type.
_CALLS = {
    MissionType.MISSION: ("upload_mission", "download_mission"),
    MissionType.FENCE: ("upload_geofence", "download_geofence"),
    MissionType.RALLY: ("upload_rally_points", "download_rallypoints"),
}


@pytest.mark.parametrize("mission_type", list(_CALLS))
def test_mavsdk_uploads_to_the_mock_and_downloads_the_same_items(mission_type):
    mission = make_items(25, mission_type)
    upload, download = _CALLS[mission_type]

    async def ground_station(url: str) -> list:
        async with mavsdk_ground_station(url) as plugin:
            await getattr(plugin, upload)([to_mavsdk(item) for item in mission])
            return await getattr(plugin, download)()

    with MockAutopilot("udpin:127.0.0.1:0", flavour="px4") as mock:
        downloaded = asyncio.run(asyncio.wait_for(ground_station(mock.gcs_url), 20))
        assert mock.mission(mission_type) == mission
    assert [item_from(raw) for raw in downloaded] == mission


def test_curveplan_uploads_to_mavsdks_autopilot_side():
    mission = make_items(30)
    port = free_udp_port()

    async def autopilot() -> list:
        config = Configuration.create_with_component_type(ComponentType.AUTOPILOT)
        async with Mavsdk(config) as sdk:
            await sdk.add_any_connection(f"udpin://127.0.0.1:{port}")
            server = MissionRawServerAsync(await sdk.server_component())
            incoming = server.subscribe_incoming_mission()
            received = asyncio.ensure_future(incoming.__anext__())

            def ground_station():
                with MissionClient.connect(f"udpout:127.0.0.1:{port}") as client:
                    return client.upload(mission)

            report = await asyncio.get_running_loop().run_in_executor(None, ground_station)
            result, plan = await asyncio.wait_for(received, 10)
            await incoming.aclose()
            server.destroy()
            return report, result, plan.mission_items

    report, result, items = asyncio.run(asyncio.wait_for(autopilot(), 30))
    assert result.name == "SUCCESS"
    assert report.verified is True  # read back from MAVSDK's server, item by item
    assert [item_from(raw) for raw in items] == mission


def test_mavsdk_sets_the_current_item_and_clears_the_mission_on_the_mock():
    mission = make_items(6)

    async def ground_station(url: str) -> None:
        async with mavsdk_ground_station(url) as plugin:
            await plugin.download_mission()  # MAVSDK checks the index against what it knows
            await plugin.set_current_mission_item(4)  # MISSION_SET_CURRENT -> MISSION_CURRENT
            assert mock.current_seq == 4
            await plugin.clear_mission()

    with MockAutopilot("udpin:127.0.0.1:0", flavour="px4") as mock:
        mock.set_mission(MissionType.MISSION, mission)
        asyncio.run(asyncio.wait_for(ground_station(mock.gcs_url), 20))
        assert mock.mission() == []
