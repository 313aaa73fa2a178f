"""Download (mavlink.gcs.transfer.download), run on a transfer of a simulated link: what comes
back, what the vehicle is told at the end, what is asked again, ignored or refused."""

from __future__ import annotations

import dataclasses

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mavlink.errors import MissionResult, TransferCancelled, TransferDenied, TransferTimeout
from mavlink.gcs.transfer.download import download
from mavlink.mission.items import STORED_TYPES, MissionType
from mavlink.protocol.faults import Faults
from mavlink.protocol.timing import Timing

from .conftest import item_fields, make_items, scripted_link, transfer_on

FIXED = Timing(adaptive=False)
FUNCTION_SCOPED = [HealthCheck.function_scoped_fixture]


@settings(derandomize=True, deadline=None, max_examples=30, suppress_health_check=FUNCTION_SCOPED)
@given(
    mission_type=st.sampled_from(STORED_TYPES),
    count=st.integers(0, 15),
    loss=st.sampled_from([0.0, 0.1, 0.2]),
    seed=st.integers(0, 1_000),
)
def test_what_comes_back_is_what_the_vehicle_holds(make_sim, mission_type, count, loss, seed):
    lossy = Faults(drop=loss)
    sim = make_sim(flavour="px4", uplink=lossy, downlink=lossy, seed=seed)
    held = make_items(count, mission_type, variant=seed)
    sim.autopilot.set_mission(mission_type, held)
    transfer, _ = transfer_on(sim.gcs)
    calls: list[tuple[int, int]] = []
    assert download(transfer, mission_type, lambda *call: calls.append(call)) == held
    assert calls == [(k, count) for k in range(count + 1)]  # from the count on, item by item


def answering(count: int, *, mission_type: int = 0, legacy: bool = False):
    """A vehicle script that holds ``count`` items and answers every request once."""
    items = make_items(count, mission_type)

    def script(msg, vehicle):
        kind = msg.get_type()
        if kind == "MISSION_REQUEST_LIST":
            vehicle.send(vehicle.mav.mission_count_encode(255, 190, count, mission_type))
        elif kind == "MISSION_REQUEST_INT":
            fields = item_fields(items[msg.seq])
            if legacy:
                fields |= {"x": items[msg.seq].lat_deg, "y": items[msg.seq].lon_deg}
                vehicle.send(vehicle.mav.mission_item_encode(255, 190, **fields))
            else:
                vehicle.send(vehicle.mav.mission_item_int_encode(255, 190, **fields))

    return script, items


@pytest.mark.parametrize("legacy", [False, True])
def test_the_vehicle_is_told_with_an_accepted_ack(legacy: bool) -> None:
    script, items = answering(3, legacy=legacy)
    gcs, vehicle, clock = scripted_link(script)
    transfer, _ = transfer_on(gcs, FIXED)
    got = download(transfer, MissionType.MISSION, None)
    if legacy:  # degrees in a float32 hold 7 digits: the position comes back within 1e-5 degree
        pairs = list(zip(got, items, strict=True))
        assert all(abs(a.x - b.x) <= 100 and abs(a.y - b.y) <= 100 for a, b in pairs)
        got = [dataclasses.replace(a, x=b.x, y=b.y) for a, b in pairs]
    assert got == items
    clock.advance(0.1)
    assert [(a.type, a.mission_type) for a in vehicle.of_type("MISSION_ACK")] == [(0, 0)]


def test_another_mission_types_answers_are_ignored() -> None:
    def script(msg, vehicle):
        if msg.get_type() == "MISSION_REQUEST_LIST":
            vehicle.send(vehicle.mav.mission_count_encode(255, 190, 9, MissionType.FENCE))
            vehicle.send(vehicle.mav.mission_count_encode(255, 190, 0, MissionType.RALLY))

    gcs, _, _ = scripted_link(script)
    transfer, _ = transfer_on(gcs, FIXED)
    assert download(transfer, MissionType.RALLY, None) == []


@pytest.mark.parametrize(
    ("result", "error", "message"),
    [
        (
            MissionResult.DENIED,
            TransferDenied,
            "the autopilot refused the download of the fence: MAV_MISSION_DENIED (14)",
        ),
        (
            MissionResult.OPERATION_CANCELLED,
            TransferTimeout,
            "the autopilot gave up the download of the fence "
            "(MAV_MISSION_OPERATION_CANCELLED (15))",
        ),
    ],
)
def test_an_error_ack_ends_the_download(result: int, error: type, message: str) -> None:
    def script(msg, vehicle):
        if msg.get_type() == "MISSION_REQUEST_LIST":
            vehicle.ack(result, MissionType.FENCE)

    gcs, _, _ = scripted_link(script)
    transfer, _ = transfer_on(gcs, FIXED)
    with pytest.raises(error) as caught:
        download(transfer, MissionType.FENCE, None)
    assert str(caught.value) == message
    assert caught.value.result == result


def test_a_silent_vehicle_is_a_timeout_naming_what_went_unanswered() -> None:
    script, _ = answering(4)

    def lose_item_2(msg, vehicle):
        if not (msg.get_type() == "MISSION_REQUEST_INT" and msg.seq == 2):
            script(msg, vehicle)

    gcs, vehicle, _ = scripted_link(lose_item_2)
    transfer, _ = transfer_on(gcs, FIXED)
    with pytest.raises(TransferTimeout) as caught:
        download(transfer, MissionType.MISSION, None)
    assert str(caught.value).startswith(
        "download of the mission failed: no answer to the request for item 2 of 4 "
    )
    requests = [m.seq for m in vehicle.of_type("MISSION_REQUEST_INT")]
    assert requests[:2] == [0, 1]
    assert set(requests[2:]) == {2}  # asked again on its timer, every item_timeout
    assert len(requests[2:]) == FIXED.patience / FIXED.item_timeout


def test_a_cancelled_download_tells_the_vehicle_unless_it_must_run_to_its_end() -> None:
    script, items = answering(3)
    gcs, vehicle, clock = scripted_link(script)
    transfer, cancel = transfer_on(gcs, FIXED)
    cancel.set()
    assert download(transfer, MissionType.MISSION, None, cancellable=False) == items
    with pytest.raises(TransferCancelled, match=r"^download of the mission after 0 of None items"):
        download(transfer, MissionType.MISSION, None)
    clock.advance(0.1)
    assert vehicle.of_type("MISSION_ACK")[-1].type == MissionResult.OPERATION_CANCELLED
