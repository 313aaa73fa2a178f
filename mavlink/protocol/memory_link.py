"""An in-memory link pair: real MAVLink 2 frames, no sockets, simulated time and faults.

Like httpx's mock transport, it lets the mission client and the mock autopilot talk inside one
process exactly as they would over a radio: each message is encoded by pymavlink into bytes
(signed, when a key is set), crosses a :class:`~mavlink.protocol.faults.FaultModel` that may lose,
duplicate, delay or reorder it, and is parsed again by the other end. Arrivals are events on a
shared :class:`~mavlink.protocol.clock.FakeClock`; a ``recv(timeout)`` runs the simulation until a
message arrives or the timeout's virtual deadline passes.

One end receives by polling (``recv``, the client); the other may instead set ``on_message`` and
be called as each message arrives (the mock autopilot, which has no thread in a simulation).
"""

from __future__ import annotations

import itertools
from collections import deque
from collections.abc import Callable
from typing import Any

from mavlink.protocol.clock import FakeClock
from mavlink.protocol.faults import FaultModel, Faults
from mavlink.protocol.link import GCS_COMPONENT, GCS_SYSTEM, mavlink

Message = Any  # a pymavlink MAVLink_message

_pair_ids = itertools.count(1)


class MemoryLink:
    """One end of a :func:`memory_link_pair`."""

    def __init__(self, clock: FakeClock, system: int, component: int, url: str) -> None:
        self.clock = clock
        self.url = url
        self._frame = bytearray()
        self.mav = mavlink.MAVLink(self, srcSystem=system, srcComponent=component)
        self.mav.robust_parsing = True
        self._inbox: deque[Message] = deque()
        self._peer: MemoryLink | None = None
        self._faults: FaultModel | None = None
        self.on_message: Callable[[Message], None] | None = None
        self.rejected = 0  # frames the parser refused: bad CRC, or a missing/wrong signature
        self.closed = False

    def _connect(self, peer: MemoryLink, faults: FaultModel) -> None:
        self._peer, self._faults = peer, faults

    @property
    def faults(self) -> FaultModel:
        """The fault model of frames sent from this end."""
        assert self._faults is not None
        return self._faults

    def write(self, buf: bytes) -> None:
        """Called by the codec with each encoded frame (this object is its file)."""
        self._frame += buf

    def send(self, msg: Message) -> None:
        self.mav.send(msg)
        frame, self._frame = bytes(self._frame), bytearray()
        peer = self._peer
        assert peer is not None, "a MemoryLink comes from memory_link_pair()"
        for delay in self.faults.arrivals(msg):
            self.clock.call_later(delay, lambda: peer._arrive(frame))

    def _arrive(self, frame: bytes) -> None:
        if self.closed:
            return
        for msg in self.mav.parse_buffer(frame) or ():
            if msg.get_type() == "BAD_DATA":
                self.rejected += 1
            elif self.on_message is not None:
                self.on_message(msg)
            else:
                self._inbox.append(msg)

    def recv(self, timeout: float) -> Message | None:
        deadline = self.clock.monotonic() + max(timeout, 0.0)
        self.clock.run_until(lambda: bool(self._inbox), deadline)
        return self._inbox.popleft() if self._inbox else None

    def drain(self) -> int:
        count = len(self._inbox)
        self._inbox.clear()
        return count

    @property
    def can_send(self) -> bool:
        return True

    def close(self) -> None:
        self.closed = True


def memory_link_pair(
    clock: FakeClock,
    *,
    uplink: Faults | None = None,
    downlink: Faults | None = None,
    seed: int = 0,
    gcs: tuple[int, int] = (GCS_SYSTEM, GCS_COMPONENT),
    vehicle: tuple[int, int] = (1, 1),
) -> tuple[MemoryLink, MemoryLink]:
    """Return ``(gcs_end, vehicle_end)``.

    ``uplink`` faults apply to frames from the ground station to the vehicle, ``downlink`` to
    the way back; each direction draws from its own generator seeded from ``seed``.
    """
    pair = next(_pair_ids)
    gcs_end = MemoryLink(clock, *gcs, url=f"memory:{pair}:gcs")
    vehicle_end = MemoryLink(clock, *vehicle, url=f"memory:{pair}:vehicle")
    gcs_end._connect(vehicle_end, FaultModel(uplink or Faults(), f"{seed}:uplink"))
    vehicle_end._connect(gcs_end, FaultModel(downlink or Faults(), f"{seed}:downlink"))
    return gcs_end, vehicle_end
