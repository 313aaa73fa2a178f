"""The corpus of public mission files in tests/data/missions (ArduPilot's autotest missions,
PX4's, QGroundControl's, MAVSDK's, MAVProxy's and DroneKit's, and copies with CRLF, a BOM,
spaces, comments or no final newline; see its SOURCES.md): every one reads, or is refused for a
stated reason; gives the MISSION_ITEM_INTs that MAVProxy (QGC WPL 110) or MAVSDK (.plan) make of
it; comes back equal from every writer; and reaches MAVSDK's autopilot side as the file says."""

from __future__ import annotations

import os

os.environ["MAVLINK20"] = "1"  # before pymavlink.mavutil is imported (by mavwp)

import asyncio
import json
from pathlib import Path

import pytest
from pymavlink import mavwp

from mavlink.gcs.client import MissionClient
from mavlink.mission.files import (
    MissionFileError,
    dumps_plan,
    dumps_waypoints,
    loads_plan,
    loads_waypoints,
    read_mission_file,
)
from mavlink.mission.items import MissionItem
from mavlink.mission.wire import xy_scale
from mavlink.mock.autopilot import MockAutopilot

from .conftest import ITEM_FIELDS, item_from

CORPUS = Path(__file__).parents[1] / "data" / "missions"
MISSION_SUFFIXES = (".txt", ".waypoints", ".plan")  # beside them: the manifest and SOURCES.md
FILES = sorted(p for p in CORPUS.glob("*") if p.suffix in MISSION_SUFFIXES)
WPL_FILES = [path for path in FILES if path.suffix != ".plan"]
PLAN_FILES = [path for path in FILES if path.suffix == ".plan"]

# The files nothing can fly as they are, by a part of their name, and the reason given.
# MAVSDK's importer refuses them too, but for the two with terrain-calculated altitudes, which it
# would send as NaN altitudes.
REFUSED = {
    "survey_missing_items": "a 'survey' complex item holds no mission items",
    "with_structured_scan": "a 'StructureScan' complex item holds no mission items",
    "without_mission": "mission: missing",
    "wrong_mission_version": "mission.version: expected 2, got 7",
    "wrong_overall_version": "version: expected 1, got 42",
    "ArduPilotSITL-ArduCopter": "(AltitudeMode 3, calculated above terrain)",
    "ArduPilotSITL-ArduPlane": "(AltitudeMode 3, calculated above terrain)",
}

pytestmark = pytest.mark.skipif(not FILES, reason="the mission corpus is not in tests/data")


def refusal(path: Path) -> str | None:
    return next((reason for part, reason in REFUSED.items() if part in path.name), None)


def ids(paths: list[Path]) -> list[str]:
    return [path.name[:80] for path in paths]


@pytest.mark.parametrize("path", FILES, ids=ids(FILES))
def test_every_file_reads_or_is_refused_for_its_reason(path: Path) -> None:
    reason = refusal(path)
    if reason is None:
        assert read_mission_file(path, on_warning=lambda warning: None).items
    else:
        with pytest.raises(MissionFileError) as caught:
            read_mission_file(path, on_warning=lambda warning: None)
        assert reason in str(caught.value)


@pytest.mark.parametrize("path", WPL_FILES, ids=ids(WPL_FILES))
def test_wpl_files_give_what_mavproxy_sends(path: Path, tmp_path: Path) -> None:
    protocol = pytest.importorskip("MAVProxy.modules.lib.mission_item_protocol")
    module = protocol.MissionItemProtocolModule

    class Converter:
        """MAVProxy's wp module as far as its MISSION_ITEM -> MISSION_ITEM_INT step goes."""

        def has_location(self, command: int) -> bool:
            return module.has_location(self, command)

    ours = read_mission_file(path, on_warning=lambda warning: None).items
    copy = tmp_path / path.name  # pymavlink reads no byte-order mark: hand it the text without
    copy.write_text(path.read_text(encoding="utf-8-sig"), newline="")
    loader = mavwp.MAVWPLoader()
    loader.load(str(copy))
    theirs = [item_from(module.wp_to_mission_item_int(Converter(), wp)) for wp in loader.wpoints]
    assert len(ours) == len(theirs)
    for mine, yours in zip(ours, theirs, strict=True):
        # Exact but for positions: MAVProxy cuts int(lat * 1e7) toward zero, curveplan rounds.
        scaled = xy_scale(mine.frame, mine.command) != 1
        for name in ITEM_FIELDS:
            a, b = getattr(mine, name), getattr(yours, name)
            if scaled and name in ("x", "y"):
                assert abs(a - b) <= 1, (mine.seq, name, a, b)
            else:
                assert a == b or (a != a and b != b), (mine.seq, name, a, b)


@pytest.mark.interop
def test_plan_files_give_what_mavsdk_imports() -> None:
    pytest.importorskip("mavsdk.asyncio", reason="needs MAVSDK 4")
    from mavsdk.asyncio.plugins.mission_raw import MissionRawError

    from .test_interop_mavsdk import mavsdk_ground_station

    readable = [path for path in PLAN_FILES if refusal(path) is None]
    firmware = {path: json.loads(path.read_text())["mission"]["firmwareType"] for path in readable}

    async def imports(url: str, paths: list[Path]) -> dict[Path, list[MissionItem] | None]:
        found: dict[Path, list[MissionItem] | None] = {}
        async with mavsdk_ground_station(url) as plugin:
            for path in paths:
                try:
                    imported = await plugin.import_qgroundcontrol_mission(str(path))
                except MissionRawError:
                    found[path] = None  # e.g. a corridor scan, or geoFence version 1
                else:
                    found[path] = [item_from(raw) for raw in imported.mission_items]
        return found

    compared = 0
    # MAVSDK adds ArduPilot's home to a plan only when it talks to an ArduPilot.
    for flavour, code in (("ardupilot", 3), ("px4", 12)):
        paths = [path for path in readable if firmware[path] == code]
        with MockAutopilot("udpin:127.0.0.1:0", flavour=flavour) as mock:
            theirs_of = asyncio.run(asyncio.wait_for(imports(mock.gcs_url, paths), 30))
        for path, theirs in theirs_of.items():
            if theirs is None:
                continue
            ours = list(read_mission_file(path, on_warning=lambda warning: None).items)
            if flavour == "ardupilot":
                # Only the home convention differs: MAVSDK's is frame 5 with current on item 1.
                assert [(i.x, i.y, i.z) for i in ours[:1]] == [(i.x, i.y, i.z) for i in theirs[:1]]
                ours = [MissionItem(**{**vars_of(i), "current": 0}) for i in ours[1:]]
                theirs = [MissionItem(**{**vars_of(i), "current": 0}) for i in theirs[1:]]
            assert ours == theirs, path.name
            compared += 1
    assert compared >= 5  # the corpus holds that many plans MAVSDK reads


def vars_of(item: MissionItem) -> dict:
    return {name: getattr(item, name) for name in ITEM_FIELDS}


READABLE = [path for path in FILES if refusal(path) is None]


def read_quietly(path: Path):
    return read_mission_file(path, on_warning=lambda warning: None)


@pytest.mark.parametrize("path", READABLE, ids=ids(READABLE))
def test_every_readable_file_comes_back_equal_from_every_writer(path: Path) -> None:
    mission = read_quietly(path)
    assert loads_waypoints(dumps_waypoints(mission), flavour=mission.flavour) == mission
    assert loads_plan(dumps_plan(mission)) == mission


@pytest.mark.interop
def test_every_readable_file_reaches_mavsdks_autopilot_side_as_the_file_says() -> None:
    """curveplan's client uploads each mission into MAVSDK's MissionRawServer: the
    MISSION_ITEM_INTs MAVSDK received are the file's items (x/y by the rule of
    mavlink.mission.wire)."""
    pytest.importorskip("mavsdk.asyncio", reason="needs MAVSDK 4")
    from mavsdk.asyncio import ComponentType, Configuration, Mavsdk
    from mavsdk.asyncio.plugins.mission_raw_server import MissionRawServerAsync

    from .test_interop_mavsdk import free_udp_port

    missions = {path: read_quietly(path) for path in READABLE}
    port = free_udp_port()

    async def autopilot() -> dict[Path, list[MissionItem]]:
        received: dict[Path, list[MissionItem]] = {}
        config = Configuration.create_with_component_type(ComponentType.AUTOPILOT)
        async with Mavsdk(config) as sdk:
            await sdk.add_any_connection(f"udpin://127.0.0.1:{port}")
            server = MissionRawServerAsync(await sdk.server_component())
            incoming = server.subscribe_incoming_mission()
            loop = asyncio.get_running_loop()
            with MissionClient.connect(f"udpout:127.0.0.1:{port}") as client:
                for path, mission in missions.items():
                    arrival = asyncio.ensure_future(incoming.__anext__())
                    # No read-back: MAVSDK's server answers a download with what it was given,
                    # and the point here is what it was given.
                    await loop.run_in_executor(
                        None, lambda m=mission: client.upload(m.items, verify=False)
                    )
                    result, plan = await asyncio.wait_for(arrival, 10)
                    # BUSY is MAVSDK's word for a MISSION_COUNT that came again during the
                    # transfer it started (the client resends it when the first request is
                    # slow, as on a loaded machine); the transfer's own result follows.
                    while result.name == "BUSY":
                        result, plan = await asyncio.wait_for(incoming.__anext__(), 10)
                    assert result.name == "SUCCESS", (path.name, result)
                    received[path] = [item_from(raw) for raw in plan.mission_items]
            await incoming.aclose()
            server.destroy()
        return received

    received = asyncio.run(asyncio.wait_for(autopilot(), 120))
    for path, mission in missions.items():
        assert received[path] == list(mission.items), path.name
