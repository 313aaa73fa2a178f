"""A throwaway PostgreSQL server for the tests, on a free loopback port, gone when they end.

:func:`throwaway_postgres` finds the server's programs (``pg_config --bindir``, Debian's
``/usr/lib/postgresql/*/bin``, ``PATH``), runs ``initdb`` into a temporary folder, starts the
server with ``pg_ctl`` on 127.0.0.1 only (its Unix socket in that folder, never in
``/var/run``), waits until it accepts connections, creates a database and yields the server.
When the block ends, even by an exception, the server is stopped (``pg_ctl stop -m immediate``:
nothing in it is worth a clean shutdown) and the folder removed.

The stop is done by a small watchdog process started before ``initdb``, which waits for this
process to close a pipe: it does so when the block ends, and the kernel does so when this
process dies however it dies (even SIGKILL), so no server outlives the test run.

PostgreSQL refuses to run as root; as root, every server program runs as the ``postgres`` user
(which Debian's package creates) through ``runuser``, and the folder is given to that user.
Durability is turned off (``fsync=off``): the server and its data live as long as one test run.
"""

from __future__ import annotations

import glob
import itertools
import json
import os
import pwd
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import psycopg

#: What a machine without the server needs (the tests say it when they skip or fail).
INSTALL_HINT = (
    "PostgreSQL's server programs (initdb, pg_ctl, postgres) were not found by pg_config "
    "--bindir, in /usr/lib/postgresql/*/bin or on PATH; install them, e.g. as root: "
    "apt-get install -y postgresql"
)

#: The user the server runs as when the tests run as root.
SERVER_USER = "postgres"

#: The role and the database every test server has.
ROLE = "curveplan"
DATABASE = "curveplan"

START_TIMEOUT_S = 60.0


class PostgresMissingError(RuntimeError):
    """This machine cannot run a throwaway PostgreSQL; the message says what to install."""


def _has_server(bindir: Path) -> bool:
    return all((bindir / name).is_file() for name in ("initdb", "pg_ctl", "postgres"))


def find_bindir() -> Path | None:
    """The folder holding ``initdb``, ``pg_ctl`` and ``postgres``, or ``None``."""
    candidates: list[Path] = []
    if pg_config := shutil.which("pg_config"):
        done = subprocess.run(
            [pg_config, "--bindir"], capture_output=True, text=True, check=False
        )
        if done.returncode == 0:
            candidates.append(Path(done.stdout.strip()))
    # Debian's: /usr/lib/postgresql/15/bin; the newest version first.
    debian = glob.glob("/usr/lib/postgresql/*/bin")
    candidates += sorted(
        map(Path, debian),
        key=lambda p: int(p.parent.name) if p.parent.name.isdigit() else 0,
        reverse=True,
    )
    if initdb := shutil.which("initdb"):
        candidates.append(Path(initdb).resolve().parent)
    return next((bindir for bindir in candidates if _has_server(bindir)), None)


def _as_server_user() -> list[str]:
    """The prefix that runs a server program as a user PostgreSQL accepts."""
    if os.geteuid() != 0:
        return []
    try:
        pwd.getpwnam(SERVER_USER)
    except KeyError:
        raise PostgresMissingError(
            f"running as root, and there is no {SERVER_USER!r} user to run PostgreSQL as "
            "(Debian's postgresql package creates it)"
        ) from None
    if shutil.which("runuser") is None:
        raise PostgresMissingError("running as root, and runuser (util-linux) is missing")
    return ["runuser", "-u", SERVER_USER, "--"]


def free_port() -> int:
    """A loopback TCP port nothing listens on now (the server may still lose a race for it)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@dataclass
class PostgresServer:
    """A running throwaway server: ``url()`` of its databases, and fresh ones on demand."""

    port: int
    root: Path
    _names: Iterator[int] = field(default_factory=itertools.count)

    def url(self, database: str = DATABASE) -> str:
        return f"postgresql://{ROLE}@127.0.0.1:{self.port}/{database}"

    def _admin(self) -> psycopg.Connection:
        return psycopg.connect(self.url("postgres"), autocommit=True)

    def create_database(self) -> str:
        """The URL of a new, empty database (a copy of ``template1``; some 20 ms)."""
        name = f"test_{os.getpid()}_{next(self._names)}"
        with self._admin() as admin:
            admin.execute(f'CREATE DATABASE "{name}" OWNER {ROLE}')
        return self.url(name)

    def drop_database(self, url: str) -> None:
        """Drop the database at ``url``, closing any connection a test left open to it."""
        name = url.rsplit("/", 1)[1]
        with self._admin() as admin:
            admin.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')


def _run(command: list[str], what: str) -> None:
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f"{what} failed ({done.returncode}): {done.stderr or done.stdout}")


def _start_watchdog(stop: list[str], root: Path) -> subprocess.Popen:
    """The process that stops the server and removes ``root`` once our end of its pipe
    closes. In a session of its own, so a Ctrl-C to the test run does not stop it first."""
    return subprocess.Popen(
        [sys.executable, __file__, "--watch", json.dumps({"stop": stop, "root": str(root)})],
        stdin=subprocess.PIPE,
        start_new_session=True,
    )


def _watch(orders: str) -> None:
    """The watchdog: wait for the pipe to close, then stop the server and remove its folder."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    what = json.loads(orders)
    try:
        sys.stdin.buffer.read()
    finally:
        root = Path(what["root"])
        if (root / "data" / "postmaster.pid").exists():
            subprocess.run(what["stop"], capture_output=True, check=False, timeout=60)
        shutil.rmtree(root, ignore_errors=True)


def _wait_until_accepting(url: str, log: Path) -> None:
    deadline = time.monotonic() + START_TIMEOUT_S
    while True:
        try:
            psycopg.connect(url, connect_timeout=2).close()
            return
        except psycopg.OperationalError as exc:
            if time.monotonic() > deadline:
                reason = f"PostgreSQL accepted no connection: {exc}\n{_tail(log)}"
                raise RuntimeError(reason) from exc
            time.sleep(0.05)


def _tail(log: Path, lines: int = 20) -> str:
    try:
        return "\n".join(log.read_text(errors="replace").splitlines()[-lines:])
    except OSError:
        return "(no server log)"


@contextmanager
def throwaway_postgres(bindir: Path | None = None) -> Iterator[PostgresServer]:
    """Start a PostgreSQL server for the block; :class:`PostgresMissingError` when none can
    run here."""
    bindir = bindir if bindir is not None else find_bindir()
    if bindir is None:
        raise PostgresMissingError(INSTALL_HINT)
    prefix = _as_server_user()
    # As root, /tmp rather than $TMPDIR: the server's user must be able to reach the folder.
    root = Path(tempfile.mkdtemp(prefix="curveplan-pg-", dir="/tmp" if prefix else None))
    data, sockets, log = root / "data", root / "sockets", root / "server.log"
    sockets.mkdir()
    if prefix:
        user = pwd.getpwnam(SERVER_USER)
        for path in (root, sockets):
            os.chown(path, user.pw_uid, user.pw_gid)
    pg_ctl = [*prefix, str(bindir / "pg_ctl"), "-D", str(data)]
    watchdog = _start_watchdog([*pg_ctl, "stop", "-m", "immediate", "-w"], root)
    try:
        _run(
            [*prefix, str(bindir / "initdb"), "-D", str(data), "-U", ROLE, "--auth=trust",
             "--no-locale", "-E", "UTF8", "--no-sync", "--no-instructions"],
            "initdb",
        )
        for attempt in itertools.count(1):
            port = free_port()
            options = (
                f"-c listen_addresses=127.0.0.1 -p {port} -k {sockets} -c fsync=off "
                "-c synchronous_commit=off -c full_page_writes=off -c max_connections=200"
            )
            done = subprocess.run(
                [*pg_ctl, "-l", str(log), "-o", options, "-w", "-t", str(int(START_TIMEOUT_S)),
                 "start"],
                capture_output=True, text=True, check=False,
            )
            if done.returncode == 0:
                break
            if attempt == 3:  # another process took the port each time, or worse
                raise RuntimeError(f"pg_ctl start failed: {done.stderr}\n{_tail(log)}")
        server = PostgresServer(port, root)
        _wait_until_accepting(server.url("postgres"), log)
        with server._admin() as admin:
            admin.execute(f"CREATE DATABASE {DATABASE} OWNER {ROLE}")
        yield server
    finally:
        assert watchdog.stdin is not None
        watchdog.stdin.close()  # the watchdog stops the server and removes the folder
        try:
            watchdog.wait(timeout=90)
        except subprocess.TimeoutExpired:
            watchdog.kill()
            watchdog.wait()


if __name__ == "__main__" and sys.argv[1:2] == ["--watch"]:
    _watch(sys.argv[2])
