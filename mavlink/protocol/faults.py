"""Seeded fault injection: what a lossy radio does to MAVLink frames, reproducibly.

A :class:`Faults` value describes one direction of a link; a :class:`FaultModel` draws, for each
frame, the list of delays after which a copy of it arrives (empty: lost; two: duplicated). The
in-memory link schedules those arrivals on its fake clock; a :class:`FaultyPort` (the mock
autopilot's, on any link) holds the frames back in the link's own time. Both draw from
``random.Random`` seeded per direction, so a failing lossy test replays exactly.
"""

from __future__ import annotations

import heapq
import itertools
import random
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from mavlink.protocol.link import Link

Message = Any  # a pymavlink MAVLink_message


@dataclass(frozen=True, slots=True)
class Faults:
    """What happens to each frame sent in one direction.

    ``drop``: probability a frame is lost. ``duplicate``: probability it arrives twice.
    ``delay``: one-way latency in seconds, plus a uniform ``jitter``. ``reorder``: probability
    a frame is held back a further ``reorder_delay`` so that later frames overtake it.
    ``drop_when``: a predicate on the message for a targeted loss (e.g. exactly the final
    MISSION_ACK); it is asked before the random draws.
    """

    drop: float = 0.0
    duplicate: float = 0.0
    delay: float = 0.0
    jitter: float = 0.0
    reorder: float = 0.0
    reorder_delay: float = 0.01
    drop_when: Callable[[Message], bool] | None = None

    def __post_init__(self) -> None:
        for name in ("drop", "duplicate", "reorder"):
            value = getattr(self, name)
            if not 0.0 <= value < 1.0:
                raise ValueError(f"faults.{name} must be a probability in [0, 1), got {value!r}")
        for name in ("delay", "jitter", "reorder_delay"):
            value = getattr(self, name)
            if not 0.0 <= value < float("inf"):
                raise ValueError(
                    f"faults.{name} must be a non-negative number of seconds, got {value!r}"
                )


class FaultModel:
    """Draws the fate of each frame from :class:`Faults` and a seeded generator."""

    def __init__(self, faults: Faults, seed: int | str) -> None:
        self.faults = faults
        self._rng = random.Random(seed)
        self.dropped = 0
        self.duplicated = 0

    def arrivals(self, msg: Message) -> list[float]:
        """The delays after which copies of ``msg`` arrive; ``[]`` when it is lost."""
        f = self.faults
        if (f.drop_when is not None and f.drop_when(msg)) or (
            f.drop and self._rng.random() < f.drop
        ):
            self.dropped += 1
            return []
        copies = 1
        if f.duplicate and self._rng.random() < f.duplicate:
            copies = 2
            self.duplicated += 1
        delays = []
        for _ in range(copies):
            delay = f.delay + (self._rng.uniform(0.0, f.jitter) if f.jitter else 0.0)
            if f.reorder and self._rng.random() < f.reorder:
                delay += f.reorder_delay
            delays.append(delay)
        return delays


class FaultyPort:
    """One end's own faults on a link: frames pass its fault models on the way in and out.

    A delayed frame waits in a heap until :meth:`flush` finds it due; the owner calls ``flush``
    from its timer, so delays and reordering work on sockets as on the in-memory link.
    """

    def __init__(
        self, link: Link, receive: FaultModel, send: FaultModel, deliver: Callable[[Message], None]
    ) -> None:
        self._link = link
        self._receive = receive
        self._send = send
        self._deliver = deliver
        self._held: list[tuple[float, int, bool, Message]] = []
        self._order = itertools.count()

    def send(self, msg: Message) -> None:
        self._route(self._send.arrivals(msg), outgoing=True, msg=msg)

    def received(self, msg: Message) -> None:
        self._route(self._receive.arrivals(msg), outgoing=False, msg=msg)

    def _route(self, delays: list[float], *, outgoing: bool, msg: Message) -> None:
        if outgoing and not delays:
            # A frame lost on the air was still sent: its sequence number is used up, so the
            # receiver can see the gap (the client measures round trips only without one).
            self._link.mav.seq = (self._link.mav.seq + 1) % 256
        now = self._link.clock.monotonic()
        for delay in delays:
            if delay == 0.0:
                self._pass(outgoing, msg)
            else:
                heapq.heappush(self._held, (now + delay, next(self._order), outgoing, msg))

    def _pass(self, outgoing: bool, msg: Message) -> None:
        if outgoing:
            self._link.send(msg)
        else:
            self._deliver(msg)

    def flush(self) -> None:
        """Pass the frames now due."""
        now = self._link.clock.monotonic()
        while self._held and self._held[0][0] <= now:
            _, _, outgoing, msg = heapq.heappop(self._held)
            self._pass(outgoing, msg)

    def next_due(self) -> float | None:
        return self._held[0][0] if self._held else None
