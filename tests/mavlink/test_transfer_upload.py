"""Upload (mavlink.gcs.transfer.upload), run on a transfer of a simulated link: what the vehicle
ends up holding, what the ground station answers and refuses, and how a lost final ACK is
settled by a read-back; and plan_differences, the read-back's comparison."""

from __future__ import annotations

import dataclasses

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pymavlink.dialects.v20 import common

from mavlink.errors import (
    MissionResult,
    NoSpace,
    ProtocolError,
    TransferCancelled,
    TransferTimeout,
)
from mavlink.gcs.transfer.upload import plan_differences, upload
from mavlink.mission.items import STORED_TYPES, MissionItem, MissionType
from mavlink.mock.mission_server import mission_commands
from mavlink.protocol.faults import Faults
from mavlink.protocol.timing import Timing

from .conftest import make_items, scripted_link, sendable_items, transfer_on

ACCEPTED = MissionResult.ACCEPTED
FIXED = Timing(adaptive=False)


def numbered(items: list[MissionItem], mission_type: int) -> list[MissionItem]:
    return [
        dataclasses.replace(item, seq=seq, mission_type=mission_type)
        for seq, item in enumerate(items)
    ]


#: What PX4 (the mock's) stores of each type whatever its params: every flight-plan command in
#: frames 0, 2, 3 and 6; fence items in global frames that no check of PX4's looks into (an
#: exclusion circle, a return point: no vertex count, no inclusion zone to hold home); rally
#: points in global frames.
_AS_SENT = {
    MissionType.MISSION: (sorted(mission_commands(common)[MissionType.MISSION]), [0, 2, 3, 6]),
    MissionType.FENCE: ([5000, 5004], [0, 3, 6]),
    MissionType.RALLY: ([5100], [0, 3, 6]),
}


@st.composite
def missions(draw: st.DrawFn) -> tuple[list[MissionItem], MissionType]:
    """Up to 12 items of one mission type, each a command the mock (PX4's) stores as sent."""
    mission_type = draw(st.sampled_from(STORED_TYPES))
    stored, frames = _AS_SENT[mission_type]
    items = draw(st.lists(sendable_items(st.just(0), frames), max_size=12))
    commands = draw(st.lists(st.sampled_from(stored), min_size=len(items), max_size=len(items)))
    items = [dataclasses.replace(i, command=c) for i, c in zip(items, commands, strict=True)]
    return numbered(items, mission_type), mission_type


@settings(
    derandomize=True,
    deadline=None,
    max_examples=40,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(mission=missions())
def test_the_vehicle_holds_what_was_uploaded_bit_for_bit(make_sim, mission) -> None:
    items, mission_type = mission
    sim = make_sim(flavour="px4")
    transfer, _ = transfer_on(sim.gcs)
    calls: list[tuple[int, int]] = []
    assert upload(transfer, items, mission_type, lambda *call: calls.append(call)) is True
    assert sim.autopilot.mission(mission_type) == items
    assert calls == [(k, len(items)) for k in range(len(items))] + [(len(items), len(items))]
    assert transfer.resends == 0


def test_a_lost_final_ack_is_settled_by_reading_the_mission_back(make_sim) -> None:
    lose_acks = Faults(drop_when=lambda msg: msg.get_type() == "MISSION_ACK")
    sim = make_sim(downlink=lose_acks, flavour="px4")
    transfer, _ = transfer_on(sim.gcs)
    items = make_items(5)
    assert upload(transfer, items, MissionType.MISSION, None) is False  # done, not acknowledged
    assert sim.autopilot.mission() == items


def test_a_lost_final_ack_and_a_different_mission_held_is_a_timeout(make_sim) -> None:
    lose_acks = Faults(drop_when=lambda msg: msg.get_type() == "MISSION_ACK")
    sim = make_sim(downlink=lose_acks, flavour="px4", tamper=lambda _, stored: stored[:2])
    transfer, _ = transfer_on(sim.gcs)
    with pytest.raises(TransferTimeout) as caught:
        upload(transfer, make_items(5), MissionType.MISSION, None)
    assert "the autopilot holds a different mission of 2 items" in str(caught.value)
    assert caught.value.vehicle_mission == make_items(2)


def requests_then(answer: int, after: int, mission_type: int = 0):
    """A vehicle script: request items in order; after ``after`` items, ACK with ``answer``."""

    def script(msg, vehicle):
        if msg.get_type() == "MISSION_COUNT":
            vehicle.request(0, mission_type)
        elif msg.get_type() == "MISSION_ITEM_INT":
            if msg.seq + 1 == after:
                vehicle.ack(answer, mission_type)
            else:
                vehicle.request(msg.seq + 1, mission_type)

    return script


def test_an_accepted_ack_before_the_last_item_breaks_the_protocol() -> None:
    gcs, _, _ = scripted_link(requests_then(ACCEPTED, after=2))
    transfer, _ = transfer_on(gcs, FIXED)
    with pytest.raises(ProtocolError) as caught:
        upload(transfer, make_items(4), MissionType.MISSION, None)
    assert str(caught.value) == (
        "the autopilot acknowledged the upload (ACCEPTED) after only 2 of 4 mission items were sent"
    )


def test_an_error_ack_is_the_typed_refusal() -> None:
    gcs, _, _ = scripted_link(requests_then(MissionResult.NO_SPACE, 1, MissionType.FENCE))
    transfer, _ = transfer_on(gcs, FIXED)
    with pytest.raises(NoSpace) as caught:
        upload(transfer, make_items(3, MissionType.FENCE), MissionType.FENCE, None)
    assert str(caught.value) == (
        "the autopilot refused the upload of 3 fence items: MAV_MISSION_NO_SPACE (4)"
    )


def test_a_request_ahead_or_past_the_end_is_ignored() -> None:
    def script(msg, vehicle):
        if msg.get_type() == "MISSION_COUNT":
            vehicle.request(5)  # past the end
            vehicle.request(1)  # ahead of what was sent
            vehicle.request(0)
        elif msg.get_type() == "MISSION_ITEM_INT":
            vehicle.request(1) if msg.seq == 0 else vehicle.ack(ACCEPTED)

    gcs, vehicle, _ = scripted_link(script)
    transfer, _ = transfer_on(gcs, FIXED)
    assert upload(transfer, make_items(2), MissionType.MISSION, None) is True
    assert [msg.seq for msg in vehicle.of_type("MISSION_ITEM_INT")] == [0, 1]


def test_a_progress_that_raises_ends_the_upload_and_tells_the_vehicle() -> None:
    gcs, vehicle, clock = scripted_link(requests_then(ACCEPTED, after=3))
    transfer, _ = transfer_on(gcs, FIXED)

    def progress(done: int, total: int) -> None:
        if done == 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        upload(transfer, make_items(3), MissionType.MISSION, progress)
    clock.advance(0.1)
    assert [ack.type for ack in vehicle.of_type("MISSION_ACK")] == [
        MissionResult.OPERATION_CANCELLED
    ]


def test_a_cancel_before_the_last_item_is_sent_stops_the_upload() -> None:
    gcs, vehicle, clock = scripted_link(requests_then(ACCEPTED, after=3))
    transfer, cancel = transfer_on(gcs, FIXED)

    def progress(done: int, total: int) -> None:
        if done == 1:
            cancel.set()

    with pytest.raises(TransferCancelled) as caught:
        upload(transfer, make_items(3), MissionType.MISSION, progress)
    assert str(caught.value) == (
        "upload of 3 mission items, after 1 were sent, cancelled "
        "(MISSION_ACK OPERATION_CANCELLED sent)"
    )
    clock.advance(0.1)
    assert len(vehicle.of_type("MISSION_ITEM_INT")) == 1


class TestPlanDifferences:
    @settings(derandomize=True, deadline=None, max_examples=100)
    @given(items=st.lists(sendable_items(st.just(0), [0, 3]), max_size=6), data=st.data())
    def test_the_current_flag_is_no_part_of_the_plan(self, items, data) -> None:
        sent = numbered(items, 0)
        held = [dataclasses.replace(item, current=data.draw(st.integers(0, 1))) for item in sent]
        assert plan_differences(sent, held) == []

    def test_each_differing_item_is_named_with_both_sides(self) -> None:
        sent = make_items(3)
        held = [sent[0], dataclasses.replace(sent[1], z=99.0)]
        assert plan_differences(sent, held) == [(1, sent[1], held[1]), (2, sent[2], None)]
        assert plan_differences(held, sent) == [(1, held[1], sent[1]), (2, None, sent[2])]
