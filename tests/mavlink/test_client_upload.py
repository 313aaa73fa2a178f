"""Uploads, over the simulated link: what the client sends, answers, ignores and reports."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from mavlink.errors import (
    InvalidMission,
    InvalidParam,
    InvalidSequence,
    LinkBusy,
    MissionRejected,
    MissionResult,
    NoSpace,
    ProtocolError,
    TransferCancelled,
    TransferDenied,
    TransferTimeout,
    Unsupported,
    UnsupportedFrame,
    VerificationFailed,
)
from mavlink.mission.items import MissionItem, MissionType
from mavlink.protocol.faults import Faults
from mavlink.protocol.timing import Timing

from .conftest import CLOCK_TOLERANCE_S, PREVIOUS, item_fields, make_items, refused_upload

# Missions compare exactly (==) here: a MissionItem holds lat/lon as the wire's int32 and params
# and z as the float32 it carries, so a transfer must give them back bit for bit.

ACCEPTED = MissionResult.ACCEPTED
FIXED = Timing(adaptive=False)  # the devguide's schedule, to count resends exactly
#: An unanswered message goes out every FIXED.timeout (1.5 s) until the vehicle has said nothing
#: for FIXED.patience (5 s): at 0, 1.5, 3 and 4.5 s.
SENDS_IN_PATIENCE = math.ceil(FIXED.patience / FIXED.timeout)


def answer_in_order(n: int):
    """A vehicle script: request 0..n-1 one by one, then ACCEPTED."""

    def script(msg, vehicle):
        if msg.get_type() == "MISSION_COUNT":
            vehicle.request(0)
        elif msg.get_type() == "MISSION_ITEM_INT":
            if msg.seq + 1 < n:
                vehicle.request(msg.seq + 1)
            else:
                vehicle.ack(ACCEPTED)

    return script


@pytest.mark.parametrize(
    "mission_type", [MissionType.MISSION, MissionType.FENCE, MissionType.RALLY]
)
def test_upload_round_trips_each_mission_type(make_sim, mission_type):
    sim = make_sim()
    mission = make_items(12, mission_type)
    report = sim.client.upload(mission, mission_type)
    assert report.verified is True
    assert report.acknowledged is True
    assert (report.items, report.retries, report.mission_type) == (12, 0, mission_type)
    assert report.target == sim.gcs.url
    assert sim.autopilot.mission(mission_type) == mission
    assert sim.client.download(mission_type) == mission


def test_each_mission_type_is_stored_apart(make_sim):
    sim = make_sim(flavour="px4")
    fence, rally = make_items(4, MissionType.FENCE), make_items(3, MissionType.RALLY)
    sim.client.upload(fence, MissionType.FENCE)
    sim.client.upload(rally, MissionType.RALLY)
    assert sim.autopilot.mission(MissionType.MISSION) == []
    assert sim.autopilot.mission(MissionType.FENCE) == fence
    assert sim.autopilot.mission(MissionType.RALLY) == rally


def test_upload_duration_counts_every_round_trip_of_upload_and_read_back(make_sim):
    delay, n = 0.01, 5
    sim = make_sim(uplink=Faults(delay=delay), downlink=Faults(delay=delay))
    report = sim.client.upload(make_items(n))
    # COUNT + n items each wait one round trip; the read-back likewise (REQUEST_LIST + n)
    assert report.duration_s == pytest.approx(2 * (n + 1) * 2 * delay, abs=CLOCK_TOLERANCE_S)


def test_upload_reports_progress_as_the_vehicle_confirms_items(make_sim):
    sim = make_sim()
    calls = []
    sim.client.upload(make_items(4), progress=lambda done, total: calls.append((done, total)))
    assert calls == [(0, 4), (1, 4), (2, 4), (3, 4), (4, 4)]


def test_upload_of_no_items_clears_the_vehicles_mission(make_sim):
    sim = make_sim(flavour="px4")
    sim.autopilot.set_mission(MissionType.MISSION, make_items(3))
    report = sim.client.upload([])
    assert (report.items, report.verified) == (0, True)
    assert sim.autopilot.mission() == []


def test_upload_answers_a_repeated_request_again(scripted):
    sequence = iter([0, 1, 1, 2])

    def script(msg, vehicle):
        if msg.get_type() in ("MISSION_COUNT", "MISSION_ITEM_INT"):
            seq = next(sequence, None)
            vehicle.request(seq) if seq is not None else vehicle.ack(ACCEPTED)

    client, vehicle, _ = scripted(script)
    report = client.upload(make_items(3), verify=False)
    assert [m.seq for m in vehicle.of_type("MISSION_ITEM_INT")] == [0, 1, 1, 2]
    assert report.retries == 1


def test_upload_answers_the_legacy_mission_request_with_mission_item_int(scripted):
    def script(msg, vehicle):
        if msg.get_type() == "MISSION_COUNT":
            vehicle.send(vehicle.mav.mission_request_encode(255, 190, 0, 0))
        elif msg.get_type() == "MISSION_ITEM_INT":
            vehicle.ack(ACCEPTED)

    client, vehicle, _ = scripted(script)
    client.upload(make_items(1), verify=False)
    assert [m.get_type() for m in vehicle.received] == ["MISSION_COUNT", "MISSION_ITEM_INT"]


def test_upload_ignores_a_request_ahead_of_the_next_item(scripted):
    def script(msg, vehicle):
        if msg.get_type() == "MISSION_COUNT":
            vehicle.request(2)  # ahead: ignored, as MAVSDK does
            vehicle.request(0)
        else:
            answer_in_order(3)(msg, vehicle)

    client, vehicle, _ = scripted(script)
    report = client.upload(make_items(3), verify=False)
    assert [m.seq for m in vehicle.of_type("MISSION_ITEM_INT")] == [0, 1, 2]
    assert report.retries == 0


def test_upload_ignores_a_request_past_the_end(scripted):
    def script(msg, vehicle):
        if msg.get_type() == "MISSION_COUNT":
            vehicle.request(7)
        answer_in_order(2)(msg, vehicle)

    client, vehicle, _ = scripted(script)
    client.upload(make_items(2), verify=False)
    assert [m.seq for m in vehicle.of_type("MISSION_ITEM_INT")] == [0, 1]


def test_upload_treats_an_early_accepted_ack_as_a_protocol_error(scripted):
    def script(msg, vehicle):
        if msg.get_type() == "MISSION_COUNT":
            vehicle.request(0)
        elif msg.get_type() == "MISSION_ITEM_INT":
            vehicle.ack(ACCEPTED)  # after 1 of 3

    client, _, _ = scripted(script)
    with pytest.raises(ProtocolError, match="after only 1 of 3"):
        client.upload(make_items(3))


def test_upload_ignores_a_late_accepted_ack_before_any_request(scripted):
    def script(msg, vehicle):
        if msg.get_type() == "MISSION_COUNT":
            vehicle.ack(ACCEPTED)  # a duplicate from an earlier upload, arriving late
            vehicle.request(0)
        else:
            answer_in_order(2)(msg, vehicle)

    client, _, _ = scripted(script)
    assert client.upload(make_items(2), verify=False).acknowledged


@pytest.mark.parametrize(
    ("result", "error"),
    [
        (MissionResult.NO_SPACE, NoSpace),
        (MissionResult.DENIED, TransferDenied),
        (MissionResult.UNSUPPORTED_FRAME, UnsupportedFrame),
        (MissionResult.UNSUPPORTED, Unsupported),
        (MissionResult.INVALID_SEQUENCE, InvalidSequence),
        (MissionResult.INVALID, InvalidParam),
        (MissionResult.INVALID_PARAM3, InvalidParam),
        (MissionResult.ERROR, MissionRejected),
    ],
)
def test_upload_maps_each_error_ack_to_its_exception(scripted, result, error):
    client, _, _ = scripted(lambda msg, vehicle: vehicle.ack(result))
    with pytest.raises(error) as caught:
        client.upload(make_items(2))
    assert caught.value.result == result
    assert f"MAV_MISSION_{result.name} ({int(result)})" in str(caught.value)


def test_an_ack_for_another_mission_type_is_not_ours(scripted):
    def script(msg, vehicle):
        if msg.get_type() == "MISSION_COUNT":
            vehicle.ack(MissionResult.DENIED, mission_type=MissionType.RALLY)
            vehicle.request(0)
        else:
            answer_in_order(1)(msg, vehicle)

    client, _, _ = scripted(script)
    assert client.upload(make_items(1), verify=False).acknowledged


def test_upload_beyond_capacity_raises_no_space_with_the_vehicles_reason(make_sim):
    sim = make_sim(capacity=10)
    previous = make_items(3, variant=1)
    sim.autopilot.set_mission(MissionType.MISSION, previous)
    with pytest.raises(NoSpace, match=r"11 mission items: MAV_MISSION_NO_SPACE \(4\)") as caught:
        sim.client.upload(make_items(11))
    assert "capacity 10" in str(caught.value)
    assert caught.value.result == MissionResult.NO_SPACE
    assert sim.autopilot.mission() == previous


def test_upload_with_an_unsupported_frame_is_refused_and_changes_nothing(make_sim):
    sim = make_sim()
    mission = make_items(3)
    mission[2] = dataclasses.replace(mission[2], frame=1)  # MAV_FRAME_LOCAL_NED
    refused_upload(sim, mission, UnsupportedFrame, "item 2: frame 1")


def test_upload_with_an_unsupported_command_is_refused(make_sim):
    sim = make_sim()
    mission = make_items(2)
    mission[1] = dataclasses.replace(mission[1], command=31000)  # MAV_CMD_WAYPOINT_USER_1
    with pytest.raises(Unsupported, match="command 31000"):
        sim.client.upload(mission)


def test_upload_resends_count_then_times_out(scripted):
    client, vehicle, clock = scripted(lambda msg, vehicle: None, timing=FIXED)
    with pytest.raises(TransferTimeout, match="no answer to MISSION_COUNT"):
        client.upload(make_items(2))
    assert len(vehicle.of_type("MISSION_COUNT")) == SENDS_IN_PATIENCE
    # given up when the silence reached the patience, not at the next resend (6 s)
    assert clock.monotonic() == pytest.approx(FIXED.patience, abs=CLOCK_TOLERANCE_S)


def test_upload_prompts_a_silent_vehicle_with_its_last_item_then_times_out(scripted):
    def script(msg, vehicle):
        if msg.get_type() == "MISSION_COUNT":
            vehicle.request(0)  # and then nothing more

    client, vehicle, clock = scripted(script, timing=FIXED)
    with pytest.raises(TransferTimeout, match="after 1 were sent"):
        client.upload(make_items(3))
    assert [m.seq for m in vehicle.of_type("MISSION_ITEM_INT")] == [0] * SENDS_IN_PATIENCE
    # the silence began with the vehicle's request for item 0, at once
    assert clock.monotonic() == pytest.approx(FIXED.patience, abs=CLOCK_TOLERANCE_S)


def drop_acks(count: int | None):
    """A fault that loses the first ``count`` MISSION_ACKs (all of them for ``None``)."""
    lost = []

    def rule(msg) -> bool:
        if msg.get_type() != "MISSION_ACK" or (count is not None and len(lost) >= count):
            return False
        lost.append(msg)
        return True

    return rule


def test_a_lost_final_ack_is_recovered_by_repeating_the_last_item(make_sim):
    sim = make_sim(downlink=Faults(drop_when=drop_acks(1)))
    mission = make_items(5)
    report = sim.client.upload(mission)
    assert report.acknowledged is True  # the mock acknowledged the repeated last item
    assert report.retries == 1
    assert report.verified is True
    assert sim.autopilot.mission() == mission


def test_when_no_ack_ever_arrives_a_download_shows_the_new_mission_was_taken(make_sim):
    sim = make_sim(downlink=Faults(drop_when=drop_acks(None)))
    mission = make_items(5)
    report = sim.client.upload(mission)
    assert report.acknowledged is False
    assert report.verified is True
    assert sim.autopilot.mission() == mission


def test_when_no_ack_arrives_and_the_vehicle_kept_its_mission_the_upload_times_out(make_sim):
    def last_item(msg) -> bool:
        return msg.get_type() == "MISSION_ITEM_INT" and msg.seq == 4

    sim = make_sim(uplink=Faults(drop_when=last_item), downlink=Faults(drop_when=drop_acks(None)))
    error = refused_upload(sim, make_items(5), TransferTimeout, "holds a different mission of 2")
    assert error.vehicle_mission == PREVIOUS


def serve_download(msg, vehicle, stored: list) -> None:
    """A scripted vehicle's answer to a download: the ``stored`` items."""
    if msg.get_type() == "MISSION_REQUEST_LIST":
        vehicle.send(vehicle.mav.mission_count_encode(255, 190, len(stored), 0))
    elif msg.get_type() == "MISSION_REQUEST_INT":
        vehicle.send(vehicle.mav.mission_item_int_encode(255, 190, **item_fields(stored[msg.seq])))


@pytest.mark.parametrize(
    ("answer", "at_once"),
    [
        # its ACCEPTED is lost, and it calls the repeated last item a stray
        (MissionResult.ERROR, False),
        # its ACCEPTED is lost, and then it answers a late duplicate of item 0
        (MissionResult.OPERATION_CANCELLED, True),
    ],
)
def test_an_error_answering_the_last_item_is_settled_by_a_download(scripted, answer, at_once):
    mission = make_items(2)
    stored = []

    def script(msg, vehicle):
        kind = msg.get_type()
        if kind == "MISSION_COUNT":
            vehicle.request(0)
        elif kind == "MISSION_ITEM_INT" and msg.seq == 0:
            vehicle.request(1)
        elif kind == "MISSION_ITEM_INT":
            taken_before, stored[:] = bool(stored), mission  # the vehicle takes the mission
            if at_once or taken_before:
                vehicle.ack(answer)
        else:
            serve_download(msg, vehicle, stored)

    client, _, _ = scripted(script)
    report = client.upload(mission)
    assert (report.acknowledged, report.verified) == (False, True)


def test_the_vehicle_giving_up_mid_upload_is_a_timeout_and_changes_nothing(make_sim):
    def third_item(msg) -> bool:
        return msg.get_type() == "MISSION_ITEM_INT" and msg.seq == 2

    sim = make_sim(uplink=Faults(drop_when=third_item))
    error = refused_upload(sim, make_items(6), TransferTimeout, "gave up the upload")
    assert error.result == MissionResult.OPERATION_CANCELLED
    assert sim.autopilot.events[-1][0] == "upload-abandoned"


def test_cancel_before_the_last_item_leaves_the_previous_mission(make_sim):
    sim = make_sim()

    def progress(done, total):
        if done == 2:
            sim.client.cancel()

    error = refused_upload(
        sim, make_items(5), TransferCancelled, "after 2 were sent", progress=progress
    )
    assert error.result == MissionResult.OPERATION_CANCELLED
    sim.clock.advance(0.1)  # let the cancel reach the vehicle
    assert sim.autopilot.events[-1][0] == "upload-cancelled"
    assert sim.autopilot.mission() == PREVIOUS


def test_cancel_after_the_last_item_was_sent_lets_the_upload_finish(make_sim):
    sim = make_sim(downlink=Faults(drop_when=drop_acks(1)))
    mission = make_items(3)

    def progress(done, total):
        if done == total - 1:  # the last item goes out next; cancel while its ACK is awaited
            sim.clock.call_later(0.001, sim.client.cancel)

    report = sim.client.upload(mission, progress=progress)
    assert report.verified is True
    assert sim.autopilot.mission() == mission


def test_cancel_with_no_transfer_running_does_nothing(make_sim):
    sim = make_sim()
    sim.client.cancel()
    assert sim.client.upload(make_items(2)).verified is True


def test_verify_catches_a_vehicle_that_stores_something_else(make_sim):
    def round_altitude(mission_type, stored: list[MissionItem]) -> list[MissionItem]:
        stored[1] = dataclasses.replace(stored[1], z=round(stored[1].z))
        return stored

    sim = make_sim(tamper=round_altitude)
    mission = make_items(3)
    mission[1] = dataclasses.replace(mission[1], z=30.4)
    with pytest.raises(VerificationFailed, match="1 differ when read back") as caught:
        sim.client.upload(mission)
    assert caught.value.report.verified is False
    [(seq, sent, stored)] = caught.value.differences
    # Exact: an item holds z as the float32 the wire carries (30.4 rounded to float32 once), and
    # the tampering vehicle stored the whole number 30.
    assert (seq, sent.z, stored.z) == (1, float(np.float32(30.4)), 30.0)


def test_without_verify_the_report_says_unchecked(make_sim):
    sim = make_sim(tamper=lambda mission_type, stored: stored[:1])
    report = sim.client.upload(make_items(3), verify=False)
    assert report.verified is None


def test_verify_ignores_the_current_flag_which_is_vehicle_state(make_sim):
    sim = make_sim()
    mission = [dataclasses.replace(item, current=0) for item in make_items(3)]
    assert sim.client.upload(mission).verified is True


def test_a_second_transfer_with_blocking_false_raises_link_busy(make_sim):
    sim = make_sim()
    refused = []

    def progress(done, total):
        if done == 1:
            with pytest.raises(LinkBusy, match="in progress") as caught:
                sim.client.download(blocking=False)
            refused.append(caught.value)

    sim.client.upload(make_items(3), progress=progress)
    assert len(refused) == 1


@pytest.mark.parametrize(
    ("mission", "mission_type", "field"),
    [
        ([make_items(2)[1]], MissionType.MISSION, "items[0].seq"),
        (make_items(2, MissionType.FENCE), MissionType.MISSION, "items[0].mission_type"),
        (make_items(2), MissionType.ALL, "mission_type"),
        (make_items(2), 7, "mission_type"),
        ([("not", "an", "item")], MissionType.MISSION, "items[0]"),
    ],
)
def test_upload_rejects_inconsistent_items_naming_the_field(make_sim, mission, mission_type, field):
    sim = make_sim()
    with pytest.raises(InvalidMission) as caught:
        sim.client.upload(mission, mission_type)
    assert caught.value.field == field
    assert str(caught.value).startswith(field.split("[")[0])
    assert isinstance(caught.value, ValueError)


def test_a_mission_that_cannot_be_read_back_is_reported_unverified(make_sim):
    def counts(msg) -> bool:
        return msg.get_type() == "MISSION_COUNT"  # every download is left unanswered

    sim = make_sim(downlink=Faults(drop_when=counts), timing=Timing(timeout=0.1))
    mission = make_items(3)
    with pytest.raises(
        VerificationFailed, match="reading it back to verify failed twice"
    ) as caught:
        sim.client.upload(mission)
    assert isinstance(caught.value.__cause__, TransferTimeout)
    assert (caught.value.report.verified, caught.value.report.acknowledged) == (None, True)
    assert sim.autopilot.mission() == mission  # the vehicle did accept it


def test_a_progress_callback_that_raises_cancels_the_upload(make_sim):
    sim = make_sim()

    def progress(done, total):
        if done == 1:
            raise KeyboardInterrupt

    refused_upload(sim, make_items(4), KeyboardInterrupt, progress=progress)
    sim.clock.advance(0.1)
    assert sim.autopilot.events[-1][0] == "upload-cancelled"
    assert sim.autopilot.mission() == PREVIOUS
