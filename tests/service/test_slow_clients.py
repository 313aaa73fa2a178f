"""A served API closes the connections of clients that stall: headers that never end, bodies
that stop coming; and refuses an unauthenticated body from its headers alone, before the body
is sent. Against a real ``curveplan serve`` on loopback, with raw sockets: what a slowloris
does cannot be done through an HTTP client.

The server's timeouts are lowered to half a second through its ``CURVEPLAN_*`` variables (the
only way to configure a server started as a command), so each case waits a second, not the
default ten or twenty seconds.
"""

from __future__ import annotations

import json
import socket
import threading
import time
from collections.abc import Iterator

import pytest

from service.settings import Settings

from .serving import serve_command

API_KEY = "slow-client-key-41d2"
HEADER_TIMEOUT_S = 0.5
BODY_IDLE_TIMEOUT_S = 0.5
BODY_TIMEOUT_S = 2.0
#: How much later than its timeout a close may come on a loaded machine.
SLACK_S = 4.0


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[str, int]]:
    """``(host, port)`` of a ``curveplan serve`` with short timeouts and an API key."""
    settings = {
        "database": str(tmp_path_factory.mktemp("slow") / "plans.sqlite3"),
        "autopilot_embedded": "false",
        "planning_workers": "0",
        "api_keys": API_KEY,
        "header_timeout_s": str(HEADER_TIMEOUT_S),
        "body_idle_timeout_s": str(BODY_IDLE_TIMEOUT_S),
        "body_timeout_s": str(BODY_TIMEOUT_S),
    }
    with serve_command(settings) as (process, port):
        # Keep reading its log, so that a full pipe never stalls the server.
        threading.Thread(target=process.stdout.read, daemon=True).start()
        yield "127.0.0.1", port


def connect(server: tuple[str, int]) -> socket.socket:
    # The socket's own timeout only ends a test whose server never closes.
    return socket.create_connection(server, timeout=HEADER_TIMEOUT_S + SLACK_S + 5)


def read_until_closed(sock: socket.socket) -> tuple[bytes, float]:
    """Everything the server sends until it closes, and how long that took."""
    started = time.monotonic()
    received = b""
    while True:
        try:
            chunk = sock.recv(65536)
        except ConnectionResetError:
            break
        if not chunk:
            break
        received += chunk
    return received, time.monotonic() - started


def read_answer(sock: socket.socket) -> int:
    """Read one answer (with a Content-Length) off a connection that stays open; its status."""
    received = b""
    while b"\r\n\r\n" not in received:
        received += sock.recv(65536)
    status, headers, body = answer_of(received)
    while len(body) < int(headers["content-length"]):
        body += sock.recv(65536)
    return status


def answer_of(raw: bytes) -> tuple[int, dict[str, str], bytes]:
    head, _, body = raw.partition(b"\r\n\r\n")
    status_line, *lines = head.decode("latin-1").split("\r\n")
    headers = {k.lower(): v.strip() for k, v in (line.split(":", 1) for line in lines)}
    return int(status_line.split()[1]), headers, body


def test_a_connection_that_sends_nothing_is_closed(server):
    with connect(server) as sock:
        received, waited = read_until_closed(sock)
    assert received == b""
    assert HEADER_TIMEOUT_S * 0.8 <= waited <= HEADER_TIMEOUT_S + SLACK_S


def test_half_a_header_then_silence_is_closed(server):
    with connect(server) as sock:
        sock.sendall(b"POST /plan HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Le")
        received, waited = read_until_closed(sock)
    assert received == b""  # no request yet: nothing to answer
    assert HEADER_TIMEOUT_S * 0.8 <= waited <= HEADER_TIMEOUT_S + SLACK_S


def test_a_header_trickled_a_byte_at_a_time_is_closed_all_the_same(server):
    request = b"GET /health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Padding: " + b"a" * 1000
    started = time.monotonic()
    with connect(server) as sock:
        try:
            for byte in request:
                sock.sendall(bytes([byte]))
                time.sleep(0.05)  # a tenth of the timeout: every pause is short
        except (BrokenPipeError, ConnectionResetError):
            pass
        read_until_closed(sock)
    assert time.monotonic() - started <= HEADER_TIMEOUT_S + SLACK_S


def test_a_body_that_stalls_is_a_408_and_the_connection_closes(server):
    with connect(server) as sock:
        sock.sendall(
            b"POST /plan HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
            + f"Authorization: Bearer {API_KEY}\r\n".encode()
            + b"Content-Length: 1000\r\n\r\n"
            + b'{"grid": {'
        )
        received, waited = read_until_closed(sock)
    status, headers, body = answer_of(received)
    assert status == 408
    assert headers["content-type"] == "application/problem+json"
    assert headers["connection"] == "close"
    assert json.loads(body)["type"] == "urn:curveplan:problem:body-timeout"
    assert BODY_IDLE_TIMEOUT_S * 0.8 <= waited <= BODY_IDLE_TIMEOUT_S + SLACK_S


def test_a_keep_alive_connection_may_pause_between_requests(server):
    """The header timeout counts from a request's first byte, not from the last answer: idling
    between requests is the keep-alive timeout's business (5 s)."""
    request = b"GET /health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"
    with connect(server) as sock:
        sock.sendall(request)
        assert read_answer(sock) == 200
        time.sleep(HEADER_TIMEOUT_S * 2)
        sock.sendall(request)
        assert read_answer(sock) == 200


def test_an_unauthenticated_body_is_refused_before_it_is_sent(server):
    """31 MiB announced, 64 KiB sent: the 401 comes at once, long before any body timeout, and
    the connection closes without waiting for the rest."""
    with connect(server) as sock:
        sock.sendall(
            b"POST /plan HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
            + f"Content-Length: {31 * 1024 * 1024}\r\n\r\n".encode()
            + b"[" * 65536
        )
        received, waited = read_until_closed(sock)
    status, headers, body = answer_of(received)
    assert status == 401
    assert headers["www-authenticate"] == "Bearer"
    assert json.loads(body)["errors"][0]["field"] == "authorization"
    assert waited < BODY_IDLE_TIMEOUT_S  # answered from the headers, not after a timeout


def test_the_default_timeouts_leave_slow_links_time():
    settings = Settings()
    assert (settings.header_timeout_s, settings.body_idle_timeout_s) == (10.0, 20.0)
    assert settings.body_timeout_s == 120.0  # 32 MiB at about 2 Mbit/s
