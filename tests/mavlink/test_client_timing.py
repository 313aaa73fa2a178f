"""The retransmission schedule: the devguide's fixed one, and the adaptive one."""

from __future__ import annotations

import itertools

import pytest

from mavlink.clock import FakeClock
from mavlink.timing import Retransmission, RttEstimator, Timing

from .conftest import CLOCK_TOLERANCE_S


def schedule(timing: Timing, rtt: RttEstimator, base: float) -> list[float]:
    """The times at which one unanswered message is sent, until the wait gives up."""
    clock = FakeClock()
    wait = Retransmission(clock, timing, base, rtt)
    wait.sent()
    times = [clock.monotonic()]
    while True:
        clock.advance(wait.remaining())
        assert wait.expired()
        if wait.exhausted():
            return times
        wait.resent()
        times.append(clock.monotonic())


def test_without_a_measured_round_trip_the_devguide_schedule_applies():
    times = schedule(Timing(), RttEstimator(), base=0.25)
    # 1 send + 5 retries
    assert times == pytest.approx([0.0, 0.25, 0.5, 0.75, 1.0, 1.25], abs=CLOCK_TOLERANCE_S)


def test_the_adaptive_wait_doubles_twice_then_holds_within_the_same_patience():
    rtt = RttEstimator()
    rtt.sample(0.010)  # srtt 10 ms, rttvar 5 ms: rto = 30 ms
    times = schedule(Timing(), rtt, base=0.25)
    gaps = [b - a for a, b in itertools.pairwise(times)]
    assert gaps[:4] == pytest.approx([0.03, 0.06, 0.12, 0.12], abs=CLOCK_TOLERANCE_S)
    assert times[-1] < 0.25 * 6 <= times[-1] + 0.12 + 1e-9  # gives up when the devguide would
    assert len(times) == 14


def test_the_adaptive_wait_never_exceeds_the_devguide_timeout_nor_drops_below_the_floor():
    slow, fast = RttEstimator(), RttEstimator()
    slow.sample(2.0)
    fast.sample(1e-6)
    # Exact: the adaptive wait is clamped to the devguide's timeout itself (min(base, ...)), so
    # both schedules are the very same additions of the same floats.
    assert set(schedule(Timing(), slow, base=0.25)) == set(
        schedule(Timing(adaptive=False), slow, base=0.25)
    )
    first_gap = schedule(Timing(min_timeout=0.004), fast, base=0.25)[1]
    assert first_gap == pytest.approx(0.004, abs=CLOCK_TOLERANCE_S)


def test_only_answers_to_messages_sent_once_are_measured():
    clock, rtt = FakeClock(), RttEstimator()
    wait = Retransmission(clock, Timing(), 1.5, rtt)
    wait.sent()
    clock.advance(1.5)
    wait.resent()
    clock.advance(0.01)
    wait.answered()  # ambiguous: the first copy or the second?
    assert rtt.srtt is None
    wait.sent()
    clock.advance(0.02)
    wait.answered()
    assert rtt.srtt == pytest.approx(0.02, abs=CLOCK_TOLERANCE_S)


def test_the_round_trip_estimate_follows_rfc_6298():
    rtt = RttEstimator()
    rtt.sample(0.100)
    # A wrong gain (RFC 6298's 1/8 and 1/4) moves these by milliseconds, not by rounding.
    assert (rtt.srtt, rtt.rttvar) == pytest.approx((0.100, 0.050), abs=CLOCK_TOLERANCE_S)
    rtt.sample(0.200)
    assert rtt.rttvar == pytest.approx(0.75 * 0.050 + 0.25 * 0.100, abs=CLOCK_TOLERANCE_S)
    assert rtt.srtt == pytest.approx(0.875 * 0.100 + 0.125 * 0.200, abs=CLOCK_TOLERANCE_S)


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("timeout", 0),
        ("item_timeout", -1.0),
        ("min_timeout", float("inf")),
        ("retries", -1),
        ("retries", 2.5),
    ],
)
def test_bad_timing_is_refused_naming_the_field(field, value):
    with pytest.raises(ValueError, match=rf"timing\.{field} must be"):
        Timing(**{field: value})
