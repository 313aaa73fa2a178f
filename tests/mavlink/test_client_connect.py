"""Connecting: URLs, sockets on loopback, the vehicle's identity, one transfer at a time."""

from __future__ import annotations

import hashlib
import re
import socket
import threading

import pytest

from mavlink.errors import InvalidLinkUrl, LinkError, MavlinkError, MissionTransferError
from mavlink.gcs.client import MissionClient
from mavlink.mission.items import MissionType
from mavlink.mock.autopilot import MockAutopilot
from mavlink.protocol.link import mavlink, open_link, parse_url, signing_key
from mavlink.protocol.timing import Timing

from .conftest import make_items

# Missions compare exactly (==) here: a MissionItem holds lat/lon as the wire's int32 and params
# and z as the float32 it carries, so a transfer must give them back bit for bit.


@pytest.mark.parametrize(
    ("url", "canonical"),
    [
        ("udpin:127.0.0.1:14550", "udpin:127.0.0.1:14550"),
        ("udpout:127.0.0.1:14550", "udpout:127.0.0.1:14550"),
        ("tcp:127.0.0.1:5760", "tcp:127.0.0.1:5760"),
        ("tcpin:0.0.0.0:5760", "tcpin:0.0.0.0:5760"),
        ("udp://127.0.0.1:14540", "udpin:127.0.0.1:14540"),  # MAVSDK: udp:// listens
        ("udp://:14540", "udpin:0.0.0.0:14540"),  # on every interface
        ("udpin://0.0.0.0:14540", "udpin:0.0.0.0:14540"),
        ("udpout://localhost:14540", "udpout:localhost:14540"),
        ("tcp://127.0.0.1:5760", "tcp:127.0.0.1:5760"),
        ("tcpout://127.0.0.1:5760", "tcp:127.0.0.1:5760"),
        ("serial:/dev/ttyACM0:57600", "serial:/dev/ttyACM0:57600"),
        ("serial:///dev/ttyUSB0:921600", "serial:/dev/ttyUSB0:921600"),
        ("  udpin:127.0.0.1:0 ", "udpin:127.0.0.1:0"),
    ],
)
def test_every_supported_url_form_parses_to_its_canonical_spelling(url, canonical):
    assert parse_url(url).url == canonical


@pytest.mark.parametrize(
    ("url", "reason"),
    [
        ("", "non-empty string"),
        ("http://127.0.0.1:80", "unknown scheme"),
        ("udpin:127.0.0.1", "expected udpin:HOST:PORT"),
        ("udpout::14550", "expected udpout:HOST:PORT"),
        ("udpout:127.0.0.1:port", "port must be an integer, got 'port'"),
        ("udpout:127.0.0.1:65536", "port must be 0..65535, got 65536"),
        ("udpout:127.0.0.1:0", "port 0 (any free port) only makes sense"),
        ("tcp:bad host:5760", "host 'bad host' is not a hostname"),
        ("serial:/dev/ttyUSB0", "expected serial:DEVICE:BAUD"),
        ("serial:/dev/ttyUSB0:fast", "baud rate must be a positive integer"),
    ],
)
def test_a_malformed_url_is_refused_saying_what_is_wrong(url, reason):
    with pytest.raises(InvalidLinkUrl, match=re.escape(reason)) as caught:
        parse_url(url)
    assert isinstance(caught.value, ValueError)  # the API answers 422
    assert isinstance(caught.value, MavlinkError)
    assert not isinstance(caught.value, MissionTransferError)  # bad input, not a transfer


def test_a_refused_tcp_connection_is_a_link_error():
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]  # bound, not listening: connecting is refused
        with pytest.raises(LinkError, match=f"cannot open tcp:127.0.0.1:{port}"):
            open_link(f"tcp:127.0.0.1:{port}")


def test_a_port_already_listening_is_a_link_error():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(LinkError, match="cannot open tcpin"):
            open_link(f"tcpin:127.0.0.1:{port}")


def test_a_signing_key_is_32_bytes_or_a_passphrase_hashed():
    assert signing_key(b"k" * 32) == b"k" * 32
    assert signing_key("passphrase") == hashlib.sha256(b"passphrase").digest()
    with pytest.raises(ValueError, match="32 bytes or a passphrase, got bytes of 5 bytes"):
        signing_key(b"short")


@pytest.mark.parametrize(
    ("flavour", "autopilot"),
    [("ardupilot", mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA), ("px4", mavlink.MAV_AUTOPILOT_PX4)],
)
def test_wait_vehicle_names_the_autopilot_and_its_capabilities(flavour, autopilot):
    with (
        MockAutopilot("udpin:127.0.0.1:0", flavour=flavour) as mock,
        MissionClient.connect(mock.gcs_url) as client,
    ):
        info = client.wait_vehicle(timeout=3.0)
    assert (info.system, info.component, info.autopilot) == (1, 1, autopilot)
    assert info.vehicle_type == mavlink.MAV_TYPE_QUADROTOR
    assert info.capabilities & mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    assert info.signed is False


def test_upload_and_download_over_udp_round_trip():
    mission = make_items(50)
    with MockAutopilot("udpin:127.0.0.1:0") as mock, MissionClient.connect(mock.gcs_url) as client:
        report = client.upload(mission)
        assert report.verified is True
        assert report.target == mock.gcs_url
        assert mock.mission() == mission


def test_over_tcp_the_mock_listens_and_the_client_connects():
    mission = make_items(5, MissionType.FENCE)
    with MockAutopilot("tcpin:127.0.0.1:0") as mock:
        assert mock.gcs_url.startswith("tcp:127.0.0.1:")
        with MissionClient.connect(mock.gcs_url) as client:
            assert client.upload(mission, MissionType.FENCE).verified is True
        assert mock.mission(MissionType.FENCE) == mission


def test_a_listening_client_waits_for_the_vehicle_to_speak_first():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    with (
        MissionClient.connect(f"udpin:127.0.0.1:{port}") as client,
        MockAutopilot(f"udpout:127.0.0.1:{port}") as mock,
    ):
        mission = make_items(4)
        assert client.upload(mission).verified is True
        assert mock.mission() == mission


def test_a_listening_client_that_hears_nobody_says_so():
    timing = Timing(timeout=0.05, patience=0.1)
    with (
        MissionClient.connect("udpin:127.0.0.1:0", timing=timing) as client,
        pytest.raises(LinkError, match="cannot send until the vehicle speaks first"),
    ):
        client.download()


def test_a_signed_link_talks_to_a_mock_that_requires_signing():
    key = "a passphrase both ends know"
    with (
        MockAutopilot("udpin:127.0.0.1:0", signing_key=key) as mock,
        MissionClient.connect(mock.gcs_url, signing_key=key) as client,
    ):
        info = client.wait_vehicle()
        assert info.signed is True
        assert client.upload(make_items(3)).verified is True


def test_two_uploads_at_once_are_serialised_not_interleaved():
    first, second = make_items(120), make_items(80, variant=1)
    errors: list[BaseException] = []
    with MockAutopilot("udpin:127.0.0.1:0") as mock, MissionClient.connect(mock.gcs_url) as client:
        started = threading.Event()

        def upload_second():
            started.set()
            try:
                client.upload(second)
            except BaseException as exc:  # reported below, in the test's thread
                errors.append(exc)

        other = threading.Thread(target=upload_second)

        def progress(done, total):
            if done == 10:
                other.start()
                started.wait()

        client.upload(first, progress=progress)
        other.join(timeout=30)
        assert not errors
        events = [(e[0], e[3]) for e in mock.events if e[0].startswith("upload")]
        assert events == [
            ("upload-start", 120),
            ("upload-complete", 120),
            ("upload-start", 80),
            ("upload-complete", 80),
        ]
        assert mock.mission() == second


def test_cancel_from_another_thread_stops_an_upload_over_udp():
    previous = make_items(3, variant=1)
    with MockAutopilot("udpin:127.0.0.1:0") as mock, MissionClient.connect(mock.gcs_url) as client:
        mock.set_mission(MissionType.MISSION, previous)
        cancelled = threading.Event()

        def progress(done, total):
            if done == 5:
                threading.Thread(target=lambda: (client.cancel(), cancelled.set())).start()
                cancelled.wait()

        with pytest.raises(MissionTransferError, match="cancelled"):
            client.upload(make_items(400), progress=progress)
        assert mock.mission() == previous
