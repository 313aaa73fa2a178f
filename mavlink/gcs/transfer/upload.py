"""Upload: ``MISSION_COUNT``, each item as the vehicle requests it, its ``MISSION_ACK``.

The vehicle drives the exchange: it requests item 0, then each next one, and acknowledges the
last. The ground station answers each request, resends what was lost, and (when the final ACK
itself is lost) downloads the mission to learn whether the vehicle holds it; see
:mod:`mavlink.gcs.transfer` for the choices made where the devguide leaves room.
"""

from __future__ import annotations

from collections.abc import Sequence

from mavlink.errors import (
    MissionResult,
    MissionTransferError,
    ProtocolError,
    TransferTimeout,
    describe_result,
    rejection,
)
from mavlink.gcs.transfer.download import download
from mavlink.gcs.transfer.exchange import Message, Progress, Transfer
from mavlink.mission.diff import compare_items
from mavlink.mission.fence import as_vehicles_keep
from mavlink.mission.items import MissionItem, MissionType
from mavlink.mission.wire import item_message
from mavlink.protocol.timing import Retransmission

__all__ = ["plan_differences", "upload"]

_REQUESTS = ("MISSION_REQUEST_INT", "MISSION_REQUEST")


def plan_differences(
    sent: Sequence[MissionItem], held: Sequence[MissionItem]
) -> list[tuple[int, MissionItem | None, MissionItem | None]]:
    """Items that differ, as ``(seq, sent, held)`` (``None`` where a side has no item), the form
    of :attr:`mavlink.errors.VerificationFailed.differences`.

    ``current`` is left out: it is the vehicle's run-time state (PX4 and ArduPilot report their
    current item there on download, whatever was uploaded), not part of the plan. Fence and
    rally items are compared by what vehicles keep of them
    (:func:`~mavlink.mission.fence.as_vehicles_keep`: ArduPilot, for one, reads a fence back
    without its altitudes), each by its own ``mission_type``.
    """
    kept_sent, kept_held = map(_as_kept, (sent, held))
    return [
        (
            d.seq,
            None if d.sent is None else sent[d.seq],
            None if d.received is None else held[d.seq],
        )
        for d in compare_items(kept_sent, kept_held, ignore=("current",))
    ]


def _as_kept(items: Sequence[MissionItem]) -> list[MissionItem]:
    return [as_vehicles_keep(item) for item in items]


def upload(
    transfer: Transfer,
    items: Sequence[MissionItem],
    mission_type: MissionType,
    progress: Progress | None,
) -> bool:
    """Upload ``items``; returns whether the final ACK arrived (``False``: it was lost, and a
    download showed that the vehicle holds them). Every other end raises.

    ``progress(done, total)`` is called as the vehicle confirms items (it asks for the next
    one, and finally ACKs); should it raise, the vehicle is told the upload is off.
    """
    return _Upload(transfer, items, mission_type, progress).run()


class _Upload:
    """One upload's state: how many items are out, the last message sent, and the three waits
    (for the first request, for each next one, for the final ACK)."""

    def __init__(
        self,
        transfer: Transfer,
        items: Sequence[MissionItem],
        mission_type: MissionType,
        progress: Progress | None,
    ) -> None:
        self.transfer = transfer
        self.items = items
        self.n = len(items)
        self.mission_type = mission_type
        self.progress = progress
        self.name = MissionType(mission_type).name.lower()
        timeout = transfer.timing.timeout
        self.count_wait = transfer.new_wait(timeout)
        self.item_wait = transfer.new_wait(timeout, adaptive=False)
        self.ack_wait = transfer.new_wait(timeout)
        self.sent = 0  # items sent at least once; item k is confirmed when seq k+1 is requested
        self.last: Message = transfer.mav.mission_count_encode(
            *transfer.target, self.n, mission_type
        )

    def run(self) -> bool:
        self.transfer.link.send(self.last)
        self.count_wait.sent()
        while True:
            waiter = self._waiter()
            msg = self.transfer.next_reply(
                waiter,
                self.last,
                cancellable=self.sent < self.n,
                mission_type=self.mission_type,
                doing=self._doing(),
            )
            if msg is None:
                return self._on_silence(waiter)
            kind = msg.get_type()
            if kind in _REQUESTS and msg.mission_type == self.mission_type:
                self._on_request(msg.seq, waiter)
            elif kind == "MISSION_ACK" and msg.mission_type == self.mission_type:
                acknowledged = self._on_ack(msg.type)
                if acknowledged is not None:
                    if self.progress is not None:
                        self.progress(self.n, self.n)
                    return acknowledged

    def _waiter(self) -> Retransmission:
        """What the upload waits for now: the first request, the next one, or the final ACK."""
        if self.sent == 0 or self.n == 0:
            return self.count_wait
        return self.item_wait if self.sent < self.n else self.ack_wait

    def _doing(self) -> str:
        return f"upload of {self.n} {self.name} items, after {self.sent} were sent,"

    def _on_silence(self, waiter: Retransmission) -> bool:
        """The vehicle was silent for the patience: without the final ACK, a download settles
        whether it took the mission; before that, the upload failed."""
        if waiter is self.ack_wait:
            return self._confirm_by_download(self.ack_wait.resends + 1, "no MISSION_ACK came")
        what = "MISSION_COUNT" if waiter is self.count_wait else f"item {self.sent - 1}"
        raise TransferTimeout(
            f"upload of {self.n} {self.name} items failed after {self.sent} were "
            f"sent: {self.transfer.silence(what)}"
        )

    def _on_request(self, seq: int, waiter: Retransmission) -> None:
        """Answer the vehicle's request for item ``seq``."""
        transfer = self.transfer
        if seq >= self.n or seq > self.sent:
            return  # past the end, or ahead of what we sent: the vehicle asks again
        if seq < self.sent:  # lost on the way: answer again
            self.last = item_message(transfer.mav, self.items[seq], *transfer.target)
            transfer.link.send(self.last)
            transfer.resends += 1
            waiter.sent(sample=False)
            return
        # The vehicle may have had to repeat this request on its own timer; then the wait
        # measured its recovery, not the round trip.
        waiter.answered(first_copy=transfer.in_order)
        if self.progress is not None:
            self._report(self.progress, seq)
        if transfer.cancel_requested:
            raise transfer.cancelled(self.mission_type, self._doing())
        self.last = item_message(transfer.mav, self.items[seq], *transfer.target)
        transfer.link.send(self.last)
        self.sent += 1
        (self.item_wait if self.sent < self.n else self.ack_wait).sent()

    def _report(self, progress: Progress, done: int) -> None:
        """Call the caller's progress; should it raise, tell the vehicle the upload is off."""
        try:
            progress(done, self.n)
        except BaseException:
            self.transfer.cancelled(self.mission_type, "upload")
            raise

    def _on_ack(self, result: int) -> bool | None:
        """The vehicle's MISSION_ACK: whether the upload ended acknowledged (``None``: it goes
        on, the ACK was a late one of an earlier upload); an error raises."""
        n, name, said = self.n, self.name, self.transfer.said()
        if result == MissionResult.ACCEPTED:
            if self.sent == n:
                self.ack_wait.answered(first_copy=self.transfer.in_order)
                return True
            if self.sent == 0:
                return None  # a late ACK of an earlier upload: nothing of ours was requested yet
            raise ProtocolError(
                f"the autopilot acknowledged the upload (ACCEPTED) after only "
                f"{self.sent} of {n} {name} items were sent"
            )
        cancelled = result == MissionResult.OPERATION_CANCELLED
        if self.sent == n and (self.ack_wait.resends or cancelled):
            # An error answering a resent last item: perhaps the vehicle finished the upload,
            # lost track of it and calls the repeat a stray. OPERATION_CANCELLED once the last
            # item is out may be such an answer to a late duplicate of an earlier item, as
            # well as the vehicle giving up before the last item came. Only a download can tell.
            return self._confirm_by_download(
                self.ack_wait.resends + 1, f"the autopilot answered {describe_result(result)}"
            )
        if cancelled:
            raise TransferTimeout(
                f"the autopilot gave up the upload of {n} {name} items after "
                f"{self.sent} (MISSION_ACK {describe_result(result)}): it stopped "
                f"hearing from this link{said}",
                result=result,
            )
        raise rejection(
            result,
            f"the autopilot refused the upload of {n} {name} items: "
            f"{describe_result(result)}{said}",
        )

    def _confirm_by_download(self, times_sent: int, why: str) -> bool:
        """``False`` (done, unacknowledged) if the vehicle holds the items; else a timeout."""
        head = (
            f"the upload of {self.n} {self.name} items was not acknowledged after the last item "
            f"was sent {times_sent} times ({why})"
        )
        try:
            held = download(self.transfer, self.mission_type, None, cancellable=False)
        except MissionTransferError as exc:
            raise TransferTimeout(
                f"{head}, and reading the mission back failed ({exc}): "
                "whether the autopilot holds the new mission is unknown",
                result=exc.result,
            ) from exc
        if plan_differences(self.items, held):
            raise TransferTimeout(
                f"{head}; the autopilot holds a different mission of "
                f"{len(held)} items, so the upload did not take effect",
                vehicle_mission=held,
            )
        return False
