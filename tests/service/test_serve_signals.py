"""``curveplan serve`` ends with its planning workers however it is told to: Ctrl-C in a
terminal, SIGINT or SIGTERM from a supervisor, or SIGKILL, after which the workers notice."""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx
import pytest

from service.app import SHUTDOWN_GRACE_S
from service.schemas import paper_example

from .serving import serve_command

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")

#: How long the processes may take to end: "within a few seconds" of the signal.
STOP_WITHIN_S = 10.0


def _parent_of(pid: int) -> int | None:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    # "pid (comm) state ppid ...": comm may hold spaces and parentheses, so split after it.
    fields = stat.rpartition(")")[2].split()
    return None if fields[0] == "Z" else int(fields[1])


def _children_of(pid: int) -> set[int]:
    """The live children of ``pid``: its planning workers and multiprocessing's helper."""
    return {int(p.name) for p in Path("/proc").iterdir() if p.name.isdigit()
            and _parent_of(int(p.name)) == pid}


def _running(pids: set[int]) -> set[int]:
    return {pid for pid in pids if _parent_of(pid) is not None}


def _wait_until_gone(pids: set[int]) -> set[int]:
    deadline = time.monotonic() + STOP_WITHIN_S
    while _running(pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    return _running(pids)


@contextmanager
def served(
    tmp_path: Path, workers: int = 2, **settings: str
) -> Iterator[tuple[subprocess.Popen, set[int], str]]:
    """A ``curveplan serve`` that has planned once, in its own process group (as a terminal
    starts a command), the processes it started, and its base URL; ``settings`` are more
    ``CURVEPLAN_*`` variables, by their lower-case names."""
    settings = {
        "database": str(tmp_path / "plans.sqlite3"),
        "autopilot_address": "udpin:127.0.0.1:0",
        "planning_workers": str(workers),
        **settings,
    }
    children: set[int] = set()
    try:
        with serve_command(settings, own_session=True) as (server, port):
            base_url = f"http://127.0.0.1:{port}"
            with httpx.Client(base_url=base_url, timeout=30) as http:
                assert http.post("/plan", json=paper_example()).status_code == 201
            children = _children_of(server.pid)
            assert len(children) >= workers, children
            yield server, children, base_url
    finally:
        for pid in _running(children):  # only if a test failed: leave no process behind
            os.kill(pid, signal.SIGKILL)


def _stopped_quietly(server: subprocess.Popen, signum: int = signal.SIGINT) -> None:
    """The server shut down in order; uvicorn then exits 0 or, as a process ended by the
    signal it was sent reports it, re-raises the signal (SIGTERM does: -15)."""
    log = server.communicate(timeout=STOP_WITHIN_S)[0]
    assert server.returncode in (0, -signum), log
    assert "Traceback" not in log
    assert "Application shutdown complete" in log


def test_ctrl_c_stops_the_served_api_and_its_workers_quietly(tmp_path):
    """Ctrl-C in a terminal interrupts the whole process group: server and workers alike."""
    with served(tmp_path) as (server, children, _):
        os.killpg(server.pid, signal.SIGINT)
        _stopped_quietly(server)
        assert _wait_until_gone(children) == set()


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_signal_to_the_server_alone_stops_it_and_its_workers(tmp_path, signum):
    """What a supervisor or ``timeout --signal=INT`` sends: to the server's process only."""
    with served(tmp_path) as (server, children, _):
        server.send_signal(signum)
        _stopped_quietly(server, signum)
        assert _wait_until_gone(children) == set()


def test_workers_of_a_killed_server_exit_by_themselves(tmp_path):
    """SIGKILL (the OOM killer, a supervisor's last resort) gives the server no chance to stop
    its workers: they notice it is gone."""
    with served(tmp_path) as (server, children, _):
        server.kill()
        server.wait()
        assert _wait_until_gone(children) == set()


def test_ctrl_c_during_an_upload_to_a_silent_vehicle_stops_within_the_grace(tmp_path):
    """The upload would wait a minute for its vehicle: the stop cancels it after the grace."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as silent:
        silent.bind(("127.0.0.1", 0))
        target = f"udpout:127.0.0.1:{silent.getsockname()[1]}"
        with (
            served(tmp_path, autopilot_targets=target) as (server, children, base_url),
            httpx.Client(base_url=base_url, timeout=90) as http,
        ):
            plan_id = http.post("/plan", json=paper_example()).json()["id"]
            body = {"target": target, "timeout_s": 60}

            def upload() -> None:
                # The stop closes the connection: no answer is expected.
                with contextlib.suppress(httpx.HTTPError):
                    http.post(f"/plans/{plan_id}/upload", json=body)

            uploading = threading.Thread(target=upload)
            uploading.start()
            deadline = time.monotonic() + 10
            while http.get(f"/plans/{plan_id}/upload").status_code != 200:
                assert time.monotonic() < deadline, "the upload never started"
                time.sleep(0.05)
            os.killpg(server.pid, signal.SIGINT)
            server.communicate(timeout=SHUTDOWN_GRACE_S + STOP_WITHIN_S)
            uploading.join(STOP_WITHIN_S)
            assert _wait_until_gone(children) == set()
