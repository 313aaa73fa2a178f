"""The small exchanges (mavlink.gcs.transfer.commands), run on a transfer of a simulated link:
clear, the current item, a command and its progress, the vehicle's heartbeat and version."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mavlink.errors import InvalidSequence, LinkError, MissionResult, TransferDenied
from mavlink.gcs.transfer import commands
from mavlink.mission.items import STORED_TYPES, MissionType
from mavlink.protocol.link import mavlink
from mavlink.protocol.timing import Timing

from .conftest import make_items, scripted_link, transfer_on

FIXED = Timing(adaptive=False)


@settings(
    derandomize=True,
    deadline=None,
    max_examples=20,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(cleared=st.sampled_from([*STORED_TYPES, MissionType.ALL]))
def test_clear_empties_one_type_or_all_and_keeps_the_rest(make_sim, cleared) -> None:
    sim = make_sim(flavour="px4")
    for mission_type in STORED_TYPES:
        sim.autopilot.set_mission(mission_type, make_items(2, mission_type))
    transfer, _ = transfer_on(sim.gcs)
    commands.clear(transfer, cleared)
    for mission_type in STORED_TYPES:
        gone = cleared in (mission_type, MissionType.ALL)
        assert sim.autopilot.mission(mission_type) == ([] if gone else make_items(2, mission_type))


def test_a_refused_clear_is_the_typed_refusal() -> None:
    gcs, _, _ = scripted_link(lambda msg, vehicle: vehicle.ack(MissionResult.DENIED, 1))
    transfer, _ = transfer_on(gcs, FIXED)
    with pytest.raises(TransferDenied) as caught:
        commands.clear(transfer, MissionType.FENCE)
    assert str(caught.value) == "the autopilot refused to clear the fence: MAV_MISSION_DENIED (14)"


@pytest.mark.parametrize(
    ("set_current_command", "method", "way"),
    [(True, "auto", "command"), (False, "auto", "message"), (True, "message", "message")],
)
def test_set_current_says_the_way_that_worked(make_sim, set_current_command, method, way) -> None:
    sim = make_sim(set_current_command=set_current_command)
    sim.autopilot.set_mission(MissionType.MISSION, make_items(4))
    transfer, _ = transfer_on(sim.gcs)
    assert commands.set_current(transfer, 2, method) == way
    assert sim.autopilot.current_seq == 2


def test_a_vehicle_that_cannot_set_the_item_says_why() -> None:
    def script(msg, vehicle):
        if msg.get_type() == "MISSION_SET_CURRENT":
            vehicle.send(vehicle.mav.statustext_encode(3, b"Mission: no item 9"))

    gcs, _, _ = scripted_link(script)
    transfer, _ = transfer_on(gcs, FIXED)
    with pytest.raises(InvalidSequence) as caught:
        commands.set_current(transfer, 9, "message")
    assert str(caught.value) == (
        "the autopilot refused to make item 9 current; it said: 'Mission: no item 9'"
    )


def test_a_command_in_progress_is_waited_for_to_its_result() -> None:
    def script(msg, vehicle):
        if msg.get_type() == "COMMAND_LONG":
            for result in (mavlink.MAV_RESULT_IN_PROGRESS, mavlink.MAV_RESULT_DENIED):
                vehicle.send(vehicle.mav.command_ack_encode(msg.command, result))

    gcs, vehicle, _ = scripted_link(script)
    transfer, _ = transfer_on(gcs, FIXED)
    assert commands.command(transfer, 31_000, 1.5) == mavlink.MAV_RESULT_DENIED
    (sent,) = vehicle.of_type("COMMAND_LONG")
    assert (sent.param1, sent.param2, sent.param7, sent.confirmation) == (1.5, 0.0, 0.0, 0)


def test_the_vehicles_heartbeat_and_version(make_sim) -> None:
    sim = make_sim(flavour="px4")
    transfer, _ = transfer_on(sim.gcs)
    heartbeat = commands.wait_for_heartbeat(transfer, 2.0)
    assert heartbeat.autopilot == mavlink.MAV_AUTOPILOT_PX4
    version = commands.autopilot_version(transfer)
    assert version.capabilities & mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT


def test_a_silent_vehicle_has_no_heartbeat_and_no_version() -> None:
    gcs, _, clock = scripted_link(lambda msg, vehicle: None)
    transfer, _ = transfer_on(gcs, FIXED)
    with pytest.raises(LinkError) as caught:
        commands.wait_for_heartbeat(transfer, 2.0)
    assert str(caught.value) == f"no heartbeat from system 1 component 1 on {gcs.url} within 2.0 s"
    assert commands.autopilot_version(transfer) is None  # optional: no answer is no version
    assert clock.monotonic() == pytest.approx(2.0 + FIXED.patience)


def test_a_vehicle_that_refuses_the_request_has_no_version() -> None:
    def script(msg, vehicle):
        if msg.get_type() == "COMMAND_LONG":
            vehicle.send(
                vehicle.mav.command_ack_encode(msg.command, mavlink.MAV_RESULT_UNSUPPORTED)
            )

    gcs, _, _ = scripted_link(script)
    transfer, _ = transfer_on(gcs, FIXED)
    assert commands.autopilot_version(transfer) is None
