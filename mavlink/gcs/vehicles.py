"""The vehicles a ground station talks to: who a URL names, and one link to each.

A vehicle is where it is (the transport with an IPv4 address and port, or a serial device) and
who it is there (its MAVLink system and component), whatever the URL's spelling:
``udpout:127.0.0.1:14550``, ``udpout:localhost:14550`` and ``udpout://127.0.0.1:14550`` are one
vehicle. Two links to one vehicle are two ground stations that both speak as 255/190: the
vehicle cannot tell their messages apart, and two uploads at once splice into a mission that
neither sent.

So :class:`VehicleLinks` keeps one :class:`~mavlink.gcs.client.MissionClient` per vehicle, opened on
first use and kept (with the round trip it measured) for the next operations, and lends it to one
operation at a time, in the order the operations asked (FIFO)::

    links = VehicleLinks()
    with links.session(vehicle_at("udpout:localhost:14550"), timeout_s=30) as client:
        client.upload(items)

Every operation has a time limit, counted from when it asked (``started``), that bounds all of
it: the wait for its turn, the TCP connect, the wait for a listening link's first peer, and the
transfer, which is cancelled when the limit passes (the vehicle keeps its previous mission). A
vehicle has at most ``max_waiting`` operations in line behind the running one; one more, or one
whose limit passes while it waits, is refused with :class:`~mavlink.errors.LinkBusy`.
"""

from __future__ import annotations

import ipaddress
import os
import socket
import threading
import time
from collections import deque
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace

from mavlink.errors import LinkBusy, LinkError, TransferCancelled, TransferTimeout
from mavlink.gcs.client import MissionClient
from mavlink.protocol.link import LinkAddress, parse_url
from mavlink.protocol.timing import Timing

#: Operations that may wait in line for one vehicle behind the one running.
DEFAULT_MAX_WAITING = 4
#: How long :meth:`VehicleLinks.close` lets a cancelled operation take to end.
_CLOSE_WAIT_S = 5.0


@dataclass(frozen=True, slots=True)
class Vehicle:
    """One vehicle: its endpoint (a socket's host as an IPv4 address, a serial device by its
    real path) and its MAVLink system and component there."""

    address: LinkAddress
    system: int = 1
    component: int = 1

    @property
    def url(self) -> str:
        """The canonical URL of the endpoint, e.g. ``udpout:127.0.0.1:14550``."""
        return self.address.url


def resolve_host(host: str) -> str:
    """``host`` as an IPv4 address: a dotted-quad literal as it is, ``localhost`` as 127.0.0.1
    (RFC 6761), any other name by the system's resolver, which may block for seconds."""
    try:
        return str(ipaddress.IPv4Address(host))
    except ValueError:
        pass
    if host.lower() == "localhost":
        return "127.0.0.1"
    try:
        found = socket.getaddrinfo(host, None, socket.AF_INET)
    except socket.gaierror as exc:
        raise LinkError(f"cannot resolve the host {host!r}: {exc.strerror}") from exc
    return found[0][4][0]


def vehicle_at(
    url: str,
    *,
    system: int = 1,
    component: int = 1,
    resolve: Callable[[str], str] = resolve_host,
) -> Vehicle:
    """The vehicle ``url`` names (see :mod:`mavlink.protocol.link` for the forms); ``resolve`` turns
    a host into an IPv4 address (:func:`resolve_host` by default)."""
    address = parse_url(url)
    if address.kind == "serial":
        address = replace(address, device=os.path.realpath(address.device))
    else:
        address = replace(address, host=resolve(address.host))
    return Vehicle(address, system, component)


class _Line:
    """The operations of one vehicle: one runs, the others wait in arrival order."""

    def __init__(self, vehicle: Vehicle, max_waiting: int) -> None:
        self.vehicle = vehicle
        self.client: MissionClient | None = None
        self._max_waiting = max_waiting
        self._turn = threading.Condition()
        self._waiting: deque[object] = deque()
        self._running = False
        self._closed = False

    def enter(self, deadline: float) -> None:
        """Return once it is this caller's turn; :class:`LinkBusy` when the line is full or
        ``deadline`` (``time.monotonic()``) passes first, :class:`LinkError` once closed."""
        with self._turn:
            self._refuse_if_closed()
            if not self._running and not self._waiting:
                self._running = True
                return
            # Counted with the one running: the moment it leaves, the next in line has yet to
            # take its turn, and the caller that just left may already be asking again.
            if len(self._waiting) + self._running > self._max_waiting:
                raise LinkBusy(
                    f"{self.vehicle.url} is busy: one mission transfer runs and "
                    f"{len(self._waiting)} wait for their turn; try again when they are done"
                )
            ticket = object()
            self._waiting.append(ticket)
            try:
                while self._running or self._waiting[0] is not ticket:
                    self._refuse_if_closed()
                    remaining = deadline - time.monotonic()
                    if remaining <= 0:
                        raise LinkBusy(
                            f"{self.vehicle.url} stayed busy with other mission transfers "
                            "for all of this one's time limit"
                        )
                    self._turn.wait(remaining)
                self._refuse_if_closed()
            except BaseException:
                self._waiting.remove(ticket)
                self._turn.notify_all()  # the next in line may be behind this ticket
                raise
            self._waiting.popleft()
            self._running = True

    def _refuse_if_closed(self) -> None:
        if self._closed:
            raise LinkError(f"the link to {self.vehicle.url} is closed: the service is stopping")

    def leave(self) -> None:
        with self._turn:
            self._running = False
            self._turn.notify_all()

    def close(self, within: float) -> None:
        """Turn every waiting operation away, cancel the running one, and once it has ended
        (or ``within`` seconds have passed) close the link."""
        with self._turn:
            self._closed = True
            self._turn.notify_all()
            if self.client is not None:
                self.client.cancel()
            self._turn.wait_for(lambda: not self._running, within)
            if self.client is not None and not self._running:
                self.client.close()
                self.client = None


class VehicleLinks:
    """One link per vehicle, lent to one operation at a time (see the module docstring).

    ``signing_key``: MAVLink 2 signing for every link. ``timing``: the clients' timeouts and
    patience. Lines are kept for every vehicle used: a service uses the few it is allowed.
    """

    def __init__(
        self,
        *,
        signing_key: bytes | str | None = None,
        timing: Timing | None = None,
        max_waiting: int = DEFAULT_MAX_WAITING,
    ) -> None:
        self._signing_key = signing_key
        self._timing = timing
        self._max_waiting = max_waiting
        self._lines: dict[Vehicle, _Line] = {}
        self._guard = threading.Lock()
        self._closed = False

    def __enter__(self) -> VehicleLinks:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _line(self, vehicle: Vehicle) -> _Line:
        with self._guard:
            if self._closed:
                raise LinkError(f"the link to {vehicle.url} is closed: the service is stopping")
            line = self._lines.get(vehicle)
            if line is None:
                line = self._lines[vehicle] = _Line(vehicle, self._max_waiting)
            return line

    @contextmanager
    def session(
        self, vehicle: Vehicle, timeout_s: float, *, started: float | None = None
    ) -> Iterator[MissionClient]:
        """The vehicle's client for one operation, within ``timeout_s`` seconds of ``started``
        (``time.monotonic()``; default now)."""
        deadline = (time.monotonic() if started is None else started) + timeout_s
        line = self._line(vehicle)
        line.enter(deadline)
        try:
            if line.client is None:
                line.client = self._connect(vehicle, deadline, timeout_s)
            client = line.client
            client.deadline = deadline
            try:
                yield client
            except TransferCancelled as exc:
                if time.monotonic() < deadline:
                    raise
                raise TransferTimeout(
                    f"the operation on {vehicle.url} did not finish within its time limit of "
                    f"{timeout_s:g} s; it was cancelled and the vehicle keeps its previous mission",
                    result=exc.result,
                ) from exc
            except LinkError:
                # A broken link (a closed TCP connection, a vanished device) is opened anew
                # by the next operation.
                line.client = None
                client.close()
                raise
            finally:
                client.deadline = None
        finally:
            line.leave()

    def _connect(self, vehicle: Vehicle, deadline: float, timeout_s: float) -> MissionClient:
        try:
            return MissionClient.connect(
                vehicle.url,
                signing_key=self._signing_key,
                target_system=vehicle.system,
                target_component=vehicle.component,
                timing=self._timing,
                connect_timeout=max(deadline - time.monotonic(), 0.001),
            )
        except LinkError as exc:
            if time.monotonic() < deadline:
                raise
            raise TransferTimeout(
                f"{vehicle.url} could not be connected to within the time limit of "
                f"{timeout_s:g} s"
            ) from exc

    def close(self) -> None:
        """Cancel the operations running, let them end, and close every link; operations
        that still ask are refused with :class:`LinkError`."""
        with self._guard:
            self._closed = True
            lines = list(self._lines.values())
        for line in lines:
            line.close(_CLOSE_WAIT_S)
