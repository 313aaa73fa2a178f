"""The retransmission schedule: the devguide's fixed one, the adaptive one, and the patience
that ends both (a deadline of silence, not a count of resends)."""

from __future__ import annotations

import itertools

import pytest

from mavlink.protocol.clock import FakeClock
from mavlink.protocol.timing import Retransmission, RttEstimator, Timing

from .conftest import CLOCK_TOLERANCE_S


def schedule(timing: Timing, rtt: RttEstimator, base: float) -> tuple[list[float], float]:
    """The times at which one unanswered message is sent, and the time the wait gives up."""
    clock = FakeClock()
    wait = Retransmission(clock, timing, base, rtt)
    wait.sent()
    times = [clock.monotonic()]
    while True:
        clock.advance(wait.remaining())
        assert wait.expired()
        if wait.exhausted():
            return times, clock.monotonic()
        wait.resent()
        times.append(clock.monotonic())


def test_without_a_measured_round_trip_the_wait_is_the_devguide_item_timeout():
    times, given_up = schedule(Timing(), RttEstimator(), base=0.25)
    # every 250 ms (PX4's MAVLINK_MISSION_RETRY_TIMEOUT_DEFAULT) until 5 s of silence
    assert times == pytest.approx([0.25 * k for k in range(20)], abs=CLOCK_TOLERANCE_S)
    assert given_up == pytest.approx(5.0, abs=CLOCK_TOLERANCE_S)


def test_without_a_measured_round_trip_a_response_wait_doubles_from_the_item_timeout():
    times, given_up = schedule(Timing(), RttEstimator(), base=1.5)
    # 0.25, 0.5, 1 then the devguide's 1.5 s: six tries before 5 s of silence
    assert times == pytest.approx([0.0, 0.25, 0.75, 1.75, 3.25, 4.75], abs=CLOCK_TOLERANCE_S)
    assert given_up == pytest.approx(5.0, abs=CLOCK_TOLERANCE_S)
    fixed, _ = schedule(Timing(adaptive=False), RttEstimator(), base=1.5)
    assert fixed == pytest.approx([0.0, 1.5, 3.0, 4.5], abs=CLOCK_TOLERANCE_S)


def test_the_adaptive_wait_doubles_twice_then_holds_until_the_patience():
    rtt = RttEstimator()
    rtt.sample(0.010)  # srtt 10 ms, rttvar 5 ms: rto = 30 ms
    times, given_up = schedule(Timing(), rtt, base=0.25)
    gaps = [b - a for a, b in itertools.pairwise(times)]
    assert gaps[:2] == pytest.approx([0.03, 0.06], abs=CLOCK_TOLERANCE_S)
    assert gaps[2:] == pytest.approx([0.12] * (len(gaps) - 2), abs=CLOCK_TOLERANCE_S)
    # sent at 0, 0.03, then 0.09 + 0.12 k up to 4.89 s: 43 tries within the same 5 s
    assert len(times) == 43
    assert given_up == pytest.approx(5.0, abs=CLOCK_TOLERANCE_S)


def test_the_patience_is_the_same_whatever_the_resend_pace():
    fast = RttEstimator()
    fast.sample(0.001)
    for timing, rtt, base in [
        (Timing(), RttEstimator(), 1.5),
        (Timing(adaptive=False), fast, 0.25),
        (Timing(), fast, 0.25),
        (Timing(patience=2.0), fast, 1.5),
    ]:
        _, given_up = schedule(timing, rtt, base)
        assert given_up == pytest.approx(timing.patience, abs=CLOCK_TOLERANCE_S)


def test_the_adaptive_wait_never_exceeds_the_devguide_timeout_nor_drops_below_the_floor():
    slow, fast = RttEstimator(), RttEstimator()
    slow.sample(2.0)
    fast.sample(1e-6)
    # Exact: the adaptive wait is clamped to the devguide's timeout itself (min(base, ...)), so
    # both schedules are the very same additions of the same floats.
    assert schedule(Timing(), slow, base=0.25) == schedule(
        Timing(adaptive=False), slow, base=0.25
    )
    first_gap = schedule(Timing(min_timeout=0.004), fast, base=0.25)[0][1]
    assert first_gap == pytest.approx(0.004, abs=CLOCK_TOLERANCE_S)


def test_a_new_round_restarts_the_patience():
    clock = FakeClock()
    wait = Retransmission(clock, Timing(adaptive=False), 0.25, RttEstimator())
    wait.sent()
    clock.advance(4.9)
    assert not wait.exhausted()
    wait.sent()  # the peer answered, and the next message went out
    clock.advance(4.9)
    assert not wait.exhausted()
    clock.advance(0.1)
    assert wait.exhausted()


def test_hearing_the_peer_keeps_the_transfer_but_not_the_resend_timer():
    clock = FakeClock()
    wait = Retransmission(clock, Timing(adaptive=False), 0.25, RttEstimator())
    wait.sent()
    clock.advance(0.1)
    wait.heard()  # e.g. a duplicate: the peer is there, though it did not answer
    assert wait.deadline == pytest.approx(0.25, abs=CLOCK_TOLERANCE_S)  # the resend is due
    clock.advance(wait.remaining())
    while not wait.exhausted():
        wait.resent()
        clock.advance(wait.remaining())
    # 5 s after it was last heard, not after the first send
    assert clock.monotonic() == pytest.approx(5.1, abs=CLOCK_TOLERANCE_S)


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
        ("patience", 0.0),
        ("patience", float("nan")),
        ("patience", "5"),
    ],
)
def test_bad_timing_is_refused_naming_the_field(field, value):
    with pytest.raises(ValueError, match=rf"timing\.{field} must be"):
        Timing(**{field: value})
