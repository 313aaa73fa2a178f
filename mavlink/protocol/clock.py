"""Time, injected: the wall clock for real links, a discrete-event clock for tests.

Every timeout in :mod:`mavlink` reads time from a :class:`Clock`, and every wait for a message
goes through a link's ``recv(timeout)``. On a real socket that wait is a ``select``; on the
in-memory link (:mod:`mavlink.protocol.memory_link`) it runs a :class:`FakeClock`: time jumps
straight to the next scheduled event (a frame arriving, the mock autopilot's re-request timer), so a
test of a 5 s patience with resends every 250 ms runs in microseconds and the same way every time.
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Callable
from typing import Protocol


class Clock(Protocol):
    """A monotonic time source, in seconds."""

    def monotonic(self) -> float: ...


class SystemClock:
    """The process's monotonic clock (``time.monotonic``)."""

    def monotonic(self) -> float:
        return time.monotonic()


class ScheduledCall:
    """A callback registered with :meth:`FakeClock.call_at`; ``cancel()`` stops it firing."""

    __slots__ = ("callback", "cancelled", "when")

    def __init__(self, when: float, callback: Callable[[], None]) -> None:
        self.when = when
        self.callback = callback
        self.cancelled = False

    def cancel(self) -> None:
        self.cancelled = True


class FakeClock:
    """A single-threaded discrete-event clock.

    Time moves only inside :meth:`run_until` (and :meth:`advance`): events run in time order
    (ties in the order they were scheduled), and ``monotonic()`` reads the time of the event
    being run. Nothing here is thread-safe: a simulation lives on one thread.

    >>> clock = FakeClock()
    >>> fired = []
    >>> _ = clock.call_later(2.0, lambda: fired.append(clock.monotonic()))
    >>> clock.run_until(lambda: bool(fired), deadline=10.0)
    True
    >>> fired, clock.monotonic()
    ([2.0], 2.0)
    """

    def __init__(self, start: float = 0.0) -> None:
        self._now = float(start)
        self._queue: list[tuple[float, int, ScheduledCall]] = []
        self._order = itertools.count()

    def monotonic(self) -> float:
        return self._now

    def call_at(self, when: float, callback: Callable[[], None]) -> ScheduledCall:
        call = ScheduledCall(max(when, self._now), callback)
        heapq.heappush(self._queue, (call.when, next(self._order), call))
        return call

    def call_later(self, delay: float, callback: Callable[[], None]) -> ScheduledCall:
        return self.call_at(self._now + delay, callback)

    def run_until(self, ready: Callable[[], bool], deadline: float) -> bool:
        """Run events until ``ready()`` holds or the next event lies past ``deadline``.

        Returns ``ready()``; when it is false the clock stands at ``deadline``.
        """
        while not ready():
            if not self._queue or self._queue[0][0] > deadline:
                self._now = max(self._now, deadline)
                return ready()
            when, _, call = heapq.heappop(self._queue)
            if call.cancelled:
                continue
            self._now = when
            call.callback()
        return True

    def advance(self, seconds: float) -> None:
        """Run every event due within the next ``seconds``."""
        self.run_until(lambda: False, self._now + seconds)
