"""Timeouts and retries of the mission protocol, shared by the client and the mock autopilot.

The devguide recommends waiting 1.5 s for a response (0.25 s for a mission item) and resending
up to 5 times. Those figures are safe on a slow radio and slow on a fast link: at 20 % loss a
1000-item transfer loses some 500 messages, and 500 waits of 250 ms are two minutes.

So each wait is *adaptive* (as TCP's retransmission timer, RFC 6298): the round-trip time of
answered, never-resent messages is smoothed into ``srtt`` and ``rttvar``, and a message is
resent after

.. math::

    \\mathrm{wait}_k = \\min\\bigl(\\mathrm{base},\\;
        \\max(\\mathrm{min\\_timeout},\\; \\mathrm{srtt} + 4\\,\\mathrm{rttvar})
        \\cdot 2^{\\min(k, 2)}\\bigr)

for its ``k``-th resend, where ``base`` is the devguide's timeout. The wait doubles twice (so a
round trip that suddenly grew is found again) and then holds: a lossy radio recovers in a few
round trips instead of a few timeouts. The patience is unchanged: a wait gives up once
``base * (retries + 1)`` has passed since the first send, when the devguide's fixed schedule
would, having tried many more times within it (at 30 % loss each way a round trip fails half
the time, so six tries fail 1.8 % of the time, twenty 0.0001 %). With ``adaptive=False`` (or
before any round trip was measured) every wait is ``base`` and the operation gives up after
``retries`` resends.
"""

from __future__ import annotations

from dataclasses import dataclass

from .clock import Clock

#: RFC 6298's smoothing gains for the mean and the deviation of the round-trip time.
_ALPHA = 1 / 8
_BETA = 1 / 4
#: How many times an adaptive wait doubles on consecutive resends before it holds steady.
_MAX_DOUBLINGS = 2


@dataclass(frozen=True, slots=True)
class Timing:
    """How long to wait for an answer, and how often to ask again.

    ``timeout``: default wait for a response (COUNT, REQUEST_LIST, CLEAR_ALL, the final ACK).
    ``item_timeout``: wait for a requested mission item. ``retries``: resends before giving up.
    ``adaptive``: resend as soon as the measured round trip says the message is lost (see the
    module docstring); ``min_timeout`` is the floor of that adaptive wait.
    """

    timeout: float = 1.5
    item_timeout: float = 0.25
    retries: int = 5
    adaptive: bool = True
    min_timeout: float = 0.001

    def __post_init__(self) -> None:
        for name in ("timeout", "item_timeout", "min_timeout"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and value > 0 and value < float("inf")):
                raise ValueError(
                    f"timing.{name} must be a positive number of seconds, got {value!r}"
                )
        if not isinstance(self.retries, int) or isinstance(self.retries, bool) or self.retries < 0:
            raise ValueError(f"timing.retries must be a non-negative integer, got {self.retries!r}")


class RttEstimator:
    """Smoothed round-trip time and its deviation (RFC 6298), in seconds."""

    def __init__(self) -> None:
        self.srtt: float | None = None
        self.rttvar = 0.0

    def sample(self, rtt: float) -> None:
        if self.srtt is None:
            self.srtt, self.rttvar = rtt, rtt / 2
        else:
            self.rttvar = (1 - _BETA) * self.rttvar + _BETA * abs(self.srtt - rtt)
            self.srtt = (1 - _ALPHA) * self.srtt + _ALPHA * rtt

    @property
    def rto(self) -> float | None:
        return None if self.srtt is None else self.srtt + 4 * self.rttvar


class Retransmission:
    """The resend schedule of one message that waits for an answer.

    Call :meth:`sent` when the message first goes out, :meth:`resent` each time it goes out
    again, and :meth:`answered` when its answer arrives (only a never-resent message yields a
    round-trip sample: Karn's rule, since the answer to a resent one is ambiguous). The
    ``resends`` of one message count towards ``retries``.
    """

    def __init__(
        self,
        clock: Clock,
        timing: Timing,
        base: float,
        rtt: RttEstimator,
        *,
        adaptive: bool | None = None,
    ) -> None:
        self._clock = clock
        self._timing = timing
        self._base = base
        self._rtt = rtt
        self._adaptive = timing.adaptive if adaptive is None else adaptive
        self.resends = 0
        self._sampleable = True
        self._first_sent = self._last_sent = self.deadline = 0.0

    def _interval(self) -> float:
        rto = self._rtt.rto
        if not self._adaptive or rto is None:
            return self._base
        backoff = 2.0 ** min(self.resends, _MAX_DOUBLINGS)
        return min(self._base, max(self._timing.min_timeout, rto) * backoff)

    def sent(self, *, sample: bool = True) -> None:
        """The message went out (again, as a new round): restart the wait and the patience.

        ``sample=False`` when the answer it awaits may belong to an earlier copy (a reply to a
        repeated request), so that the round trip is not measured from it.
        """
        now = self._clock.monotonic()
        self.resends = 0
        self._sampleable = sample
        self._first_sent = self._last_sent = now
        self.deadline = now + self._interval()

    def resent(self) -> None:
        now = self._clock.monotonic()
        self.resends += 1
        self._sampleable = False
        self._last_sent = now
        self.deadline = now + self._interval()

    def answered(self, *, first_copy: bool = True) -> None:
        """The answer arrived. ``first_copy=False`` when it may be the peer's repeat of an
        answer that was lost (it then measures the peer's timer, not the round trip)."""
        if self._sampleable and first_copy:
            self._rtt.sample(self._clock.monotonic() - self._last_sent)

    def expired(self) -> bool:
        return self._clock.monotonic() >= self.deadline

    def exhausted(self) -> bool:
        """Whether an expired wait should give up rather than resend."""
        if self._adaptive and self._rtt.rto is not None:
            patience = self._base * (self._timing.retries + 1)
            return self._clock.monotonic() - self._first_sent >= patience - 1e-9
        return self.resends >= self._timing.retries

    def remaining(self) -> float:
        return max(0.0, self.deadline - self._clock.monotonic())
