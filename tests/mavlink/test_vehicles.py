"""One link per vehicle, whatever the URL's spelling; its operations one at a time, first come
first served; and every operation ended by its time limit, the connect and the wait included."""

from __future__ import annotations

import os
import socket
import threading
import time
from collections.abc import Iterator

import pytest

from mavlink.errors import LinkBusy, LinkError, TransferCancelled, TransferTimeout
from mavlink.gcs.vehicles import Vehicle, VehicleLinks, resolve_host, vehicle_at
from mavlink.mock.autopilot import MockAutopilot
from mavlink.protocol.faults import Faults

from .conftest import make_items

#: Time a limited operation may take beyond its limit: the cancel message, thread hand-offs.
LIMIT_MARGIN_S = 1.0


@pytest.fixture
def links() -> Iterator[VehicleLinks]:
    with VehicleLinks() as links:
        yield links


@pytest.fixture
def slow_mock() -> Iterator[MockAutopilot]:
    """Every answer 20 ms late: an upload of 30 items takes over a second."""
    with MockAutopilot("udpin:127.0.0.1:0", send_faults=Faults(delay=0.02)) as mock:
        yield mock


@pytest.mark.parametrize(
    "spelling",
    ["udpout:127.0.0.1:14550", "udpout:localhost:14550", "udpout://127.0.0.1:14550",
     "udpout:LOCALHOST:14550", " udpout:127.0.0.1:14550 "],
)
def test_every_spelling_of_one_endpoint_is_one_vehicle(spelling):
    assert vehicle_at(spelling) == vehicle_at("udpout:127.0.0.1:14550")


def test_transport_port_and_mavlink_address_tell_vehicles_apart():
    one = vehicle_at("udpout:127.0.0.1:14550")
    assert vehicle_at("udpout:127.0.0.1:14551") != one
    assert vehicle_at("tcp:127.0.0.1:14550") != one
    assert vehicle_at("udpout:127.0.0.1:14550", system=2) != one
    assert vehicle_at("udp://127.0.0.1:14550") == vehicle_at("udpin:127.0.0.1:14550")


def test_a_host_name_is_resolved_to_its_address(monkeypatch):
    asked = []

    def getaddrinfo(host, port, family):
        asked.append(host)
        return [(family, socket.SOCK_DGRAM, 0, "", ("127.0.0.7", 0))]

    monkeypatch.setattr(socket, "getaddrinfo", getaddrinfo)
    assert vehicle_at("udpout:drone.example:14550").url == "udpout:127.0.0.7:14550"
    assert asked == ["drone.example"]
    assert resolve_host("127.0.0.9") == "127.0.0.9"  # a literal asks nobody
    assert asked == ["drone.example"]


def test_an_unknown_host_is_a_link_error(monkeypatch):
    def getaddrinfo(host, port, family):  # no query leaves the machine
        raise socket.gaierror(socket.EAI_NONAME, "Name or service not known")

    monkeypatch.setattr(socket, "getaddrinfo", getaddrinfo)
    with pytest.raises(LinkError, match=r"cannot resolve the host 'drone\.example'"):
        resolve_host("drone.example")


def test_a_serial_device_is_known_by_its_real_path(tmp_path):
    device = tmp_path / "ttyACM0"
    device.touch()
    alias = tmp_path / "autopilot"
    os.symlink(device, alias)
    assert vehicle_at(f"serial:{alias}:57600") == vehicle_at(f"serial:{device}:57600")


def test_operations_share_the_vehicles_one_link(links):
    with MockAutopilot("udpin:127.0.0.1:0") as mock:
        vehicle = vehicle_at(mock.gcs_url.replace("127.0.0.1", "localhost"))
        with links.session(vehicle, 5) as first:
            first.upload(make_items(3))
        with links.session(vehicle_at(mock.gcs_url), 5) as second:
            assert second is first
            assert second.download() == make_items(3)


def test_operations_take_their_turns_in_the_order_they_asked(links, slow_mock):
    vehicle = vehicle_at(slow_mock.gcs_url)
    order: list[int] = []
    errors: list[BaseException] = []
    holding = threading.Event()
    release = threading.Event()

    def hold() -> None:
        with links.session(vehicle, 30):
            holding.set()
            release.wait(10)

    def upload(n: int) -> None:
        try:
            with links.session(vehicle, 30) as client:
                order.append(n)
                client.upload(make_items(4, variant=n), verify=False)
        except BaseException as exc:  # reported in the test's thread
            errors.append(exc)

    holder = threading.Thread(target=hold)
    holder.start()
    assert holding.wait(5)
    waiters = []
    for n in range(1, 4):
        waiters.append(threading.Thread(target=upload, args=(n,)))
        waiters[-1].start()
        time.sleep(0.05)  # each asks after the one before
    release.set()
    for thread in [holder, *waiters]:
        thread.join(30)
    assert not errors
    assert order == [1, 2, 3]
    assert slow_mock.mission() == make_items(4, variant=3)  # the last in line, whole


def test_a_full_line_is_refused_at_once(slow_mock):
    vehicle = vehicle_at(slow_mock.gcs_url)
    with VehicleLinks(max_waiting=1) as links:
        holding, release = threading.Event(), threading.Event()

        def hold() -> None:
            with links.session(vehicle, 30):
                holding.set()
                release.wait(10)

        def wait_in_line() -> None:
            with links.session(vehicle, 30):
                pass

        threads = [threading.Thread(target=hold), threading.Thread(target=wait_in_line)]
        threads[0].start()
        assert holding.wait(5)
        threads[1].start()
        time.sleep(0.1)
        started = time.monotonic()
        with pytest.raises(LinkBusy, match="1 wait for their turn"), links.session(vehicle, 30):
            pass
        assert time.monotonic() - started < LIMIT_MARGIN_S
        release.set()
        for thread in threads:
            thread.join(10)


def test_an_operation_whose_limit_passes_in_line_is_refused(links, slow_mock):
    vehicle = vehicle_at(slow_mock.gcs_url)
    holding, release = threading.Event(), threading.Event()

    def hold() -> None:
        with links.session(vehicle, 30):
            holding.set()
            release.wait(10)

    holder = threading.Thread(target=hold)
    holder.start()
    assert holding.wait(5)
    try:
        started = time.monotonic()
        with pytest.raises(LinkBusy, match="time limit"), links.session(vehicle, 0.3):
            pass
        assert 0.3 <= time.monotonic() - started < 0.3 + LIMIT_MARGIN_S
    finally:
        release.set()
        holder.join(10)


def test_a_silent_vehicle_times_out_within_the_limit_and_the_link_serves_on(links):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as silent:
        silent.bind(("127.0.0.1", 0))
        vehicle = vehicle_at(f"udpout:127.0.0.1:{silent.getsockname()[1]}")
        started = time.monotonic()
        with pytest.raises(TransferTimeout, match=r"time limit of 0\.5 s"), links.session(
            vehicle, 0.5
        ) as client:
            client.upload(make_items(3))
        assert time.monotonic() - started < 0.5 + LIMIT_MARGIN_S
    with MockAutopilot("udpin:127.0.0.1:0") as mock, links.session(
        vehicle_at(mock.gcs_url), 5
    ) as client:
        assert client.upload(make_items(2)).verified is True


def test_a_tcp_connect_that_hangs_ends_at_the_limit(links):
    # A listener whose backlog is full and never accepts: the next SYN goes unanswered.
    with socket.socket() as blackhole:
        blackhole.bind(("127.0.0.1", 0))
        blackhole.listen(0)
        port = blackhole.getsockname()[1]
        queued = []
        try:
            while len(queued) < 8:  # fill the backlog until a connect goes unanswered
                try:
                    queued.append(socket.create_connection(("127.0.0.1", port), timeout=0.2))
                except TimeoutError:
                    break
            else:
                pytest.fail("the backlog never filled: no unanswered connect to test with")
            started = time.monotonic()
            with pytest.raises(TransferTimeout, match="could not be connected"), links.session(
                vehicle_at(f"tcp:127.0.0.1:{port}"), 0.5
            ):
                pass
            assert time.monotonic() - started < 0.5 + LIMIT_MARGIN_S
        finally:
            for conn in queued:
                conn.close()


def test_a_listening_link_that_hears_nobody_ends_at_the_limit(links):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    started = time.monotonic()
    with pytest.raises(TransferTimeout), links.session(
        vehicle_at(f"udpin:127.0.0.1:{port}"), 0.5
    ) as client:
        client.download()
    assert time.monotonic() - started < 0.5 + LIMIT_MARGIN_S  # not the 9 s of the retries


def test_close_cancels_the_running_operation_and_refuses_new_ones(slow_mock):
    links = VehicleLinks()
    vehicle = vehicle_at(slow_mock.gcs_url)
    previous = make_items(2, variant=7)
    with links.session(vehicle, 10) as client:
        client.upload(previous)
    outcome: list[BaseException] = []

    def upload() -> None:
        try:
            with links.session(vehicle, 30) as client:
                client.upload(make_items(60))
        except BaseException as exc:
            outcome.append(exc)

    uploading = threading.Thread(target=upload)
    uploading.start()
    time.sleep(0.3)
    links.close()
    uploading.join(10)
    assert [type(error) for error in outcome] == [TransferCancelled]
    assert slow_mock.mission() == previous  # the cancelled upload left the mission intact
    with pytest.raises(LinkError, match="closed"), links.session(vehicle, 1):
        pass


def test_a_vehicle_is_hashable_and_names_its_endpoint():
    vehicle = Vehicle(vehicle_at("tcp:localhost:5760").address, 1, 1)
    assert {vehicle: 1}[vehicle_at("tcp:127.0.0.1:5760")] == 1
    assert vehicle.url == "tcp:127.0.0.1:5760"
