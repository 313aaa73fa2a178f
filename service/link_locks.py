"""Which replica owns an autopilot link: a PostgreSQL advisory lock per target, held for a transfer.

Within one process, :class:`~mavlink.gcs.vehicles.VehicleLinks` lends each vehicle's link to one
operation at a time. Replicas sharing a PostgreSQL store are separate processes, and two ground
stations talking to one vehicle at once splice their missions; so on PostgreSQL a replica holds a
session-level advisory lock on the target while it uploads there, and another replica's upload
to it is refused (:class:`LinkHeldElsewhere`, a 409 ``link-busy``) rather than interleaved.

The lock
    ``pg_try_advisory_lock(LINK_LOCK_CLASS, link_key(url))``, two-key form: the first key is
    :data:`LINK_LOCK_CLASS`, apart from the store's own
    :data:`service.store.postgres.LOCK_CLASS`; the second, :func:`link_key`, the first four
    bytes of the SHA-256 of the target's canonical URL (:attr:`mavlink.gcs.vehicles.Vehicle.url`,
    as :mod:`service.targets` resolves it: ``udpout:127.0.0.1:14550`` however it was spelt),
    read as a signed big-endian integer. SHA-256 rather than Python's ``hash()`` (salted per
    process) or CRC32 (easy to collide on purpose): every replica computes the same key, and an
    operator can compute it in SQL (see :func:`link_key`). A collision between two targets only
    makes one wait for the other's transfer: it errs towards refusing, never towards sharing.

The connection
    Each held key has a connection of its own (:meth:`service.store.postgres.PostgresStore.connect`,
    outside the pool), opened when the replica's first transfer to the target starts and closed
    when its last one ends. Transfers to one target within a replica share it (a count), so the
    in-process line still orders them; a pooled connection would be lent to others mid-transfer
    and a session lock would outlive the transfer on it.

Release
    ``pg_advisory_unlock`` when the replica's last transfer to the target ends, then the
    connection closes. A replica that dies (even by SIGKILL) loses its connections, and the
    server drops a dead session's locks: no link stays owned by a process that is gone.

With SQLite there is one replica; :class:`LinkLocks` itself holds nothing, and the in-process
line stays the only guard.
"""

from __future__ import annotations

import hashlib
import logging
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING

from mavlink.errors import LinkBusy
from service.store import PlanStore, StoreUnavailableError

if TYPE_CHECKING:  # the driver is loaded only by a service on PostgreSQL
    import psycopg

logger = logging.getLogger(__name__)

#: First key of every link lock ("clnk" as a 32-bit integer); the store's is "cpln".
LINK_LOCK_CLASS = 0x636C6E6B


def link_key(target: str) -> int:
    """The second key of ``target``'s lock: SHA-256 of its canonical URL, first four bytes,
    signed. In SQL: ``('x' || left(encode(sha256(convert_to(URL, 'UTF8')), 'hex'), 8))
    ::bit(32)::int``."""
    return int.from_bytes(hashlib.sha256(target.encode()).digest()[:4], "big", signed=True)


class LinkHeldElsewhere(LinkBusy):
    """Another replica is transferring to the target; answered as any busy link is (409)."""


class LinkLocks:
    """The links this replica owns across replicas: here none, as with SQLite there is only
    this one (the in-process line orders its transfers)."""

    @contextmanager
    def hold(self, target: str) -> Iterator[None]:
        """Own ``target`` (a canonical URL) for the block; :class:`LinkHeldElsewhere` when
        another replica does."""
        yield

    def close(self) -> None:
        """Release whatever is still held (nothing should be, once transfers have ended)."""

    def __enter__(self) -> LinkLocks:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


@dataclass
class _Held:
    connection: psycopg.Connection
    target: str
    transfers: int = 1


class PostgresLinkLocks(LinkLocks):
    """Link locks in the PostgreSQL database ``connect`` opens connections to (autocommit);
    ``location`` names it in errors, never with a password."""

    def __init__(self, connect: Callable[[], psycopg.Connection], location: str) -> None:
        self._connect = connect
        self._location = location
        # One guard for taking and releasing: each is one round trip on loopback, and a
        # transfer (seconds) runs outside it.
        self._guard = threading.Lock()
        self._held: dict[int, _Held] = {}

    @contextmanager
    def hold(self, target: str) -> Iterator[None]:
        key = link_key(target)
        with self._guard:
            held = self._held.get(key)
            if held is None:
                self._held[key] = held = _Held(self._take(target, key), target)
            else:
                held.transfers += 1
        try:
            yield
        finally:
            with self._guard:
                held.transfers -= 1
                if held.transfers == 0 and self._held.get(key) is held:
                    del self._held[key]
                    self._release(held, key)

    def _take(self, target: str, key: int) -> psycopg.Connection:
        """A new connection holding ``key``'s lock; :class:`LinkHeldElsewhere` when another
        session holds it, :class:`StoreUnavailableError` when the database cannot say."""
        import psycopg

        try:
            connection = self._connect()
        except psycopg.Error as exc:
            raise StoreUnavailableError(
                f"{self._location}: cannot lock the link to {target}: {exc}"
            ) from exc
        try:
            taken = connection.execute(
                "SELECT pg_try_advisory_lock(%s, %s)", (LINK_LOCK_CLASS, key)
            ).fetchone()[0]
        except psycopg.Error as exc:
            connection.close()
            raise StoreUnavailableError(
                f"{self._location}: cannot lock the link to {target}: {exc}"
            ) from exc
        if not taken:
            connection.close()
            raise LinkHeldElsewhere(
                f"{target} is busy: another replica of this service is transferring to it; "
                "try again when that transfer has finished"
            )
        return connection

    def _release(self, held: _Held, key: int) -> None:
        """Unlock and close; a lock found gone means the connection dropped mid-transfer, when
        another replica could have begun one too: worth a warning in the log."""
        import psycopg

        try:
            released = held.connection.execute(
                "SELECT pg_advisory_unlock(%s, %s)", (LINK_LOCK_CLASS, key)
            ).fetchone()[0]
        except psycopg.Error:
            released = False
        finally:
            held.connection.close()
        if not released:
            logger.warning(
                "the lock on the link to %s was lost during its transfer (the connection to "
                "%s dropped); another replica may have transferred to it meanwhile",
                held.target, self._location,
            )

    def close(self) -> None:
        with self._guard:
            held, self._held = list(self._held.values()), {}
        for each in held:
            each.connection.close()  # the server drops the session's locks


def link_locks_for(store: PlanStore) -> LinkLocks:
    """The link locks replicas sharing ``store`` need: advisory locks in its database when it
    is PostgreSQL, none for SQLite (one replica)."""
    connect = getattr(store, "connect", None)  # only PostgresStore opens connections of its own
    if connect is None:
        return LinkLocks()
    return PostgresLinkLocks(connect, store.location)
