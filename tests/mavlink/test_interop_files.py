"""The same mission file flown by curveplan and by another tool puts the same MISSION_ITEM_INT
on the wire: MAVProxy's ``wp load`` (pymavlink's MAVWPLoader reading QGC WPL 110) and MAVSDK's
``import_qgroundcontrol_mission`` (.plan), for items whose params 5/6 are no position as much as
for those whose are.

Where the tools disagree with each other the files here avoid it, and mavlink/mission/wire.py says
why: MAVProxy scales params 5/6 of a command with a position by 1e7 in any frame (MISSION and local
ones too), MAVSDK scales every frame but MISSION, whatever the command.
"""

from __future__ import annotations

import asyncio
import json
from pathlib import Path

import pytest

from mavlink.gcs.client import MissionClient
from mavlink.mission.files import loads_plan, read_mission_file
from mavlink.mission.items import MissionItem
from mavlink.mock.autopilot import MockAutopilot

from .conftest import item_from, qgc_plan
from .test_interop_mavproxy import MAVPROXY, mavproxy

pytestmark = pytest.mark.interop

# Items compare exactly (==): both tools send the wire's int32 x/y and float32 params, and the
# positions below are binary fractions (47.375 = 47 + 3/8), which MAVProxy's int(lat * 1e7) cuts
# to the same integer that curveplan rounds to.

# ArduPilot's home; a takeoff; DIGICAM_CONTROL (203) in frame MISSION, p5 = 1 (shoot); ArduPilot's
# NAV_SCRIPT_TIME (42702) with arguments 13 and 17 in a global frame, and 150/-400 in another;
# a waypoint; DO_SET_ROI (201), a position; DO_CHANGE_SPEED; RTL.
AUTOTEST_STYLE = """QGC WPL 110
0\t1\t0\t16\t0\t0\t0\t0\t-35.375\t149.15625\t584.0\t1
1\t0\t3\t22\t0\t0\t0\t0\t0\t0\t20\t1
2\t0\t2\t203\t0\t0\t0\t0\t1\t0\t0\t1
3\t0\t3\t42702\t10\t0\t0\t0\t13\t17\t0\t1
4\t0\t0\t42702\t10\t0\t0\t0\t150\t-400\t0\t1
5\t0\t3\t16\t0\t0\t0\t0\t-35.3671875\t149.1640625\t30\t1
6\t0\t3\t201\t0\t0\t0\t0\t-35.359375\t149.171875\t5\t1
7\t0\t2\t178\t1\t5.5\t-1\t0\t0\t0\t0\t1
8\t0\t2\t20\t0\t0\t0\t0\t0\t0\t0\t1
"""


def uploaded_by_curveplan(path: Path) -> list[MissionItem]:
    """What a vehicle holds after curveplan reads ``path`` and uploads it."""
    mission = read_mission_file(path)
    with MockAutopilot("udpin:127.0.0.1:0") as mock:
        with MissionClient.connect(mock.gcs_url) as client:
            client.upload(mission.items)
        return mock.mission()


@pytest.mark.skipif(MAVPROXY is None, reason="MAVProxy is not installed")
def test_curveplan_sends_what_mavproxy_sends_for_an_ardupilot_txt(tmp_path: Path) -> None:
    path = tmp_path / "mission.txt"
    path.write_text(AUTOTEST_STYLE)
    with MockAutopilot("udpin:127.0.0.1:0") as mock, mavproxy(mock, tmp_path) as console:
        console.type("wp load mission.txt")
        console.expect("Got MISSION_ACK: TYPE_MISSION: ACCEPTED")
        by_mavproxy = mock.mission()
    ours = uploaded_by_curveplan(path)
    assert ours == by_mavproxy
    assert [(item.x, item.y) for item in ours[2:5]] == [(1, 0), (13, 17), (150, -400)]


# A PX4 camera plan as QGroundControl saves one: SET_CAMERA_MODE with nulls, DIGICAM_CONTROL in
# frame MISSION, a survey whose items QGroundControl stored, a speed change and RTL.
CAMERA_PLAN = qgc_plan(
    [
        {
            "autoContinue": True,
            "command": 530,
            "doJumpId": 1,
            "frame": 2,
            "params": [0, 2, None, None, None, None, None],
            "type": "SimpleItem",
        },
        {
            "autoContinue": True,
            "command": 203,
            "doJumpId": 2,
            "frame": 2,
            "params": [0, 0, 0, 0, 1, 0, 0],
            "type": "SimpleItem",
        },
        {
            "type": "ComplexItem",
            "complexItemType": "survey",
            "version": 5,
            "TransectStyleComplexItem": {
                "Items": [
                    {
                        "autoContinue": True,
                        "command": 16,
                        "doJumpId": 3,
                        "frame": 3,
                        "params": [0, 0, 0, None, 47.375, 8.5, 50],
                        "type": "SimpleItem",
                    },
                    {
                        "autoContinue": True,
                        "command": 206,
                        "doJumpId": 4,
                        "frame": 2,
                        "params": [25, 0, 1, 0, 0, 0, 0],
                        "type": "SimpleItem",
                    },
                    {
                        "autoContinue": True,
                        "command": 16,
                        "doJumpId": 5,
                        "frame": 3,
                        "params": [0, 0, 0, None, 47.375, 8.5078125, 50],
                        "type": "SimpleItem",
                    },
                ],
                "version": 1,
            },
        },
        {
            "autoContinue": True,
            "command": 178,
            "doJumpId": 6,
            "frame": 2,
            "params": [1, 6.5, -1, 0, 0, 0, 0],
            "type": "SimpleItem",
        },
        {
            "autoContinue": True,
            "command": 20,
            "doJumpId": 7,
            "frame": 2,
            "params": [0, 0, 0, 0, 0, 0, 0],
            "type": "SimpleItem",
        },
    ],
    home=[47.375, 8.5, 488],
)


def test_curveplan_sends_what_mavsdk_imports_from_a_qgc_plan() -> None:
    mavsdk_asyncio = pytest.importorskip("mavsdk.asyncio", reason="needs MAVSDK 4")
    from mavsdk.asyncio.plugins.mission_raw import MissionRawAsync
    from mavsdk.asyncio.plugins.mission_raw_server import MissionRawServerAsync

    from .test_interop_mavsdk import free_udp_port, mavsdk_ground_station

    text = json.dumps(CAMERA_PLAN)
    mission = loads_plan(text)
    port = free_udp_port()

    async def mavsdk_import(url: str) -> list[MissionItem]:
        plugin: MissionRawAsync
        async with mavsdk_ground_station(url) as plugin:
            imported = await plugin.import_qgroundcontrol_mission_from_string(text)
            return [item_from(raw) for raw in imported.mission_items]

    async def received_from_curveplan() -> list[MissionItem]:
        config = mavsdk_asyncio.Configuration.create_with_component_type(
            mavsdk_asyncio.ComponentType.AUTOPILOT
        )
        async with mavsdk_asyncio.Mavsdk(config) as sdk:
            await sdk.add_any_connection(f"udpin://127.0.0.1:{port}")
            server = MissionRawServerAsync(await sdk.server_component())
            incoming = server.subscribe_incoming_mission()
            received = asyncio.ensure_future(incoming.__anext__())

            def ground_station() -> None:
                with MissionClient.connect(f"udpout:127.0.0.1:{port}") as client:
                    client.upload(mission.items, verify=False)

            await asyncio.get_running_loop().run_in_executor(None, ground_station)
            result, plan = await asyncio.wait_for(received, 10)
            await incoming.aclose()
            server.destroy()
            assert result.name == "SUCCESS"
            return [item_from(raw) for raw in plan.mission_items]

    with MockAutopilot("udpin:127.0.0.1:0", flavour="px4") as mock:
        theirs = asyncio.run(asyncio.wait_for(mavsdk_import(mock.gcs_url), 20))
    ours = asyncio.run(asyncio.wait_for(received_from_curveplan(), 30))
    assert ours == theirs  # NaN params included: MissionItem equality takes NaN as NaN
    assert [(item.command, item.x, item.y) for item in ours[:2]] == [(530, 0, 0), (203, 1, 0)]
    assert len(ours) == 7  # the survey's three stored items in place of the survey
