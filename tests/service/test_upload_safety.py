"""Uploads no caller can misdirect or splice, and that starve nobody.

* Two uploads to one vehicle, spelt two ways, never splice: the vehicle ends up holding exactly
  one mission that an answer 200 reported, as a second MAVLink implementation (MAVSDK) reads it.
* A caller cannot choose where the service sends MAVLink: only the vehicles the operator lists.
* Reads of the vehicle take their turn behind uploads instead of turning them away.
* Transfers in flight, however many, leave the service answering.
"""

from __future__ import annotations

import asyncio
import socket
import threading
from concurrent.futures import ThreadPoolExecutor

import pytest

from mavlink.mission import mission_from_dict
from mavlink.mock.autopilot import MockAutopilot
from service.schemas import paper_example
from tests.mavlink.conftest import item_from

pytest.importorskip("mavsdk.asyncio", reason="needs MAVSDK 4, the native binding")
from tests.mavlink.test_interop_mavsdk import mavsdk_ground_station

KEY = "safety-key-4f1c2a"
AUTHORISED = {"Authorization": f"Bearer {KEY}"}


def plan(client, headers=None, **changes) -> tuple[str, list]:
    response = client.post("/plan", json=paper_example() | changes, headers=headers)
    assert response.status_code == 201, response.text
    document = response.json()
    return document["id"], list(mission_from_dict(document["mission"]).items)


def test_two_spellings_of_one_vehicle_never_splice_two_uploads(embedded):
    mock = embedded.app.state.autopilot
    port = mock.gcs_url.rsplit(":", 1)[1]
    spellings = ["embedded", f"udpout:localhost:{port}"]
    # Missions of different lengths: a splice of the two would match neither.
    plans = [plan(embedded, waypoints={"count": 20 + 7 * i}) for i in range(2)]

    def upload(i: int):
        plan_id, _ = plans[i]
        return embedded.post(f"/plans/{plan_id}/upload", json={"target": spellings[i]})

    async def rounds() -> list[str]:
        failures = []
        async with mavsdk_ground_station(mock.gcs_url) as mavsdk:
            loop = asyncio.get_running_loop()
            with ThreadPoolExecutor(2) as pool:
                for round_ in range(20):
                    events_before = len(mock.events)
                    answers = await asyncio.gather(
                        *(loop.run_in_executor(pool, upload, i) for i in range(2))
                    )
                    held = [item_from(raw) for raw in await mavsdk.download_mission()]
                    reported = [
                        plans[i][1] for i, answer in enumerate(answers)
                        if answer.status_code == 200
                    ]
                    for answer in answers:
                        if answer.status_code == 200 and answer.json()["verified"] is not True:
                            failures.append(f"round {round_}: a 200 that was not verified")
                    # The uploads ran one after the other (a COUNT sent again restarts its
                    # own upload: one start), and the vehicle holds the last one.
                    events = [
                        (event[0], event[3]) for event in mock.events[events_before:]
                        if event[0].startswith("upload")
                    ]
                    uploads = [e for k, e in enumerate(events) if k == 0 or e != events[k - 1]]
                    completed = [count for kind, count in uploads if kind == "upload-complete"]
                    if uploads != [
                        (kind, count) for count in completed
                        for kind in ("upload-start", "upload-complete")
                    ]:
                        failures.append(f"round {round_}: interleaved transfers {events}")
                    if held not in reported or len(held) != completed[-1]:
                        failures.append(f"round {round_}: the vehicle holds {len(held)} items")
        return failures

    assert asyncio.run(asyncio.wait_for(rounds(), 120)) == []


@pytest.fixture
def silent_port():
    """A UDP port that receives and never answers, and what it has received."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as silent:
        silent.bind(("127.0.0.1", 0))
        silent.settimeout(0.2)
        yield silent


def received_anything(sock: socket.socket) -> bool:
    try:
        sock.recv(4096)
    except TimeoutError:
        return False
    return True


@pytest.mark.parametrize(
    "target",
    [
        "udpout:127.0.0.1:{open}",  # a port that listens
        "udpout:127.0.0.1:9",  # one that does not: the same answer, so nothing to scan with
        "tcp:127.0.0.1:{open}",
        "tcpin:0.0.0.0:{free}",  # would listen on every interface
        "udpin:127.0.0.1:{free}",
        "serial:/dev/ttyS0:57600",  # would open a device
        "udpout:drone.example:14550",  # would ask a name server
    ],
)
def test_a_target_the_operator_did_not_allow_is_refused_before_any_packet(
    embedded, assert_problem, silent_port, monkeypatch, target
):
    free = socket.socket()
    free.bind(("127.0.0.1", 0))
    free_port = free.getsockname()[1]
    free.close()
    target = target.format(open=silent_port.getsockname()[1], free=free_port)
    plan_id, _ = plan(embedded)

    def no_lookup(*args, **kwargs):
        raise AssertionError(f"the service looked up a name: {args}")

    monkeypatch.setattr(socket, "getaddrinfo", no_lookup)
    response = embedded.post(f"/plans/{plan_id}/upload", json={"target": target})
    problem = assert_problem(response, 403)
    assert problem["type"] == "urn:curveplan:problem:target-not-allowed"
    assert "CURVEPLAN_AUTOPILOT_TARGETS" in problem["detail"]
    monkeypatch.undo()
    assert not received_anything(silent_port)
    with socket.socket() as probe:  # nothing listens where the target asked to
        assert probe.connect_ex(("127.0.0.1", free_port)) != 0


def test_post_plan_with_a_target_not_allowed_stores_nothing(embedded, assert_problem):
    request = paper_example() | {"upload": {"target": "udpout:127.0.0.1:9"}}
    assert_problem(embedded.post("/plan", json=request), 403)
    assert embedded.get("/plans").json()["total"] == 0


def test_an_allowed_vehicle_is_reached_by_any_spelling_of_it(make_client):
    with MockAutopilot("udpin:127.0.0.1:0") as vehicle:
        port = vehicle.gcs_url.rsplit(":", 1)[1]
        client = make_client(autopilot_targets=[f"udpout:localhost:{port}"])
        plan_id, mission = plan(client)
        for spelling in (f"udpout://127.0.0.1:{port}", f"udpout:127.0.0.1:{port}"):
            answer = client.post(f"/plans/{plan_id}/upload", json={"target": spelling})
            assert answer.status_code == 200, answer.text
        assert vehicle.mission() == mission


def test_reads_of_the_vehicle_never_turn_uploads_away(make_client):
    client = make_client(
        api_keys=[KEY], autopilot_embedded=True, autopilot_address="udpin:127.0.0.1:0"
    )
    plans = [plan(client, AUTHORISED, waypoints={"count": 10 + i}) for i in range(10)]
    stop = threading.Event()
    read_statuses: list[int] = []

    def read_loop() -> None:
        while not stop.is_set():
            read_statuses.append(client.get("/autopilot/mission", headers=AUTHORISED).status_code)

    readers = [threading.Thread(target=read_loop) for _ in range(4)]
    for reader in readers:
        reader.start()
    try:
        upload_statuses = [
            client.post(f"/plans/{plan_id}/upload", json={}, headers=AUTHORISED).status_code
            for plan_id, _ in plans
        ]
    finally:
        stop.set()
        for reader in readers:
            reader.join(30)
    assert upload_statuses == [200] * 10
    assert read_statuses
    assert set(read_statuses) == {200}
    assert client.app.state.autopilot.mission() == plans[-1][1]


def test_the_service_answers_while_fifty_transfers_are_in_flight(make_client):
    silent = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(10)]
    try:
        for sock in silent:
            sock.bind(("127.0.0.1", 0))
        targets = [f"udpout:127.0.0.1:{sock.getsockname()[1]}" for sock in silent]
        client = make_client(autopilot_targets=targets)
        plan_ids = [plan(client)[0] for _ in range(50)]
        finished = threading.Event()
        statuses: list[int] = []

        def upload(i: int) -> None:
            body = {"target": targets[i % 10], "timeout_s": 3}
            statuses.append(client.post(f"/plans/{plan_ids[i]}/upload", json=body).status_code)
            finished.set()

        threads = [threading.Thread(target=upload, args=(i,)) for i in range(50)]
        for thread in threads:
            thread.start()
        # 10 run (one per vehicle), the rest wait in line or for a transfer thread: all are
        # still in flight.
        health = client.get("/health")
        listing = client.get("/plans?limit=5")
        answered_in_flight = not finished.is_set()
        for thread in threads:
            thread.join(30)
    finally:
        for sock in silent:
            sock.close()
    assert health.status_code == 200
    assert listing.status_code == 200
    assert answered_in_flight
    # Each vehicle was silent: the one running timed out, those in line ran out of time too,
    # and those still waiting for one of the 16 transfer threads were told to come back.
    assert len(statuses) == 50
    assert set(statuses) <= {504, 409, 503}
