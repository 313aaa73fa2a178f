"""A transfer's hold on the link (mavlink.gcs.transfer.exchange): which messages it takes, the
heartbeat it keeps, the cancel it notices, the resends on its timer and the words of its errors."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mavlink.errors import MissionResult, TransferCancelled, TransferTimeout
from mavlink.gcs.transfer.exchange import CancelRequested, Transfer
from mavlink.protocol.clock import FakeClock
from mavlink.protocol.link import configure_signing
from mavlink.protocol.memory_link import MemoryLink, memory_link_pair
from mavlink.protocol.timing import Retransmission, Timing

from .conftest import CLOCK_TOLERANCE_S, transfer_on

FIXED = Timing(adaptive=False)


def link_pair() -> tuple[MemoryLink, MemoryLink, list, FakeClock]:
    """The ground station's end, the vehicle's end, every message the vehicle receives, and
    the clock."""
    clock = FakeClock()
    gcs, vehicle = memory_link_pair(clock)
    received: list = []
    vehicle.on_message = received.append
    return gcs, vehicle, received, clock


def of_type(received: list, name: str) -> list:
    return [msg for msg in received if msg.get_type() == name]


def started(transfer: Transfer, base: float = 1.0) -> Retransmission:
    """A wait of ``base`` seconds at most, begun now."""
    waiter = transfer.new_wait(base, adaptive=False)
    waiter.sent()
    return waiter


def test_a_wait_takes_only_the_targets_messages_to_this_station() -> None:
    gcs, vehicle, _, _ = link_pair()
    transfer, _ = transfer_on(gcs, FIXED)
    vehicle.mav.srcSystem = 2  # another vehicle on the same link
    vehicle.send(vehicle.mav.mission_count_encode(255, 190, 7, 0))
    vehicle.mav.srcSystem = 1
    vehicle.send(vehicle.mav.mission_count_encode(254, 190, 8, 0))  # to another station
    vehicle.send(vehicle.mav.mission_count_encode(255, 190, 9, 0))
    msg = transfer.wait(started(transfer))
    assert (msg.get_type(), msg.count) == ("MISSION_COUNT", 9)


def test_a_wait_tells_a_lost_frame_from_the_vehicle() -> None:
    gcs, vehicle, _, _ = link_pair()
    transfer, _ = transfer_on(gcs, FIXED)
    for seq in range(3):
        if seq == 2:
            vehicle.mav.seq += 1  # the frame in between is lost on the air
        vehicle.send(vehicle.mav.mission_count_encode(255, 190, seq, 0))
    in_order = []
    for _ in range(3):
        transfer.wait(started(transfer))
        in_order.append(transfer.in_order)
    assert in_order == [False, True, False]  # the first has nothing before it


def test_a_station_heartbeat_goes_out_once_a_second_while_it_waits() -> None:
    gcs, _, received, clock = link_pair()
    transfer, _ = transfer_on(gcs, FIXED)
    assert transfer.wait(started(transfer, 3.5)) is None
    assert clock.monotonic() == pytest.approx(3.5, abs=CLOCK_TOLERANCE_S)
    assert len(of_type(received, "HEARTBEAT")) == 4  # at 0, 1, 2 and 3 s


def test_a_cancel_is_noticed_only_where_the_operation_allows_it() -> None:
    gcs, _, _, _ = link_pair()
    transfer, cancel = transfer_on(gcs, FIXED)
    cancel.set()
    assert transfer.cancel_requested
    with pytest.raises(CancelRequested):
        transfer.wait(started(transfer))
    assert transfer.wait(started(transfer), cancellable=False) is None


@settings(derandomize=True, deadline=None, max_examples=40)
@given(
    timeout=st.floats(0.05, 2.0),
    patience=st.floats(0.5, 8.0),
)
def test_next_reply_resends_on_its_timer_until_the_patience_is_out(
    timeout: float, patience: float
) -> None:
    gcs, _, received, clock = link_pair()
    timing = Timing(timeout=timeout, patience=patience, adaptive=False)
    transfer, _ = transfer_on(gcs, timing)
    request = gcs.mav.mission_request_list_encode(1, 1, 0)
    gcs.send(request)
    waiter = transfer.new_wait(timeout)
    waiter.sent()
    reply = transfer.next_reply(waiter, request, cancellable=True, mission_type=0, doing="x")
    assert reply is None
    assert clock.monotonic() == pytest.approx(patience, abs=1e-6)
    sends = len(of_type(received, "MISSION_REQUEST_LIST"))
    # one send, then one each full timeout before the patience is out
    assert sends == math.ceil(patience / timeout - 1e-9)
    assert transfer.resends == sends - 1


def test_a_cancelled_reply_tells_the_vehicle_and_says_what_was_cancelled() -> None:
    gcs, _, received, clock = link_pair()
    transfer, cancel = transfer_on(gcs, FIXED)
    cancel.set()
    with pytest.raises(TransferCancelled) as caught:
        transfer.next_reply(
            started(transfer), None, cancellable=True, mission_type=2, doing="download of x"
        )
    clock.advance(0.1)
    assert str(caught.value) == "download of x cancelled (MISSION_ACK OPERATION_CANCELLED sent)"
    assert caught.value.result == MissionResult.OPERATION_CANCELLED
    (ack,) = of_type(received, "MISSION_ACK")
    assert (ack.type, ack.mission_type) == (MissionResult.OPERATION_CANCELLED, 2)


def test_answers_number_the_retransmissions_and_time_out_in_words() -> None:
    gcs, _, received, _ = link_pair()
    transfer, _ = transfer_on(gcs, FIXED)
    answers = transfer.answers(
        transfer.new_wait(FIXED.timeout),
        lambda k: gcs.mav.command_long_encode(1, 1, 512, k, 0, 0, 0, 0, 0, 0, 0),
        "asking",
        "COMMAND_LONG 512",
    )
    with pytest.raises(TransferTimeout) as caught:
        next(answers)
    assert [msg.confirmation for msg in of_type(received, "COMMAND_LONG")] == [0, 1, 2, 3]
    assert str(caught.value) == (
        f"asking failed: no answer to COMMAND_LONG 512 from the autopilot at {gcs.url} "
        "(system 1): nothing heard for 5 s, the patience"
    )


def test_the_silence_of_a_signing_vehicle_hints_at_the_key() -> None:
    gcs, vehicle, _, _ = link_pair()
    configure_signing(vehicle.mav, b"k" * 32)
    gcs.mav.signing.sign_outgoing = False
    transfer, _ = transfer_on(gcs, FIXED)
    vehicle.send(vehicle.mav.statustext_encode(3, b"Mission: denied"))
    transfer.wait(started(transfer))
    assert transfer.said() == "; it said: 'Mission: denied'"
    assert "give the link its MAVLink 2 signing key" in transfer.silence("MISSION_COUNT")
    assert transfer.silence("MISSION_COUNT").endswith("; it said: 'Mission: denied'")
