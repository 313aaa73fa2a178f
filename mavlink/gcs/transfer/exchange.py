"""A transfer's hold on the link: what every operation does while it waits for the vehicle.

A :class:`Transfer` polls the link for the next message from its vehicle addressed to this
ground station, sends the GCS heartbeat when it is due, notices a cancel request between
polls, sends a message again when its :class:`~mavlink.protocol.timing.Retransmission` says it
was lost, and words the errors of a silent or cancelled transfer. The operations
(:mod:`~mavlink.gcs.transfer.upload`, :mod:`~mavlink.gcs.transfer.download`,
:mod:`~mavlink.gcs.transfer.commands`) are built on it.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator
from typing import Any

from mavlink.errors import MissionResult, TransferCancelled, TransferTimeout
from mavlink.protocol.link import Link, mavlink
from mavlink.protocol.timing import Retransmission, RttEstimator, Timing

Message = Any  # a pymavlink MAVLink_message
Progress = Callable[[int, int], None]

#: A transfer looks at its cancel flag (and at the heartbeat clock) at least this often.
_POLL = 0.05
_HEARTBEAT_INTERVAL = 1.0


class CancelRequested(Exception):  # noqa: N818 (a signal, not an error)
    """Raised inside a wait when cancel() was called; the operation turns it into its error."""


class Transfer:
    """One mission-protocol operation's hold on ``link`` with the vehicle at ``target``.

    ``resends`` counts the messages sent again; ``in_order`` tells whether the last message
    received followed the vehicle's previous frame (no frame of it was lost in between).
    """

    def __init__(
        self,
        link: Link,
        target: tuple[int, int],
        timing: Timing,
        rtt: RttEstimator,
        cancel: threading.Event,
    ) -> None:
        self.link = link
        self.mav = link.mav
        self.target = target
        self.timing = timing
        self._clock = link.clock
        self._rtt = rtt
        self._cancel = cancel
        self._next_heartbeat = self._clock.monotonic()
        self._statustext: str | None = None
        self._vehicle_signs = False
        self._last_seq: int | None = None
        self.in_order = False
        self.resends = 0

    # -- waiting ----------------------------------------------------------------------------

    def wait(self, waiter: Retransmission, *, cancellable: bool = True) -> Message | None:
        """The next message from the target addressed to us, or ``None`` once ``waiter``
        expires. Raises :class:`CancelRequested` when asked to and allowed to stop."""
        # The hot loop of every transfer (once per message): kept to plain attribute reads.
        link, target, own_system = self.link, self.target, self.mav.srcSystem
        while True:
            if cancellable and self._cancel.is_set():
                raise CancelRequested
            now = self._clock.monotonic()
            if now >= self._next_heartbeat:
                self._next_heartbeat = now + _HEARTBEAT_INTERVAL
                self.send_heartbeat()
            deadline = waiter.deadline
            if now >= deadline:
                return None
            msg = link.recv(min(deadline, now + _POLL, self._next_heartbeat) - now)
            if msg is None:
                continue
            header = msg.get_header()
            if (header.srcSystem, header.srcComponent) != target:
                continue
            # MAVLink numbers each sender's frames: a gap means a frame from the vehicle was
            # lost, and the message in hand may be its repeat of a lost answer.
            self.in_order = self._last_seq is not None and (header.seq - self._last_seq) % 256 == 1
            self._last_seq = header.seq
            if header.incompat_flags & mavlink.MAVLINK_IFLAG_SIGNED:
                self._vehicle_signs = True
            if msg.get_type() == "STATUSTEXT":
                self._statustext = msg.text  # quoted in error messages; callers may look too
            if getattr(msg, "target_system", 0) in (0, own_system):
                return msg

    def next_reply(
        self,
        waiter: Retransmission,
        last: Message,
        *,
        cancellable: bool,
        mission_type: int,
        doing: str,
    ) -> Message | None:
        """The next message from the target, sending ``last`` again each time ``waiter``
        expires; ``None`` once the vehicle has been silent for all of the patience. Cancelled
        (when ``cancellable``), it tells the vehicle and raises the :class:`TransferCancelled`
        of ``doing``."""
        while True:
            try:
                msg = self.wait(waiter, cancellable=cancellable)
            except CancelRequested:
                raise self.cancelled(mission_type, doing) from None
            if msg is not None or waiter.exhausted():
                return msg
            self.resend(waiter, last)

    def answers(
        self,
        waiter: Retransmission,
        message: Callable[[int], Message],
        failing: str,
        waited_for: str,
    ) -> Iterator[Message]:
        """Send ``message(0)``, then yield every message from the target until the caller stops.

        Each time ``waiter`` expires, ``message(k)`` goes out as the ``k``-th retransmission
        (the command protocol numbers them; other requests repeat themselves), until the
        vehicle has been silent for the patience: then :class:`TransferTimeout` says that
        ``failing`` failed for want of an answer to ``waited_for``. The caller tells ``waiter``
        when its answer has come.
        """
        self.link.send(message(0))
        waiter.sent()
        retransmissions = 0
        while True:
            msg = self.wait(waiter, cancellable=False)
            if msg is not None:
                yield msg
            elif waiter.exhausted():
                raise TransferTimeout(f"{failing} failed: {self.silence(waited_for)}")
            else:
                retransmissions += 1
                self.resend(waiter, message(retransmissions))

    def new_wait(
        self, base: float, *, adaptive: bool | None = None, patience: float | None = None
    ) -> Retransmission:
        """The resend timer and patience of a message whose answer waits ``base`` at most."""
        return Retransmission(
            self._clock, self.timing, base, self._rtt, adaptive=adaptive, patience=patience
        )

    @property
    def cancel_requested(self) -> bool:
        return self._cancel.is_set()

    # -- sending ----------------------------------------------------------------------------

    def send_heartbeat(self) -> None:
        self.link.send(
            self.mav.heartbeat_encode(
                mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, mavlink.MAV_STATE_ACTIVE
            )
        )

    def resend(self, waiter: Retransmission, msg: Message) -> None:
        """Send ``msg`` again on ``waiter``'s timer."""
        self.link.send(msg)
        waiter.resent()
        self.resends += 1

    def cancelled(self, mission_type: int, what: str) -> TransferCancelled:
        """Tell the vehicle the transfer is off; return the error for the caller to raise."""
        cancel = MissionResult.OPERATION_CANCELLED
        self.link.send(self.mav.mission_ack_encode(*self.target, cancel, mission_type))
        return TransferCancelled(
            f"{what} cancelled (MISSION_ACK OPERATION_CANCELLED sent)",
            result=MissionResult.OPERATION_CANCELLED,
        )

    # -- words for errors -------------------------------------------------------------------

    def said(self) -> str:
        """What the vehicle last said in a STATUSTEXT, for error messages."""
        return f"; it said: {self._statustext!r}" if self._statustext else ""

    def silence(self, waited_for: str) -> str:
        """Why a wait gave up, with a hint when the vehicle signs and we do not."""
        hint = ""
        if self._vehicle_signs and self.mav.signing.secret_key is None:
            hint = (
                "; the autopilot signs its messages and this link does not: it probably "
                "drops unsigned ones (give the link its MAVLink 2 signing key)"
            )
        return (
            f"no answer to {waited_for} from the autopilot at {self.link.url} (system "
            f"{self.target[0]}): nothing heard for {self.timing.patience:g} s, the "
            f"patience{hint}{self.said()}"
        )
