"""``curveplan serve`` started as a command, for the tests that need a real server process."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from collections.abc import Iterator, Mapping
from contextlib import contextmanager


@contextmanager
def serve_command(
    settings: Mapping[str, str], *, own_session: bool = False
) -> Iterator[tuple[subprocess.Popen, int]]:
    """The running server (its log on ``stdout``) and its port, once it listens.

    ``settings`` are its ``CURVEPLAN_*`` variables by their lower-case names; no other
    ``CURVEPLAN_*`` variable of the test's shell reaches it. ``own_session``: its own process
    group, as a terminal starts a command. Killed at the end if it still runs."""
    env = {name: value for name, value in os.environ.items() if not name.startswith("CURVEPLAN_")}
    env |= {f"CURVEPLAN_{name.upper()}": value for name, value in settings.items()}
    process = subprocess.Popen(
        [sys.executable, "-m", "service.cli", "serve", "--port", "0"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=own_session,
    )
    try:
        for line in process.stdout:
            if found := re.search(r"http://127\.0\.0\.1:(\d+)", line):
                break
        else:
            raise AssertionError("the server did not start")
        yield process, int(found[1])
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
