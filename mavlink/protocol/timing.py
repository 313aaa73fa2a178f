"""Timeouts of the mission protocol, shared by the client and the mock autopilot.

Two clocks run while a message waits for its answer:

* the **resend timer**: the message goes out again when it has probably been lost;
* the **patience**: the transfer is given up once nothing of it has been heard from the peer
  for ``patience`` seconds (5 s, PX4's ``MAVLINK_MISSION_PROTOCOL_TIMEOUT_DEFAULT`` in
  ``mavlink_mission.h``). A deadline of silence, not a count of resends: on a lossy radio a
  transfer goes on for as long as answers keep coming, however many messages were lost on
  the way, so loss slows it down instead of killing it; a peer that is gone is noticed in
  ``patience`` seconds however short the resend timer.

The resend timer never waits longer than ``base``: the devguide's 1.5 s for a response, 0.25 s
for a mission item (PX4's ``MAVLINK_MISSION_RETRY_TIMEOUT_DEFAULT``). Until a round trip has
been measured it starts at the item timeout and doubles up to ``base`` (0.25, 0.5, 1, 1.5 s:
six tries within a 5 s patience, as many as the devguide's fixed schedule had in 9 s); then it
is *adaptive* (as TCP's retransmission timer, RFC 6298): the round-trip time of answered,
never-resent messages is smoothed into ``srtt`` and ``rttvar``, and a message is resent after

.. math::

    \\mathrm{wait}_k = \\min\\bigl(\\mathrm{base},\\;
        \\max(\\mathrm{min\\_timeout},\\; \\mathrm{srtt} + 4\\,\\mathrm{rttvar})
        \\cdot 2^{\\min(k, 2)}\\bigr)

for its ``k``-th resend. The wait doubles twice (so a round trip that suddenly grew is found
again) and then holds: a lossy radio recovers in a few round trips instead of a few timeouts,
and never waits longer than the fixed schedule would. With ``adaptive=False`` every wait is
``base``.
"""

from __future__ import annotations

from dataclasses import dataclass

from mavlink.protocol.clock import Clock

#: RFC 6298's smoothing gains for the mean and the deviation of the round-trip time.
_ALPHA = 1 / 8
_BETA = 1 / 4
#: How many times an adaptive wait doubles on consecutive resends before it holds steady.
_MAX_DOUBLINGS = 2
#: Sums of float seconds read from a clock carry rounding of ~1e-16 s: a silence this much
#: short of the patience has lasted it (else a wake-up at the deadline would find it not quite
#: due and sleep again for nothing).
_EPSILON_S = 1e-9


@dataclass(frozen=True, slots=True)
class Timing:
    """How long to wait for an answer, and how long to bear a silent peer.

    ``timeout``: default wait for a response before asking again (COUNT, REQUEST_LIST,
    CLEAR_ALL, the final ACK). ``item_timeout``: wait for a requested mission item.
    ``patience``: seconds without a word of the transfer from the peer after which it is given
    up. ``adaptive``: resend as soon as the measured round trip says the message is lost (see
    the module docstring); ``min_timeout`` is the floor of that adaptive wait.
    """

    timeout: float = 1.5
    item_timeout: float = 0.25
    patience: float = 5.0
    adaptive: bool = True
    min_timeout: float = 0.001

    def __post_init__(self) -> None:
        for name in ("timeout", "item_timeout", "patience", "min_timeout"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and value > 0 and value < float("inf")):
                raise ValueError(
                    f"timing.{name} must be a positive number of seconds, got {value!r}"
                )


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
    """The resend timer and the patience of one message that waits for an answer.

    Call :meth:`sent` when the message goes out as a new round (the first time, or in answer
    to the peer: either way the silence starts then), :meth:`resent` each time it goes out
    again on the timer, :meth:`heard` when the peer said something of the transfer that
    begins no new round, and :meth:`answered` when its answer arrives (only a never-resent
    message yields a round-trip sample: Karn's rule, since the answer to a resent one is
    ambiguous). ``deadline`` is when the owner must look again: the next resend, or the end of
    the patience, whichever comes first; :meth:`exhausted` tells them apart.
    """

    def __init__(
        self,
        clock: Clock,
        timing: Timing,
        base: float,
        rtt: RttEstimator,
        *,
        adaptive: bool | None = None,
        patience: float | None = None,
    ) -> None:
        self._clock = clock
        self._timing = timing
        self._base = base
        self._rtt = rtt
        self._adaptive = timing.adaptive if adaptive is None else adaptive
        self._patience = timing.patience if patience is None else patience
        self.resends = 0
        self._sampleable = True
        self._last_sent = self._last_heard = self._resend_at = self.deadline = 0.0

    def _interval(self) -> float:
        if not self._adaptive:
            return self._base
        rto = self._rtt.rto
        if rto is None:
            # Nothing measured yet: from the item timeout, doubling up to base, so that the
            # first exchange on a lossy link gets as many tries within the patience as the
            # devguide's fixed schedule had (6 in 5 s, not 4 at 1.5 s). A link slower than
            # that sees a duplicate COUNT, REQUEST_LIST or command or two (the vehicle answers
            # each again) until an item exchange yields a measured round trip.
            return min(self._base, self._timing.item_timeout * 2.0**self.resends)
        backoff = 2.0 ** min(self.resends, _MAX_DOUBLINGS)
        return min(self._base, max(self._timing.min_timeout, rto) * backoff)

    def _set_deadline(self) -> None:
        self.deadline = min(self._resend_at, self._last_heard + self._patience)

    def sent(self, *, sample: bool = True) -> None:
        """The message went out as a new round: restart the resend timer and the silence.

        ``sample=False`` when the answer it awaits may belong to an earlier copy (a reply to a
        repeated request), so that the round trip is not measured from it.
        """
        now = self._clock.monotonic()
        self.resends = 0
        self._sampleable = sample
        self._last_sent = self._last_heard = now
        self._resend_at = now + self._interval()
        self._set_deadline()

    def resent(self) -> None:
        now = self._clock.monotonic()
        self.resends += 1
        self._sampleable = False
        self._last_sent = now
        self._resend_at = now + self._interval()
        self._set_deadline()

    def heard(self) -> None:
        """The peer said something of this transfer: it is not silent (the resend timer runs
        on, since what it said was not the answer awaited)."""
        self._last_heard = self._clock.monotonic()
        self._set_deadline()

    def answered(self, *, first_copy: bool = True) -> None:
        """The answer arrived. ``first_copy=False`` when it may be the peer's repeat of an
        answer that was lost (it then measures the peer's timer, not the round trip)."""
        if self._sampleable and first_copy:
            self._rtt.sample(self._clock.monotonic() - self._last_sent)

    def expired(self) -> bool:
        return self._clock.monotonic() >= self.deadline

    def exhausted(self) -> bool:
        """Whether the peer has been silent for all of the patience: give up, do not resend."""
        return self._clock.monotonic() - self._last_heard >= self._patience - _EPSILON_S

    def remaining(self) -> float:
        return max(0.0, self.deadline - self._clock.monotonic())
