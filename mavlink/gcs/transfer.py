"""The ground-station side of the mission protocol: one :class:`Transfer` per operation.

A transfer owns the link for its duration (the client's lock sees to that) and polls it: each
wait lasts until the deadline of the message that awaits an answer (:mod:`mavlink.protocol.timing`),
sending the GCS heartbeat when due and noticing a cancel request between polls. A transfer
gives up only when the vehicle has said nothing of it for ``Timing.patience`` seconds, however
many messages it had to send again before: each answer that moves the transfer on (or asks
for a lost message again) starts the silence anew.

Choices where the devguide leaves room (MAVSDK's client makes the same ones unless noted):

* A request repeated for an item already sent is answered again (the item was lost); a request
  *ahead* of the next unsent item, or past the end, is ignored: the vehicle will ask again.
* While the vehicle drives the upload (between its requests) the client waits the full
  ``timeout`` before sending its last item again to prompt it: resending early would give a
  vehicle that does not check sequence numbers (MAVSDK's server) a duplicate item.
* An ACK ACCEPTED after some but not all items is a :class:`ProtocolError`; one before any item
  was requested is ignored as a late duplicate from an earlier upload. An error ACK ends the
  upload with the typed error; OPERATION_CANCELLED from the vehicle means it gave up waiting for
  us, a :class:`TransferTimeout`.
* After the last item the client waits for the ACK at the adaptive pace, resending the last
  item (a vehicle that already completed answers it with ACCEPTED again). If no ACK comes
  within the patience, it downloads the mission to learn what the vehicle holds: the same
  items, and the upload is reported done (``acknowledged=False``); anything else, or nothing
  readable, is a timeout saying so. A success is never reported for a mission the vehicle
  does not hold.
* ``cancel()`` takes effect before the last item is sent (the client sends MISSION_ACK
  OPERATION_CANCELLED and raises :class:`TransferCancelled`). Once the last item is out the
  vehicle may have taken the mission, so the upload runs to its end and reports the truth.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator, Sequence
from dataclasses import replace
from typing import Any

from mavlink.errors import (
    InvalidSequence,
    LinkError,
    MissionResult,
    MissionTransferError,
    ProtocolError,
    TransferCancelled,
    TransferTimeout,
    Unsupported,
    describe_result,
    rejection,
)
from mavlink.mission.items import MissionItem, MissionType
from mavlink.mission.wire import item_from_message, item_message
from mavlink.protocol.link import Link, mavlink
from mavlink.protocol.timing import Retransmission, RttEstimator, Timing

Message = Any  # a pymavlink MAVLink_message
Progress = Callable[[int, int], None]

#: A transfer looks at its cancel flag (and at the heartbeat clock) at least this often.
_POLL = 0.05
_HEARTBEAT_INTERVAL = 1.0
_REQUESTS = ("MISSION_REQUEST_INT", "MISSION_REQUEST")
_ITEMS = ("MISSION_ITEM_INT", "MISSION_ITEM")


def plan_differences(sent: Sequence[MissionItem], held: Sequence[MissionItem]) -> list[tuple]:
    """Items that differ, as ``(seq, sent, held)`` (``None`` where a side has no item).

    ``current`` is left out: it is the vehicle's run-time state (PX4 and ArduPilot report their
    current item there on download, whatever was uploaded), not part of the plan.
    """
    differences = []
    for seq in range(max(len(sent), len(held))):
        a = sent[seq] if seq < len(sent) else None
        b = held[seq] if seq < len(held) else None
        if a is None or b is None or replace(a, current=0) != replace(b, current=0):
            differences.append((seq, a, b))
    return differences


class _CancelRequested(Exception):  # noqa: N818 (a signal, not an error)
    """Raised inside a wait when cancel() was called; the operation turns it into its error."""


class Transfer:
    """One mission-protocol operation on ``link`` with the vehicle at ``target``."""

    def __init__(
        self,
        link: Link,
        target: tuple[int, int],
        timing: Timing,
        rtt: RttEstimator,
        cancel: threading.Event,
    ) -> None:
        self._link = link
        self._clock = link.clock
        self._mav = link.mav
        self._target = target
        self._timing = timing
        self._rtt = rtt
        self._cancel = cancel
        self._next_heartbeat = self._clock.monotonic()
        self._statustext: str | None = None
        self._vehicle_signs = False
        self._last_seq: int | None = None
        self.in_order = False  # the last message followed the vehicle's previous frame
        self.resends = 0

    # -- the wait ---------------------------------------------------------------------------

    def _wait(self, waiter: Retransmission, *, cancellable: bool = True) -> Message | None:
        """The next message from the target addressed to us, or ``None`` once ``waiter``
        expires. Raises :class:`_CancelRequested` when asked to and allowed to stop."""
        # The hot loop of every transfer (once per message): kept to plain attribute reads.
        link, target, own_system = self._link, self._target, self._mav.srcSystem
        while True:
            if cancellable and self._cancel.is_set():
                raise _CancelRequested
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

    def _new_wait(
        self, base: float, *, adaptive: bool | None = None, patience: float | None = None
    ) -> Retransmission:
        return Retransmission(
            self._clock, self._timing, base, self._rtt, adaptive=adaptive, patience=patience
        )

    def send_heartbeat(self) -> None:
        self._link.send(
            self._mav.heartbeat_encode(
                mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, mavlink.MAV_STATE_ACTIVE
            )
        )

    def _resend(self, waiter: Retransmission, msg: Message) -> None:
        self._link.send(msg)
        waiter.resent()
        self.resends += 1

    def _answers(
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
        self._link.send(message(0))
        waiter.sent()
        retransmissions = 0
        while True:
            msg = self._wait(waiter, cancellable=False)
            if msg is not None:
                yield msg
            elif waiter.exhausted():
                raise TransferTimeout(f"{failing} failed: {self._silence(waited_for)}")
            else:
                retransmissions += 1
                self._resend(waiter, message(retransmissions))

    def _said(self) -> str:
        """What the vehicle last said in a STATUSTEXT, for error messages."""
        return f"; it said: {self._statustext!r}" if self._statustext else ""

    def _silence(self, waited_for: str) -> str:
        """Why a wait gave up, with a hint when the vehicle signs and we do not."""
        hint = ""
        if self._vehicle_signs and self._mav.signing.secret_key is None:
            hint = (
                "; the autopilot signs its messages and this link does not: it probably "
                "drops unsigned ones (give the link its MAVLink 2 signing key)"
            )
        return (
            f"no answer to {waited_for} from the autopilot at {self._link.url} (system "
            f"{self._target[0]}): nothing heard for {self._timing.patience:g} s, the "
            f"patience{hint}{self._said()}"
        )

    def _cancelled(self, mission_type: int, what: str) -> TransferCancelled:
        """Tell the vehicle the transfer is off; return the error for the caller to raise."""
        self._link.send(
            self._mav.mission_ack_encode(
                *self._target, MissionResult.OPERATION_CANCELLED, mission_type
            )
        )
        return TransferCancelled(
            f"{what} cancelled (MISSION_ACK OPERATION_CANCELLED sent)",
            result=MissionResult.OPERATION_CANCELLED,
        )

    # -- upload -----------------------------------------------------------------------------

    def upload(
        self, items: Sequence[MissionItem], mission_type: MissionType, progress: Progress | None
    ) -> bool:
        """Upload ``items``; returns whether the final ACK arrived (``False``: it was lost, and
        a download showed that the vehicle holds them). Every other end raises."""
        n = len(items)
        count_msg = self._mav.mission_count_encode(*self._target, n, mission_type)
        count_wait = self._new_wait(self._timing.timeout)
        item_wait = self._new_wait(self._timing.timeout, adaptive=False)
        ack_wait = self._new_wait(self._timing.timeout)
        self._link.send(count_msg)
        count_wait.sent()
        sent = 0  # items sent at least once; item k is confirmed when seq k+1 is requested
        last: Message = count_msg
        name = MissionType(mission_type).name.lower()
        while True:
            waiter = count_wait if sent == 0 or n == 0 else item_wait if sent < n else ack_wait
            try:
                msg = self._wait(waiter, cancellable=sent < n)
            except _CancelRequested:
                raise self._cancelled(
                    mission_type, f"upload of {n} {name} items, after {sent} were sent,"
                ) from None
            if msg is None:
                if not waiter.exhausted():
                    self._resend(waiter, last)
                    continue
                if waiter is ack_wait:
                    return self._confirm_by_download(
                        items, mission_type, ack_wait.resends + 1, "no MISSION_ACK came"
                    )
                what = "MISSION_COUNT" if waiter is count_wait else f"item {sent - 1}"
                raise TransferTimeout(
                    f"upload of {n} {name} items failed after {sent} were "
                    f"sent: {self._silence(what)}"
                )
            kind = msg.get_type()
            if kind in _REQUESTS and msg.mission_type == mission_type:
                seq = msg.seq
                if seq >= n or seq > sent:
                    continue  # past the end, or ahead of what we sent: the vehicle asks again
                if seq < sent:  # lost on the way: answer again
                    last = item_message(self._mav, items[seq], *self._target)
                    self._link.send(last)
                    self.resends += 1
                    waiter.sent(sample=False)
                    continue
                # The vehicle may have had to repeat this request on its own timer; then the
                # wait measured its recovery, not the round trip.
                waiter.answered(first_copy=self.in_order)
                if progress is not None:
                    self._report(progress, seq, n, mission_type)
                if self._cancel.is_set():
                    raise self._cancelled(
                        mission_type, f"upload of {n} {name} items, after {sent} were sent,"
                    )
                last = item_message(self._mav, items[seq], *self._target)
                self._link.send(last)
                sent += 1
                (item_wait if sent < n else ack_wait).sent()
            elif kind == "MISSION_ACK" and msg.mission_type == mission_type:
                acknowledged = self._upload_ack(msg.type, items, mission_type, sent, ack_wait)
                if acknowledged is not None:
                    if progress is not None:
                        progress(n, n)
                    return acknowledged

    def _report(self, progress: Progress, done: int, total: int, mission_type: MissionType) -> None:
        """Call the caller's progress; should it raise, tell the vehicle the upload is off."""
        try:
            progress(done, total)
        except BaseException:
            self._cancelled(mission_type, "upload")
            raise

    def _upload_ack(
        self,
        result: int,
        items: Sequence[MissionItem],
        mission_type: MissionType,
        sent: int,
        ack_wait: Retransmission,
    ) -> bool | None:
        n = len(items)
        name = MissionType(mission_type).name.lower()
        if result == MissionResult.ACCEPTED:
            if sent == n:
                ack_wait.answered(first_copy=self.in_order)
                return True
            if sent == 0:
                return None  # a late ACK of an earlier upload: nothing of ours was requested yet
            raise ProtocolError(
                f"the autopilot acknowledged the upload (ACCEPTED) after only "
                f"{sent} of {n} {name} items were sent"
            )
        if sent == n and (ack_wait.resends or result == MissionResult.OPERATION_CANCELLED):
            # An error answering a resent last item: perhaps the vehicle finished the upload,
            # lost track of it and calls the repeat a stray. OPERATION_CANCELLED once the last
            # item is out may be such an answer to a late duplicate of an earlier item, as
            # well as the vehicle giving up before the last item came. Only a download can tell.
            return self._confirm_by_download(
                items,
                mission_type,
                ack_wait.resends + 1,
                f"the autopilot answered {describe_result(result)}",
            )
        if result == MissionResult.OPERATION_CANCELLED:
            raise TransferTimeout(
                f"the autopilot gave up the upload of {n} {name} items after "
                f"{sent} (MISSION_ACK {describe_result(result)}): it stopped "
                f"hearing from this link{self._said()}",
                result=result,
            )
        raise rejection(
            result,
            f"the autopilot refused the upload of {n} {name} items: "
            f"{describe_result(result)}{self._said()}",
        )

    def _confirm_by_download(
        self, items: Sequence[MissionItem], mission_type: MissionType, times_sent: int, why: str
    ) -> bool:
        n = len(items)
        name = MissionType(mission_type).name.lower()
        head = (
            f"the upload of {n} {name} items was not acknowledged after the last item was "
            f"sent {times_sent} times ({why})"
        )
        try:
            held = self.download(mission_type, None, cancellable=False)
        except MissionTransferError as exc:
            raise TransferTimeout(
                f"{head}, and reading the mission back failed ({exc}): "
                "whether the autopilot holds the new mission is unknown",
                result=exc.result,
            ) from exc
        if plan_differences(items, held):
            raise TransferTimeout(
                f"{head}; the autopilot holds a different mission of "
                f"{len(held)} items, so the upload did not take effect",
                vehicle_mission=held,
            )
        return False

    # -- download ---------------------------------------------------------------------------

    def download(
        self, mission_type: MissionType, progress: Progress | None, *, cancellable: bool = True
    ) -> list[MissionItem]:
        name = MissionType(mission_type).name.lower()
        last = self._mav.mission_request_list_encode(*self._target, mission_type)
        list_wait = self._new_wait(self._timing.timeout)
        item_wait = self._new_wait(self._timing.item_timeout)
        self._link.send(last)
        list_wait.sent()
        count: int | None = None
        items: list[MissionItem] = []
        while True:
            waiter = list_wait if count is None else item_wait
            try:
                msg = self._wait(waiter, cancellable=cancellable)
            except _CancelRequested:
                raise self._cancelled(
                    mission_type, f"download of the {name} after {len(items)} of {count} items"
                ) from None
            if msg is None:
                if not waiter.exhausted():
                    self._resend(waiter, last)
                    continue
                what = (
                    "MISSION_REQUEST_LIST"
                    if count is None
                    else f"the request for item {len(items)} of {count}"
                )
                raise TransferTimeout(f"download of the {name} failed: {self._silence(what)}")
            kind = msg.get_type()
            if getattr(msg, "mission_type", None) != mission_type:
                continue
            if kind == "MISSION_COUNT" and count is None:
                list_wait.answered()
                count = msg.count
            elif kind in _ITEMS and count is not None and msg.seq == len(items):
                item_wait.answered()
                items.append(item_from_message(msg))
            elif kind == "MISSION_ACK" and msg.type != MissionResult.ACCEPTED:
                raise self._download_refused(msg.type, name)
            else:
                continue  # a duplicate, or an item we did not ask for
            if progress is not None:
                progress(len(items), count)
            if len(items) == count:
                self._link.send(
                    self._mav.mission_ack_encode(
                        *self._target, MissionResult.ACCEPTED, mission_type
                    )
                )
                return items
            last = self._mav.mission_request_int_encode(*self._target, len(items), mission_type)
            self._link.send(last)
            item_wait.sent()

    def _download_refused(self, result: int, name: str) -> MissionTransferError:
        if result == MissionResult.OPERATION_CANCELLED:
            return TransferTimeout(
                f"the autopilot gave up the download of the {name} "
                f"({describe_result(result)}){self._said()}",
                result=MissionResult.OPERATION_CANCELLED,
            )
        return rejection(
            result,
            f"the autopilot refused the download of the {name}: "
            f"{describe_result(result)}{self._said()}",
        )

    # -- clear ------------------------------------------------------------------------------

    def clear(self, mission_type: MissionType) -> None:
        name = MissionType(mission_type).name.lower()
        out = self._mav.mission_clear_all_encode(*self._target, mission_type)
        waiter = self._new_wait(self._timing.timeout)
        doing = f"clearing the {name}"
        for msg in self._answers(waiter, lambda _: out, doing, "MISSION_CLEAR_ALL"):
            if msg.get_type() == "MISSION_ACK" and msg.mission_type == mission_type:
                waiter.answered()
                if msg.type != MissionResult.ACCEPTED:
                    raise rejection(
                        msg.type,
                        f"the autopilot refused to clear the {name}: "
                        f"{describe_result(msg.type)}{self._said()}",
                    )
                return

    # -- current item -----------------------------------------------------------------------

    def set_current(self, seq: int, method: str) -> str:
        """Make item ``seq`` current; returns the way that worked ("command" or "message")."""
        if method != "message":
            result = self.command(mavlink.MAV_CMD_DO_SET_MISSION_CURRENT, float(seq), 0.0)
            if result == mavlink.MAV_RESULT_ACCEPTED:
                return "command"
            label = _command_result(result)
            if result != mavlink.MAV_RESULT_UNSUPPORTED:
                raise InvalidSequence(
                    f"the autopilot refused to make item {seq} current: "
                    f"MAV_CMD_DO_SET_MISSION_CURRENT answered {label}"
                    f"{self._said()}"
                )
            if method == "command":
                raise Unsupported(
                    f"the autopilot does not support MAV_CMD_DO_SET_MISSION_CURRENT ({label})"
                )
        return self._set_current_by_message(seq)

    def _set_current_by_message(self, seq: int) -> str:
        out = self._mav.mission_set_current_encode(*self._target, seq)
        waiter = self._new_wait(self._timing.timeout)
        doing = f"setting item {seq} current"
        for msg in self._answers(waiter, lambda _: out, doing, "MISSION_SET_CURRENT"):
            if msg.get_type() == "MISSION_CURRENT" and msg.seq == seq:
                waiter.answered()
                return "message"
            elif msg.get_type() == "STATUSTEXT" and msg.severity <= mavlink.MAV_SEVERITY_ERROR:
                # the devguide: a vehicle that cannot set the item says why in a STATUSTEXT
                raise InvalidSequence(
                    f"the autopilot refused to make item {seq} current{self._said()}"
                )

    def command(self, command: int, *params: float) -> int:
        """Send COMMAND_LONG and return the MAV_RESULT of its COMMAND_ACK."""
        values = [*params, *([0.0] * (7 - len(params)))]
        waiter = self._new_wait(self._timing.timeout)
        answers = self._answers(
            waiter,
            # the command protocol counts retransmissions in the confirmation field
            lambda confirmation: self._mav.command_long_encode(
                *self._target, command, confirmation, *values
            ),
            f"command {command}",
            f"COMMAND_LONG {command}",
        )
        for msg in answers:
            if msg.get_type() == "COMMAND_ACK" and msg.command == command:
                if msg.result == mavlink.MAV_RESULT_IN_PROGRESS:
                    waiter.sent(sample=False)
                    continue
                waiter.answered()
                return msg.result

    def wait_for_heartbeat(self, within: float) -> Message:
        """The first HEARTBEAT from the target, or LinkError after ``within`` seconds."""
        waiter = self._new_wait(within, adaptive=False, patience=within)
        waiter.sent()
        while True:
            msg = self._wait(waiter, cancellable=False)
            if msg is None:
                raise LinkError(
                    f"no heartbeat from system {self._target[0]} component "
                    f"{self._target[1]} on {self._link.url} within {within} s"
                )
            if msg.get_type() == "HEARTBEAT":
                return msg

    def autopilot_version(self) -> Message | None:
        """AUTOPILOT_VERSION, asked for with MAV_CMD_REQUEST_MESSAGE; ``None`` when the vehicle
        refuses or does not answer (it is optional: MAVSDK's autopilot side has none)."""
        try:
            result = self.command(
                mavlink.MAV_CMD_REQUEST_MESSAGE, float(mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
            )
        except TransferTimeout:
            return None
        if result != mavlink.MAV_RESULT_ACCEPTED:
            return None
        waiter = self._new_wait(self._timing.timeout, adaptive=False)
        waiter.sent()
        while (msg := self._wait(waiter, cancellable=False)) is not None:
            if msg.get_type() == "AUTOPILOT_VERSION":
                return msg
        return None


def _command_result(result: int) -> str:
    names = {
        getattr(mavlink, n): n
        for n in dir(mavlink)
        if n.startswith("MAV_RESULT_") and not n.endswith("ENUM_END")
    }
    return f"{names.get(result, 'MAV_RESULT')} ({result})"
