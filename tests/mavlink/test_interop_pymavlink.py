"""pymavlink's mavutil, as a second implementation, on loopback UDP.

* A ground station written with plain mavutil calls uploads to and downloads from the mock.
* A vehicle written with plain mavutil calls receives an upload from curveplan's client, so
  the client's frames are decoded by mavutil's own connection code.
"""

from __future__ import annotations

import socket
import threading
import time

import pytest

from mavlink.gcs.client import MissionClient
from mavlink.mission.items import MissionItem
from mavlink.mock.autopilot import MockAutopilot
from mavlink.protocol.link import mavutil

from .conftest import item_fields, item_from, make_items

# Missions compare exactly (==) here: a MissionItem holds lat/lon as the wire's int32 and params
# and z as the float32 it carries, so a transfer must give them back bit for bit.

pytestmark = pytest.mark.interop


def test_a_mavutil_ground_station_uploads_and_downloads_through_the_mock():
    mission = make_items(20)
    with MockAutopilot("udpin:127.0.0.1:0") as mock:
        gcs = mavutil.mavlink_connection(mock.gcs_url, source_system=255, source_component=190)
        try:
            gcs.mav.heartbeat_send(
                mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0
            )
            assert gcs.wait_heartbeat(timeout=3) is not None
            gcs.mav.mission_count_send(1, 1, len(mission), 0)
            while True:
                msg = gcs.recv_match(
                    type=["MISSION_REQUEST_INT", "MISSION_ACK"], blocking=True, timeout=3
                )
                assert msg is not None, "the mock stopped answering"
                if msg.get_type() == "MISSION_ACK":
                    assert msg.type == mavutil.mavlink.MAV_MISSION_ACCEPTED
                    break
                item = mission[msg.seq]
                gcs.mav.mission_item_int_send(1, 1, **item_fields(item))
            assert mock.mission() == mission

            gcs.mav.mission_request_list_send(1, 1, 0)
            count = gcs.recv_match(type="MISSION_COUNT", blocking=True, timeout=3)
            downloaded = []
            for seq in range(count.count):
                gcs.mav.mission_request_int_send(1, 1, seq, 0)
                downloaded.append(
                    item_from(gcs.recv_match(type="MISSION_ITEM_INT", blocking=True, timeout=3))
                )
            gcs.mav.mission_ack_send(1, 1, mavutil.mavlink.MAV_MISSION_ACCEPTED, 0)
        finally:
            gcs.close()
    assert downloaded == mission


def test_curveplans_frames_decode_with_mavutil_as_a_vehicle():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    vehicle = mavutil.mavlink_connection(
        f"udpin:127.0.0.1:{port}", source_system=1, source_component=1
    )
    received: list[MissionItem] = []
    problems: list[str] = []

    def serve_one_upload():
        deadline = time.monotonic() + 10
        count = None
        while time.monotonic() < deadline:
            msg = vehicle.recv_match(blocking=True, timeout=0.2)
            if msg is None or msg.get_type() == "HEARTBEAT":
                continue
            if msg.get_type() == "MISSION_COUNT":
                count = msg.count
                vehicle.mav.mission_request_int_send(255, 190, 0, msg.mission_type)
            elif msg.get_type() == "MISSION_ITEM_INT" and count is not None:
                if msg.get_msgbuf()[0] != 0xFD:  # MAVLink 2's start byte: mission_type needs it
                    problems.append(f"item {msg.seq} came in a MAVLink 1 frame")
                received.append(item_from(msg))
                if len(received) < count:
                    vehicle.mav.mission_request_int_send(255, 190, len(received), 0)
                else:
                    vehicle.mav.mission_ack_send(255, 190, 0, 0)
                    return
        problems.append("the upload did not finish")

    mission = make_items(15)
    server = threading.Thread(target=serve_one_upload)
    server.start()
    try:
        with MissionClient.connect(f"udpout:127.0.0.1:{port}") as client:
            report = client.upload(mission, verify=False)
    finally:
        server.join(timeout=15)
        vehicle.close()
    assert problems == []
    assert report.acknowledged is True
    assert received == mission
