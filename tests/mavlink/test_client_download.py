"""Download, clear and set-current, over the simulated link."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mavlink.errors import (
    InvalidMission,
    InvalidSequence,
    MissionResult,
    TransferCancelled,
    TransferDenied,
    TransferTimeout,
    Unsupported,
)
from mavlink.mission.items import Command, Frame, MissionType
from mavlink.mock.autopilot import DEFAULT_HOME
from mavlink.protocol.faults import Faults
from mavlink.protocol.timing import Timing

from .conftest import CLOCK_TOLERANCE_S, make_items

# Missions compare exactly (==) here: a MissionItem holds lat/lon as the wire's int32 and params
# and z as the float32 it carries, so a download must give them back bit for bit.

FIXED = Timing(adaptive=False)
#: An unanswered request goes out every FIXED.timeout (1.5 s), an item's every item_timeout
#: (0.25 s), until the vehicle has said nothing for FIXED.patience (5 s).
SENDS_IN_PATIENCE = math.ceil(FIXED.patience / FIXED.timeout)  # at 0, 1.5, 3 and 4.5 s
ITEM_SENDS_IN_PATIENCE = math.ceil(FIXED.patience / FIXED.item_timeout)  # 0, 0.25 .. 4.75 s


@pytest.mark.parametrize(
    "mission_type", [MissionType.MISSION, MissionType.FENCE, MissionType.RALLY]
)
def test_download_returns_what_the_vehicle_holds(make_sim, mission_type):
    sim = make_sim()
    mission = make_items(9, mission_type)
    sim.autopilot.set_mission(mission_type, mission)
    assert sim.client.download(mission_type) == mission


def test_download_from_an_empty_px4_is_empty(make_sim):
    assert make_sim(flavour="px4").client.download() == []


def test_download_from_an_empty_ardupilot_is_its_home_at_seq_0(make_sim):
    [home] = make_sim(flavour="ardupilot").client.download()
    lat, lon, alt = DEFAULT_HOME
    assert (home.seq, home.frame, home.command) == (0, Frame.GLOBAL, Command.NAV_WAYPOINT)
    # z is the float32 of the home altitude, carried unchanged: bit-exact by protocol
    assert (home.x, home.y, home.z) == (
        round(lat * 1e7),
        round(lon * 1e7),
        float(np.float32(alt)),
    )


def test_download_marks_the_vehicles_current_item(make_sim):
    sim = make_sim()
    sim.autopilot.set_mission(MissionType.MISSION, make_items(4))
    sim.client.set_current(2)
    assert [item.current for item in sim.client.download()] == [0, 0, 1, 0]


def test_download_reports_progress(make_sim):
    sim = make_sim()
    sim.autopilot.set_mission(MissionType.MISSION, make_items(3))
    calls = []
    sim.client.download(progress=lambda done, total: calls.append((done, total)))
    assert calls == [(0, 3), (1, 3), (2, 3), (3, 3)]


def test_download_re_requests_a_lost_item(make_sim):
    lost = []

    def first_item_3(msg) -> bool:
        if msg.get_type() == "MISSION_ITEM_INT" and msg.seq == 3 and not lost:
            lost.append(msg)
            return True
        return False

    sim = make_sim(downlink=Faults(drop_when=first_item_3))
    mission = make_items(6)
    sim.autopilot.set_mission(MissionType.MISSION, mission)
    assert sim.client.download() == mission
    assert len(lost) == 1


def test_download_ignores_duplicated_and_reordered_items(make_sim):
    noisy = Faults(duplicate=0.5, reorder=0.3, reorder_delay=0.003, delay=0.001)
    sim = make_sim(downlink=noisy, seed=4)
    mission = make_items(30)
    sim.autopilot.set_mission(MissionType.MISSION, mission)
    assert sim.client.download() == mission
    assert sim.vehicle.faults.duplicated > 0


def test_download_ends_with_an_accepted_ack(scripted):
    def script(msg, vehicle):
        if msg.get_type() == "MISSION_REQUEST_LIST":
            vehicle.send(vehicle.mav.mission_count_encode(255, 190, 1, 0))
        elif msg.get_type() == "MISSION_REQUEST_INT":
            vehicle.send(
                vehicle.mav.mission_item_int_encode(
                    255, 190, 0, 6, 16, 0, 1, 0, 0, 0, 0, 1, 2, 3.0, 0
                )
            )

    client, vehicle, clock = scripted(script)
    [item] = client.download()
    assert (item.x, item.y, item.z) == (1, 2, 3.0)  # as the script encoded them: exact
    clock.advance(0.01)  # deliver the ACK
    [ack] = vehicle.of_type("MISSION_ACK")
    assert ack.type == MissionResult.ACCEPTED


def test_download_resends_the_request_list_then_times_out(scripted):
    client, vehicle, clock = scripted(lambda msg, vehicle: None, timing=FIXED)
    with pytest.raises(TransferTimeout, match="no answer to MISSION_REQUEST_LIST"):
        client.download()
    assert len(vehicle.of_type("MISSION_REQUEST_LIST")) == SENDS_IN_PATIENCE
    assert clock.monotonic() == pytest.approx(FIXED.patience, abs=CLOCK_TOLERANCE_S)


def test_download_re_requests_a_missing_item_at_the_item_timeout(scripted):
    def script(msg, vehicle):
        if msg.get_type() == "MISSION_REQUEST_LIST":
            vehicle.send(vehicle.mav.mission_count_encode(255, 190, 2, 0))

    client, vehicle, clock = scripted(script, timing=FIXED)
    with pytest.raises(TransferTimeout, match="request for item 0 of 2"):
        client.download()
    assert [m.seq for m in vehicle.of_type("MISSION_REQUEST_INT")] == [0] * ITEM_SENDS_IN_PATIENCE
    # the silence began with the MISSION_COUNT, answered at once
    assert clock.monotonic() == pytest.approx(FIXED.patience, abs=CLOCK_TOLERANCE_S)


@pytest.mark.parametrize(
    ("operation", "refusal"),
    [
        (lambda client: client.download(), "refused the download of the mission"),
        (lambda client: client.clear(), "refused to clear the mission"),
    ],
)
def test_a_refusal_by_the_vehicle_raises_the_typed_error(scripted, operation, refusal):
    client, _, _ = scripted(lambda msg, vehicle: vehicle.ack(MissionResult.DENIED))
    with pytest.raises(TransferDenied, match=refusal):
        operation(client)


def test_download_can_be_cancelled(make_sim):
    sim = make_sim()
    sim.autopilot.set_mission(MissionType.MISSION, make_items(5))

    def progress(done, total):
        if done == 2:
            sim.client.cancel()

    with pytest.raises(TransferCancelled, match="after 2 of 5 items"):
        sim.client.download(progress=progress)


def test_clear_removes_one_type_and_keeps_the_others(make_sim):
    sim = make_sim(flavour="px4")
    for mission_type in (MissionType.MISSION, MissionType.FENCE, MissionType.RALLY):
        sim.autopilot.set_mission(mission_type, make_items(3, mission_type))
    sim.client.clear(MissionType.FENCE)
    assert sim.autopilot.mission(MissionType.FENCE) == []
    assert sim.autopilot.mission(MissionType.RALLY) == make_items(3, MissionType.RALLY)
    assert sim.autopilot.mission(MissionType.MISSION) == make_items(3)


def test_clear_all_removes_every_type(make_sim):
    sim = make_sim(flavour="px4")
    for mission_type in (MissionType.MISSION, MissionType.FENCE, MissionType.RALLY):
        sim.autopilot.set_mission(mission_type, make_items(3, mission_type))
    sim.client.clear(MissionType.ALL)
    assert [sim.autopilot.mission(t) for t in (0, 1, 2)] == [[], [], []]


def test_clear_on_ardupilot_keeps_home(make_sim):
    sim = make_sim(flavour="ardupilot")
    sim.autopilot.set_mission(MissionType.MISSION, make_items(3))
    sim.client.clear()
    assert [item.seq for item in sim.client.download()] == [0]


def test_clear_resends_then_times_out(scripted):
    client, vehicle, _ = scripted(lambda msg, vehicle: None, timing=FIXED)
    with pytest.raises(TransferTimeout, match="clearing the fence failed"):
        client.clear(MissionType.FENCE)
    assert len(vehicle.of_type("MISSION_CLEAR_ALL")) == SENDS_IN_PATIENCE


def test_set_current_uses_mav_cmd_do_set_mission_current(make_sim):
    sim = make_sim()
    sim.autopilot.set_mission(MissionType.MISSION, make_items(5))
    assert sim.client.set_current(3) == "command"
    assert sim.autopilot.current_seq == 3


def test_set_current_falls_back_to_mission_set_current_on_older_firmware(make_sim):
    sim = make_sim(set_current_command=False)
    sim.autopilot.set_mission(MissionType.MISSION, make_items(5))
    assert sim.client.set_current(4) == "message"
    assert sim.autopilot.current_seq == 4


def test_set_current_by_command_only_fails_on_older_firmware(make_sim):
    sim = make_sim(set_current_command=False)
    sim.autopilot.set_mission(MissionType.MISSION, make_items(5))
    with pytest.raises(Unsupported, match="MAV_RESULT_UNSUPPORTED"):
        sim.client.set_current(1, method="command")


@pytest.mark.parametrize("method", ["command", "message"])
def test_set_current_past_the_end_raises_invalid_sequence(make_sim, method):
    sim = make_sim()
    sim.autopilot.set_mission(MissionType.MISSION, make_items(3))
    with pytest.raises(InvalidSequence, match="item 7"):
        sim.client.set_current(7, method=method)
    assert sim.autopilot.current_seq == 0


def test_set_current_rejects_a_bad_argument(make_sim):
    sim = make_sim()
    with pytest.raises(InvalidMission, match="seq must be"):
        sim.client.set_current(-1)
    with pytest.raises(InvalidMission, match="method must be"):
        sim.client.set_current(1, method="telepathy")


def test_set_current_resends_the_command_with_a_growing_confirmation(scripted):
    client, vehicle, _ = scripted(lambda msg, vehicle: None, timing=FIXED)
    with pytest.raises(TransferTimeout, match="COMMAND_LONG 224"):
        client.set_current(1)
    commands = vehicle.of_type("COMMAND_LONG")
    assert [c.confirmation for c in commands] == list(range(SENDS_IN_PATIENCE))
    assert {(c.command, c.param1) for c in commands} == {(224, 1.0)}  # seq 1 as float32: exact
