"""Patience on lossy links: both ends give a transfer up after a deadline of silence (5 s, as
PX4's mission manager does), never after a count of resends, so loss slows a transfer down
instead of ending it; and whatever ends it, the vehicle holds either the new mission, reported
verified, or its previous one."""

from __future__ import annotations

import dataclasses

import pytest

from mavlink.errors import MissionResult, TransferTimeout, VerificationFailed
from mavlink.mission.items import MissionItem, MissionType
from mavlink.protocol.faults import Faults
from mavlink.protocol.timing import Timing

from .conftest import CLOCK_TOLERANCE_S, item_fields, make_items

# Missions compare exactly (==) here: a MissionItem holds lat/lon as the wire's int32 and params
# and z as the float32 it carries, so a transfer must give them back bit for bit.

PATIENCE = Timing().patience  # 5 s: PX4's MAVLINK_MISSION_PROTOCOL_TIMEOUT_DEFAULT
ALMOST = PATIENCE - 0.1  # 4.9 s of silence: borne
TOO_LONG = PATIENCE + 0.1  # given up at 5 s, before the peer speaks again
#: For conversations typed by hand: re-requests every 250 ms, not every few milliseconds.
BY_HAND = Timing(adaptive=False)
QUIET = {"HEARTBEAT", "MISSION_CURRENT"}  # streamed at 1 Hz whatever happens
LATENCY = 0.005  # one way, seconds: a short radio hop


def listen(sim, seconds: float) -> list[tuple[float, object]]:
    """``(arrival time, message)`` of what reaches the ground end within ``seconds``."""
    heard = []
    deadline = sim.clock.monotonic() + seconds
    while (msg := sim.gcs.recv(deadline - sim.clock.monotonic())) is not None:
        if msg.get_type() not in QUIET:
            heard.append((sim.clock.monotonic(), msg))
    return heard


def item_int(sim, item: MissionItem):
    """``item`` as a ground station sends it, encoded by pymavlink field by field."""
    return sim.gcs.mav.mission_item_int_encode(1, 1, **item_fields(item))


def open_upload(sim, mission: list[MissionItem], items_sent: int) -> float:
    """Start uploading ``mission`` by hand and send its first ``items_sent`` items, each when it
    is requested; returns when the last of them reached the vehicle."""
    sim.gcs.send(sim.gcs.mav.mission_count_encode(1, 1, len(mission), 0))
    for item in mission[:items_sent]:
        [(_, request)] = listen(sim, 0.01)
        assert (request.get_type(), request.seq) == ("MISSION_REQUEST_INT", item.seq)
        sim.gcs.send(item_int(sim, item))
    return sim.clock.monotonic()  # the memory link without faults delivers at once


# -- the mock autopilot ---------------------------------------------------------------------


def test_the_mock_keeps_an_upload_open_through_4_9_s_of_silence(make_sim):
    sim = make_sim(flavour="px4", timing=BY_HAND)
    mission = make_items(3)
    open_upload(sim, mission, items_sent=1)
    heard = listen(sim, ALMOST)
    # it asked for item 1 again every 250 ms, and did not give up
    assert {(m.get_type(), m.seq) for _, m in heard} == {("MISSION_REQUEST_INT", 1)}
    assert len(heard) == 1 + 19  # the request, then one each 250 ms up to 4.75 s
    sim.gcs.send(item_int(sim, mission[1]))
    [(_, request)] = listen(sim, 0.01)
    assert request.seq == 2
    sim.gcs.send(item_int(sim, mission[2]))
    [(_, ack)] = listen(sim, 0.01)
    assert (ack.get_type(), ack.type) == ("MISSION_ACK", MissionResult.ACCEPTED)
    assert sim.autopilot.mission() == mission


def test_the_mock_gives_an_upload_up_after_5_s_of_silence_and_keeps_its_mission(make_sim):
    sim = make_sim(flavour="px4", timing=BY_HAND)
    previous = make_items(2, variant=1)
    sim.autopilot.set_mission(MissionType.MISSION, previous)
    mission = make_items(3)
    last_heard = open_upload(sim, mission, items_sent=1)
    heard = listen(sim, TOO_LONG)
    [(given_up, ack)] = [(t, m) for t, m in heard if m.get_type() == "MISSION_ACK"]
    assert ack.type == MissionResult.OPERATION_CANCELLED
    assert given_up - last_heard == pytest.approx(PATIENCE, abs=CLOCK_TOLERANCE_S)
    assert any("timed out at item 1" in m.text for _, m in heard if m.get_type() == "STATUSTEXT")
    assert sim.autopilot.events[-1][0] == "upload-abandoned"
    assert sim.autopilot.mission() == previous


def test_any_item_from_the_ground_station_restarts_the_mocks_patience(make_sim):
    sim = make_sim(flavour="px4", timing=BY_HAND)
    mission = make_items(3)
    open_upload(sim, mission, items_sent=1)
    listen(sim, ALMOST)
    sim.gcs.send(item_int(sim, mission[0]))  # a late duplicate: not what was asked, but heard
    duplicate_heard = sim.clock.monotonic()
    heard = listen(sim, TOO_LONG)
    [given_up] = [t for t, m in heard if m.get_type() == "MISSION_ACK"]
    assert given_up - duplicate_heard == pytest.approx(PATIENCE, abs=CLOCK_TOLERANCE_S)


# -- the client -----------------------------------------------------------------------------


def vehicle_pausing_before_item_1(pause: float):
    """A vehicle script: request item 0, then say nothing for ``pause`` seconds before asking
    for item 1, then ACCEPTED."""
    paused = []

    def script(msg, vehicle):
        kind = msg.get_type()
        if kind == "MISSION_COUNT":
            vehicle.request(0)
        elif kind == "MISSION_ITEM_INT" and msg.seq == 0 and not paused:
            paused.append(True)  # the client's prompts (item 0 again) are not answered
            vehicle.link.clock.call_later(pause, lambda: vehicle.request(1))
        elif kind == "MISSION_ITEM_INT" and msg.seq == 1:
            vehicle.ack(MissionResult.ACCEPTED)

    return script


def test_the_client_keeps_an_upload_alive_through_4_9_s_of_silence(scripted):
    client, vehicle, clock = scripted(vehicle_pausing_before_item_1(ALMOST))
    report = client.upload(make_items(2), verify=False)
    assert report.acknowledged is True
    assert clock.monotonic() == pytest.approx(ALMOST, abs=CLOCK_TOLERANCE_S)
    # it prompted the silent vehicle with its last item every timeout (1.5 s), and waited on
    assert [m.seq for m in vehicle.of_type("MISSION_ITEM_INT")] == [0, 0, 0, 0, 1]


def test_the_client_gives_an_upload_up_after_5_s_of_silence(scripted):
    client, _, clock = scripted(vehicle_pausing_before_item_1(TOO_LONG))
    with pytest.raises(TransferTimeout, match="nothing heard for 5 s"):
        client.upload(make_items(2), verify=False)
    assert clock.monotonic() == pytest.approx(PATIENCE, abs=CLOCK_TOLERANCE_S)


def test_the_clients_patience_counts_from_the_last_request_heard(scripted):
    asked_again = []

    def script(msg, vehicle):
        if msg.get_type() == "MISSION_COUNT":
            vehicle.request(0)
            vehicle.link.clock.call_later(3.0, lambda: (asked_again.append(1), vehicle.request(0)))

    client, _, clock = scripted(script)
    with pytest.raises(TransferTimeout):
        client.upload(make_items(2), verify=False)
    assert asked_again
    assert clock.monotonic() == pytest.approx(3.0 + PATIENCE, abs=CLOCK_TOLERANCE_S)


def test_a_download_waits_out_4_9_s_of_silence(scripted):
    item = make_items(1)[0]

    def script(msg, vehicle):
        if msg.get_type() == "MISSION_REQUEST_LIST":
            vehicle.send(vehicle.mav.mission_count_encode(255, 190, 1, 0))
        elif msg.get_type() == "MISSION_REQUEST_INT" and not vehicle.of_type("MISSION_ACK"):
            answer = vehicle.mav.mission_item_int_encode(255, 190, **item_fields(item))
            vehicle.link.clock.call_later(ALMOST, lambda: vehicle.send(answer))

    client, _, clock = scripted(script)
    assert client.download() == [item]
    assert clock.monotonic() == pytest.approx(ALMOST, abs=CLOCK_TOLERANCE_S)


# -- both, over a lossy radio ---------------------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_an_upload_at_50_percent_loss_each_way_verifies(make_sim, seed):
    faults = Faults(drop=0.5, delay=LATENCY)
    sim = make_sim(uplink=faults, downlink=faults, seed=seed, capacity=1000)
    sim.autopilot.set_mission(MissionType.MISSION, make_items(5, variant=1))
    mission = make_items(200)
    report = sim.client.upload(mission)
    assert report.verified is True
    assert sim.autopilot.mission() == mission
    # each end gave up on nothing, however many messages were lost
    assert [e[0] for e in sim.autopilot.events if e[0].startswith("upload-")] == [
        "upload-start",
        "upload-complete",
    ]
    assert sim.gcs.faults.dropped > 200
    assert sim.vehicle.faults.dropped > 200


def test_a_radio_blackout_of_4_s_mid_upload_only_slows_it_down(make_sim):
    blackout: list[float] = []

    def blacked_out(msg) -> bool:
        return bool(blackout) and blackout[0] <= sim.clock.monotonic() < blackout[0] + 4.0

    faults = Faults(delay=LATENCY, drop_when=blacked_out)
    sim = make_sim(uplink=faults, downlink=faults)
    mission = make_items(10)

    def progress(done, total):
        if done == 4 and not blackout:
            blackout.append(sim.clock.monotonic())

    report = sim.client.upload(mission, progress=progress)
    assert report.verified is True
    assert report.duration_s > 4.0
    assert sim.autopilot.mission() == mission


@pytest.mark.parametrize("dead", ["uplink", "downlink", "both"])
@pytest.mark.parametrize("after", [0, 1, 7])
def test_a_radio_that_dies_mid_upload_leaves_the_previous_mission(make_sim, dead, after):
    """Whichever way the radio dies, and however far the upload had got, both ends give up
    and the vehicle keeps the mission it had."""
    died: list[bool] = []
    radio = Faults(delay=LATENCY, drop_when=lambda msg: bool(died))
    sim = make_sim(
        uplink=radio if dead in ("uplink", "both") else Faults(delay=LATENCY),
        downlink=radio if dead in ("downlink", "both") else Faults(delay=LATENCY),
    )
    previous = make_items(3, variant=1)
    sim.autopilot.set_mission(MissionType.MISSION, previous)

    def progress(done, total):
        if done == after:
            died.append(True)

    with pytest.raises(TransferTimeout):
        sim.client.upload(make_items(10), progress=progress)
    sim.clock.advance(PATIENCE + 1.0)  # the mock's patience may end after the client's
    assert sim.autopilot.events[-1][0] == "upload-abandoned"
    assert sim.autopilot.mission() == previous


def drop_last(mission_type: MissionType, stored: list[MissionItem]) -> list[MissionItem]:
    """A vehicle that loses the last item of every upload it stores."""
    return stored[:-1]


def raise_altitudes(mission_type: MissionType, stored: list[MissionItem]) -> list[MissionItem]:
    """A vehicle that stores every altitude a metre higher."""
    return [dataclasses.replace(item, z=item.z + 1.0) for item in stored]


@pytest.mark.parametrize("tamper", [drop_last, raise_altitudes])
@pytest.mark.parametrize("seed", range(3))
def test_at_heavy_loss_a_mission_that_differs_is_never_reported_a_success(make_sim, tamper, seed):
    faults = Faults(drop=0.5, delay=LATENCY)
    sim = make_sim(uplink=faults, downlink=faults, seed=seed, tamper=tamper)
    with pytest.raises((VerificationFailed, TransferTimeout)) as caught:
        sim.client.upload(make_items(40))
    if isinstance(caught.value, VerificationFailed):
        assert caught.value.report.verified is False
