"""Which commands the mock autopilot takes in a mission: every mission command of its flavour's
dialect (ArduPilot: ardupilotmega, PX4: common), and MAV_MISSION_UNSUPPORTED only for what that
firmware refuses."""

from __future__ import annotations

import dataclasses

import pytest
from pymavlink.dialects.v20 import ardupilotmega, common

from mavlink.errors import MissionResult, Unsupported
from mavlink.mission.items import Frame, MissionItem, MissionType
from mavlink.mock.mission_server import mission_commands

from .conftest import make_items, refused_upload

# Missions compare exactly (==) here: a MissionItem holds lat/lon as the wire's int32 and params
# and z as the float32 it carries, so a transfer must give them back bit for bit.

DIALECTS = {"ardupilot": ardupilotmega, "px4": common}
#: A number no dialect gives a command (MAV_CMD values stop at 43006 in ardupilotmega).
UNKNOWN = 39999


def with_command(command: int, n: int = 3) -> list[MissionItem]:
    """A mission of ``n`` items whose middle one carries ``command``."""
    mission = make_items(n)
    mission[1] = dataclasses.replace(mission[1], command=command)
    return mission


def command(name: str) -> int:
    return getattr(ardupilotmega, f"MAV_CMD_{name}")


@pytest.mark.parametrize("flavour", ["ardupilot", "px4"])
@pytest.mark.parametrize(
    "name", ["DO_DIGICAM_CONTROL", "DO_SET_SERVO", "CONDITION_DELAY", "DO_JUMP", "NAV_LAND"]
)
def test_common_mission_commands_are_accepted_by_both_flavours(make_sim, flavour, name):
    sim = make_sim(flavour=flavour)
    mission = with_command(command(name))
    assert sim.client.upload(mission).verified is True
    assert sim.autopilot.mission() == mission


def test_an_ardupilot_only_command_is_accepted_by_the_ardupilot_flavour(make_sim):
    sim = make_sim(flavour="ardupilot")
    mission = with_command(command("NAV_SCRIPT_TIME"))  # 42702, in ardupilotmega only
    assert command("NAV_SCRIPT_TIME") == 42702
    assert sim.client.upload(mission).verified is True


def test_an_ardupilot_only_command_is_unsupported_by_the_px4_flavour(make_sim):
    sim = make_sim(flavour="px4")
    error = refused_upload(sim, with_command(42702), Unsupported, "command 42702")
    assert error.result == MissionResult.UNSUPPORTED


@pytest.mark.parametrize("flavour", ["ardupilot", "px4"])
def test_an_unknown_command_number_is_unsupported(make_sim, flavour):
    assert UNKNOWN not in ardupilotmega.enums["MAV_CMD"]
    sim = make_sim(flavour=flavour)
    with pytest.raises(Unsupported, match=f"command {UNKNOWN}") as caught:
        sim.client.upload(with_command(UNKNOWN))
    assert caught.value.result == MissionResult.UNSUPPORTED


@pytest.mark.parametrize(
    "name", ["DO_SET_MISSION_CURRENT", "DO_REPOSITION", "DO_MOTOR_TEST", "REQUEST_MESSAGE"]
)
def test_commands_only_sent_at_once_are_not_mission_items(make_sim, name):
    sim = make_sim()
    with pytest.raises(Unsupported):
        sim.client.upload(with_command(command(name)))


def test_fence_and_rally_items_belong_to_their_own_mission_types(make_sim):
    sim = make_sim()
    vertex = command("NAV_FENCE_POLYGON_VERTEX_INCLUSION")
    with pytest.raises(Unsupported, match=f"command {vertex}"):
        sim.client.upload(with_command(vertex))
    fence = make_items(2, MissionType.FENCE)
    with pytest.raises(Unsupported, match="command 16"):
        sim.client.upload(
            [fence[0], dataclasses.replace(fence[1], command=16)], MissionType.FENCE
        )


@pytest.mark.parametrize("flavour", ["ardupilot", "px4"])
def test_a_mission_of_every_accepted_command_uploads_and_reads_back(make_sim, flavour):
    accepted = sorted(mission_commands(DIALECTS[flavour])[MissionType.MISSION])
    mission = [
        MissionItem(
            seq=seq,
            frame=Frame.GLOBAL_RELATIVE_ALT_INT,
            command=cmd,
            x=473977418 + seq,
            y=85455939,
            z=30.0,
        )
        for seq, cmd in enumerate(accepted)
    ]
    sim = make_sim(flavour=flavour)
    assert sim.client.upload(mission).verified is True
    assert sim.autopilot.mission() == mission


def test_the_lists_come_from_the_dialects():
    ardupilot, px4 = (mission_commands(DIALECTS[f]) for f in ("ardupilot", "px4"))
    for commands, dialect in ((ardupilot, ardupilotmega), (px4, common)):
        for mission_type in (MissionType.MISSION, MissionType.FENCE, MissionType.RALLY):
            assert commands[mission_type] <= set(dialect.enums["MAV_CMD"])
    # PX4's is ArduPilot's less ArduPilot's own commands (NAV_SCRIPT_TIME, DO_SPRAYER, ...)
    assert px4[MissionType.MISSION] < ardupilot[MissionType.MISSION]
    assert {command("NAV_SCRIPT_TIME"), command("DO_SPRAYER")} <= (
        ardupilot[MissionType.MISSION] - px4[MissionType.MISSION]
    )
    assert px4[MissionType.FENCE] == ardupilot[MissionType.FENCE] == {5000, 5001, 5002, 5003, 5004}
    assert px4[MissionType.RALLY] == ardupilot[MissionType.RALLY] == {5100}
    markers = {command(name) for name in ("NAV_LAST", "CONDITION_LAST", "DO_LAST")}
    assert not markers & ardupilot[MissionType.MISSION]
