"""``curveplan serve`` started as a command, for the tests that need a real server process.

:func:`serve_command` starts one and hands over its log pipe; :func:`serving_replicas` starts
several at once (replicas of one service, say on one PostgreSQL database) and keeps reading
their logs, so that a busy server never blocks on a full pipe, and a test can kill one.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import threading
from collections import deque
from collections.abc import Iterator, Mapping
from contextlib import ExitStack, contextmanager
from dataclasses import dataclass, field

#: Log lines a :class:`Replica` keeps, for the message of a test that fails.
LOG_TAIL = 200


def _start(settings: Mapping[str, str], own_session: bool) -> subprocess.Popen:
    """``curveplan serve`` on a port the OS chooses, with ``settings`` as its only
    ``CURVEPLAN_*`` variables."""
    env = {name: value for name, value in os.environ.items() if not name.startswith("CURVEPLAN_")}
    env |= {f"CURVEPLAN_{name.upper()}": value for name, value in settings.items()}
    return subprocess.Popen(
        [sys.executable, "-m", "service.cli", "serve", "--port", "0"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=own_session,
    )


def _port_once_listening(process: subprocess.Popen, log: deque[str] | None = None) -> int:
    """The port ``process`` logs once it listens (the lines before it go to ``log``)."""
    for line in process.stdout:
        if log is not None:
            log.append(line)
        if found := re.search(r"http://127\.0\.0\.1:(\d+)", line):
            return int(found[1])
    raise AssertionError("the server did not start" + ("".join(log) if log else ""))


def _end(process: subprocess.Popen) -> None:
    if process.poll() is None:
        process.kill()
    process.wait()


@contextmanager
def serve_command(
    settings: Mapping[str, str], *, own_session: bool = False
) -> Iterator[tuple[subprocess.Popen, int]]:
    """The running server (its log on ``stdout``) and its port, once it listens.

    ``settings`` are its ``CURVEPLAN_*`` variables by their lower-case names; no other
    ``CURVEPLAN_*`` variable of the test's shell reaches it. ``own_session``: its own process
    group, as a terminal starts a command. Killed at the end if it still runs."""
    process = _start(settings, own_session)
    try:
        yield process, _port_once_listening(process)
    finally:
        _end(process)


@dataclass
class Replica:
    """One running ``curveplan serve``: where it listens, and the last lines of its log."""

    process: subprocess.Popen
    port: int
    log: deque[str] = field(default_factory=lambda: deque(maxlen=LOG_TAIL))

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def kill(self) -> None:
        """SIGKILL, as the OOM killer or a lost machine ends it: no shutdown of any kind."""
        self.process.kill()
        self.process.wait()

    def tail(self) -> str:
        return "".join(self.log)


def _keep_reading(replica: Replica) -> None:
    for line in replica.process.stdout:
        replica.log.append(line)


@contextmanager
def serving_replicas(count: int, settings: Mapping[str, str]) -> Iterator[list[Replica]]:
    """``count`` servers with the same ``settings``, started at once, once all listen; each
    on a port of its own. Killed at the end, those still running."""
    with ExitStack() as stack:
        processes = []
        for _ in range(count):
            processes.append(process := _start(settings, own_session=False))
            stack.callback(_end, process)
        replicas = []
        for process in processes:
            log: deque[str] = deque(maxlen=LOG_TAIL)
            replicas.append(replica := Replica(process, _port_once_listening(process, log), log))
            threading.Thread(target=_keep_reading, args=(replica,), daemon=True).start()
        yield replicas
