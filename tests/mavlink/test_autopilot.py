"""The mock autopilot seen from the ground: messages sent by hand, answers read back."""

from __future__ import annotations

import json
import math
import struct
import time

import pytest

from mavlink.errors import MissionResult, TransferDenied, TransferTimeout
from mavlink.mission.items import MissionType
from mavlink.mock.autopilot import MockAutopilot
from mavlink.protocol.faults import Faults
from mavlink.protocol.link import configure_signing, mavlink
from mavlink.protocol.timing import Timing

from .conftest import CLOCK_TOLERANCE_S, item_fields, make_items

# Missions compare exactly (==) here: a MissionItem holds lat/lon as the wire's int32 and params
# and z as the float32 it carries, so the wire and the store must give them back bit for bit.

GCS = (255, 190)
QUIET = {"HEARTBEAT", "MISSION_CURRENT"}  # streamed at 1 Hz whatever happens
#: For conversations typed by hand: re-requests at the devguide's 250 ms, not within a few ms.
BY_HAND = Timing(adaptive=False)


def float32(value: float) -> float:
    return struct.unpack("<f", struct.pack("<f", value))[0]


def exchange(sim, *messages, wait: float = 0.05) -> list:
    """Send ``messages`` from the ground end; return what comes back within ``wait``."""
    for msg in messages:
        sim.gcs.send(msg)
    answers = []
    deadline = sim.clock.monotonic() + wait
    while (msg := sim.gcs.recv(deadline - sim.clock.monotonic())) is not None:
        if msg.get_type() not in QUIET:
            answers.append(msg)
    return answers


def item_int(sim, item):
    """``item`` as a ground station sends it, encoded by pymavlink field by field."""
    return sim.gcs.mav.mission_item_int_encode(1, 1, **item_fields(item))


def test_heartbeat_names_the_flavours_autopilot_at_one_hertz(make_sim):
    for flavour, autopilot in (
        ("ardupilot", mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA),
        ("px4", mavlink.MAV_AUTOPILOT_PX4),
    ):
        sim = make_sim(flavour=flavour)
        beats = []
        deadline = sim.clock.monotonic() + 4.5
        while (msg := sim.gcs.recv(deadline - sim.clock.monotonic())) is not None:
            if msg.get_type() == "HEARTBEAT":
                beats.append(msg)
        assert len(beats) == 5  # at t = 0, 1, 2, 3, 4
        assert {(b.autopilot, b.type) for b in beats} == {(autopilot, mavlink.MAV_TYPE_QUADROTOR)}
        assert {b.get_srcSystem() for b in beats} == {1}


def test_autopilot_version_is_answered_with_an_ack_and_the_message(make_sim):
    sim = make_sim()
    ack, version = exchange(
        sim,
        sim.gcs.mav.command_long_encode(
            1,
            1,
            mavlink.MAV_CMD_REQUEST_MESSAGE,
            0,
            mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION,
            0,
            0,
            0,
            0,
            0,
            0,
        ),
    )
    assert (ack.get_type(), ack.command, ack.result) == (
        "COMMAND_ACK",
        mavlink.MAV_CMD_REQUEST_MESSAGE,
        mavlink.MAV_RESULT_ACCEPTED,
    )
    assert (ack.target_system, ack.target_component) == GCS
    assert version.get_type() == "AUTOPILOT_VERSION"
    for capability in ("MISSION_INT", "MAVLINK2", "MISSION_FENCE", "MISSION_RALLY"):
        assert version.capabilities & getattr(mavlink, f"MAV_PROTOCOL_CAPABILITY_{capability}")


def test_an_unknown_command_is_unsupported(make_sim):
    sim = make_sim()
    [ack] = exchange(
        sim,
        sim.gcs.mav.command_long_encode(
            1, 1, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0
        ),
    )
    assert ack.result == mavlink.MAV_RESULT_UNSUPPORTED


def test_messages_for_another_system_are_ignored(make_sim):
    sim = make_sim()
    assert exchange(sim, sim.gcs.mav.mission_request_list_encode(42, 1, 0)) == []


def test_a_legacy_mission_request_is_answered_with_mission_item_int(make_sim):
    sim = make_sim()
    sim.autopilot.set_mission(MissionType.MISSION, make_items(2))
    [answer] = exchange(sim, sim.gcs.mav.mission_request_encode(1, 1, 1, 0))
    assert (answer.get_type(), answer.seq) == ("MISSION_ITEM_INT", 1)


def test_a_request_past_the_end_gets_invalid_sequence(make_sim):
    sim = make_sim()
    sim.autopilot.set_mission(MissionType.MISSION, make_items(2))
    [ack] = exchange(sim, sim.gcs.mav.mission_request_int_encode(1, 1, 2, 0))
    assert ack.type == MissionResult.INVALID_SEQUENCE


def test_a_legacy_float_mission_item_is_stored_as_integer_degrees(make_sim):
    sim = make_sim(timing=BY_HAND)
    [request] = exchange(sim, sim.gcs.mav.mission_count_encode(1, 1, 1, 0))
    assert (request.get_type(), request.seq) == ("MISSION_REQUEST_INT", 0)
    [ack] = exchange(
        sim,
        sim.gcs.mav.mission_item_encode(
            1, 1, 0, 6, 16, 0, 1, 0, 2, 0, 0, 47.3977418, 8.5455939, 30.0, 0
        ),
    )
    assert ack.type == MissionResult.ACCEPTED
    [stored] = sim.autopilot.mission()
    # the wire carried float32 degrees; the stored integer is that value x 1e7
    assert (stored.x, stored.y) == (
        round(float32(47.3977418) * 1e7),
        round(float32(8.5455939) * 1e7),
    )


def test_a_repeated_last_item_after_completion_is_acknowledged_again(make_sim):
    sim = make_sim(timing=BY_HAND)
    mission = make_items(2)
    exchange(sim, sim.gcs.mav.mission_count_encode(1, 1, 2, 0))
    exchange(sim, item_int(sim, mission[0]))
    [ack] = exchange(sim, item_int(sim, mission[1]))
    assert ack.type == MissionResult.ACCEPTED
    [again] = exchange(sim, item_int(sim, mission[1]))
    assert again.type == MissionResult.ACCEPTED
    assert sim.autopilot.mission() == mission


def test_a_stray_item_with_no_upload_open_is_answered_cancelled(make_sim):
    sim = make_sim()
    [ack] = exchange(sim, item_int(sim, make_items(3)[2]))
    assert ack.type == MissionResult.OPERATION_CANCELLED


def test_an_item_out_of_order_is_dropped_and_the_expected_one_requested(make_sim):
    sim = make_sim(timing=BY_HAND)
    mission = make_items(3)
    exchange(sim, sim.gcs.mav.mission_count_encode(1, 1, 3, 0))
    [request] = exchange(sim, item_int(sim, mission[2]))  # a gap: ask for 0 again
    assert (request.get_type(), request.seq) == ("MISSION_REQUEST_INT", 0)
    [request] = exchange(sim, item_int(sim, mission[0]))
    assert request.seq == 1
    assert exchange(sim, item_int(sim, mission[0]), wait=0.001) == []  # a duplicate: ignored


def test_a_repeated_count_restarts_the_upload(make_sim):
    sim = make_sim(timing=BY_HAND)
    mission = make_items(3)
    exchange(sim, sim.gcs.mav.mission_count_encode(1, 1, 3, 0), item_int(sim, mission[0]))
    [request] = exchange(sim, sim.gcs.mav.mission_count_encode(1, 1, 3, 0))
    assert request.seq == 0


def test_the_mock_re_requests_a_lost_item_at_the_adaptive_pace(make_sim):
    lost = []

    def item_2_once(msg) -> bool:
        if msg.get_type() == "MISSION_ITEM_INT" and msg.seq == 2 and not lost:
            lost.append(msg)
            return True
        return False

    delay = Faults(delay=0.01)
    durations = {}
    for adaptive in (True, False):
        lost.clear()
        sim = make_sim(
            uplink=Faults(delay=0.01, drop_when=item_2_once),
            downlink=delay,
            timing=Timing(adaptive=adaptive),
        )
        report = sim.client.upload(make_items(6), verify=False)
        assert report.retries == 1  # the client answered the re-request
        durations[adaptive] = report.duration_s
    clean = 7 * 0.02  # COUNT and six items, one 20 ms round trip each
    # the devguide's item timeout
    assert durations[False] == pytest.approx(clean + 0.25, abs=CLOCK_TOLERANCE_S)
    assert durations[True] < clean + 0.1  # a few round trips, not 250 ms


def test_the_mock_abandons_an_upload_after_its_patience(make_sim):
    def items_after_0(msg) -> bool:
        return msg.get_type() == "MISSION_ITEM_INT" and msg.seq > 0

    timing = Timing(adaptive=False)
    sim = make_sim(uplink=Faults(drop_when=items_after_0), timing=timing)
    with pytest.raises(TransferTimeout, match="gave up the upload of 4 mission items after 2"):
        sim.client.upload(make_items(4))
    assert sim.autopilot.events[-1][0] == "upload-abandoned"
    # item 0 arrived at once; then the mock heard nothing for its patience (re-requesting item 1
    # every item_timeout, each answered by the client and lost), and gave up
    assert sim.clock.monotonic() == pytest.approx(timing.patience, abs=CLOCK_TOLERANCE_S)


def test_a_mission_set_current_out_of_range_gets_a_statustext(make_sim):
    sim = make_sim()
    sim.autopilot.set_mission(MissionType.MISSION, make_items(2))
    [text] = exchange(sim, sim.gcs.mav.mission_set_current_encode(1, 1, 5))
    assert text.get_type() == "STATUSTEXT"
    assert "no item 5" in text.text
    assert sim.autopilot.current_seq == 0


def test_an_upload_of_an_unknown_mission_type_is_unsupported(make_sim):
    sim = make_sim()
    [ack] = exchange(sim, sim.gcs.mav.mission_count_encode(1, 1, 2, 9))
    assert (ack.type, ack.mission_type) == (MissionResult.UNSUPPORTED, 9)


def test_the_store_survives_a_restart_in_its_file(make_sim, tmp_path):
    path = tmp_path / "vehicle" / "missions.json"
    sim = make_sim(flavour="px4", store_path=path)
    mission, fence = make_items(4), make_items(3, MissionType.FENCE)
    sim.client.upload(mission)
    sim.client.upload(fence, MissionType.FENCE)
    sim.client.set_current(2)
    document = json.loads(path.read_text())
    assert document["missions"]["mission"][0]["param4"] is None  # NaN is written as null
    assert list(path.parent.iterdir()) == [path]  # no temporary file left behind
    again = MockAutopilot("udpin:127.0.0.1:0", flavour="px4", store_path=path)
    assert again.mission() == mission
    assert math.isnan(again.mission()[0].param4)
    assert again.mission(MissionType.FENCE) == fence
    assert again.current_seq == 2


def test_a_corrupt_store_file_is_reported_with_its_name(tmp_path):
    path = tmp_path / "missions.json"
    path.write_text(
        '{"format": "curveplan-mock-autopilot", "version": 1, '
        '"missions": {"mission": [{"seq": 0}]}}'
    )
    with pytest.raises(ValueError, match=r"missions\.json: missions\.mission\[0\]"):
        MockAutopilot("udpin:127.0.0.1:0", store_path=path)


def test_a_failed_upload_does_not_touch_the_store_file(make_sim, tmp_path):
    path = tmp_path / "missions.json"
    sim = make_sim(store_path=path, capacity=5)
    sim.client.upload(make_items(3))
    before = path.read_bytes()
    with pytest.raises(Exception, match="NO_SPACE"):
        sim.client.upload(make_items(6))
    assert path.read_bytes() == before


def test_with_a_signing_key_unsigned_frames_are_dropped(make_sim):
    sim = make_sim(signing_key="correct horse battery staple", flavour="px4")
    with pytest.raises(TransferTimeout, match="signs its messages and this link does not"):
        sim.client.upload(make_items(2))
    assert sim.autopilot.rejected_frames > 0
    assert sim.autopilot.mission() == []


def test_with_a_signing_key_a_signed_ground_station_is_served(make_sim):
    sim = make_sim(signing_key="correct horse battery staple", flavour="px4")
    configure_signing(sim.gcs.mav, "correct horse battery staple")
    mission = make_items(3)
    assert sim.client.upload(mission).verified is True
    assert sim.autopilot.mission() == mission
    assert sim.autopilot.rejected_frames == 0


def test_with_a_signing_key_a_wrong_key_is_refused(make_sim):
    sim = make_sim(signing_key="correct horse battery staple", flavour="px4")
    configure_signing(sim.gcs.mav, "incorrect horse")
    with pytest.raises(TransferTimeout):
        sim.client.upload(make_items(3))
    assert sim.autopilot.mission() == []


def test_a_second_ground_station_is_denied_while_an_upload_is_open():
    with MockAutopilot("udpin:127.0.0.1:0") as autopilot:
        port = autopilot.url.rsplit(":", 1)[1]
        from mavlink.gcs.client import MissionClient

        first = MissionClient.connect(f"udpout:127.0.0.1:{port}")
        # another GCS (system 200) on its own socket; "localhost" is another lock key
        second = MissionClient.connect(f"udpout:localhost:{port}", source_system=200)
        denied = []

        def progress(done, total):
            if done == 1 and not denied:
                with pytest.raises(TransferDenied) as caught:
                    second.upload(make_items(2, variant=2))
                denied.append(caught.value)

        with first, second:
            first.upload(make_items(4), progress=progress)
        assert denied[0].result == MissionResult.DENIED
        assert autopilot.mission() == make_items(4)


def test_a_listening_mock_speaks_only_after_a_ground_station_has(make_sim):
    from mavlink.protocol.link import open_link

    with MockAutopilot("udpin:127.0.0.1:0") as autopilot:
        link = open_link(autopilot.gcs_url)
        try:
            assert link.recv(0.3) is None  # it cannot know where we are
            link.send(
                link.mav.heartbeat_encode(
                    mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0
                )
            )
            msg = link.recv(1.0)
            assert msg is not None
            assert msg.get_type() == "HEARTBEAT"
        finally:
            link.close()


def test_a_malformed_listen_url_is_refused_before_start():
    with pytest.raises(ValueError, match="unknown scheme"):
        MockAutopilot("http://127.0.0.1:80")


def test_faults_are_validated_naming_the_field():
    with pytest.raises(ValueError, match=r"faults\.drop must be a probability"):
        Faults(drop=1.5)
    with pytest.raises(ValueError, match=r"faults\.delay must be a non-negative"):
        Faults(delay=-1)


def test_a_listening_mock_stops_answering_a_ground_station_gone_silent(monkeypatch):
    from mavlink.protocol import link as link_module
    from mavlink.protocol.link import open_link

    def count_answer(link) -> bool:
        link.send(link.mav.mission_request_list_encode(1, 1, 0))
        deadline = time.monotonic() + 1.0
        while (msg := link.recv(deadline - time.monotonic())) is not None:
            if msg.get_type() == "MISSION_COUNT":
                return True
        return False

    monkeypatch.setattr(link_module, "_PEER_TIMEOUT", 0.05)
    with MockAutopilot("udpin:127.0.0.1:0") as mock:
        gone, present = open_link(mock.gcs_url), open_link(mock.gcs_url)
        try:
            assert count_answer(gone)
            time.sleep(0.1)  # gone says nothing more
            assert count_answer(present)
            gone.drain()
            assert count_answer(present)
            assert gone.recv(0.2) is None  # the mock no longer sends to it
        finally:
            gone.close()
            present.close()
