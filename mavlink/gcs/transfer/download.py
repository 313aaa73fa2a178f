"""Download: ``MISSION_REQUEST_LIST``, the vehicle's ``MISSION_COUNT``, each item requested in
turn, and a ``MISSION_ACK`` to close.

The ground station drives the exchange: it asks again for what was lost (the list, or the item
it awaits) on its own timer, and ignores duplicates and items it did not ask for.
"""

from __future__ import annotations

from mavlink.errors import (
    MissionResult,
    MissionTransferError,
    TransferTimeout,
    describe_result,
    rejection,
)
from mavlink.gcs.transfer.exchange import Progress, Transfer
from mavlink.mission.items import MissionItem, MissionType
from mavlink.mission.wire import item_from_message

__all__ = ["download"]

_ITEMS = ("MISSION_ITEM_INT", "MISSION_ITEM")


def download(
    transfer: Transfer,
    mission_type: MissionType,
    progress: Progress | None,
    *,
    cancellable: bool = True,
) -> list[MissionItem]:
    """The items the vehicle holds for ``mission_type``. ``progress(done, total)`` is called as
    each item arrives; ``cancellable=False`` for a read-back that must run to its end."""
    name = MissionType(mission_type).name.lower()
    last = transfer.mav.mission_request_list_encode(*transfer.target, mission_type)
    list_wait = transfer.new_wait(transfer.timing.timeout)
    item_wait = transfer.new_wait(transfer.timing.item_timeout)
    transfer.link.send(last)
    list_wait.sent()
    count: int | None = None
    items: list[MissionItem] = []
    while True:
        waiter = list_wait if count is None else item_wait
        msg = transfer.next_reply(
            waiter,
            last,
            cancellable=cancellable,
            mission_type=mission_type,
            doing=f"download of the {name} after {len(items)} of {count} items",
        )
        if msg is None:
            what = (
                "MISSION_REQUEST_LIST"
                if count is None
                else f"the request for item {len(items)} of {count}"
            )
            raise TransferTimeout(f"download of the {name} failed: {transfer.silence(what)}")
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
            raise _refused(transfer, msg.type, name)
        else:
            continue  # a duplicate, or an item we did not ask for
        if progress is not None:
            progress(len(items), count)
        if len(items) == count:
            transfer.link.send(
                transfer.mav.mission_ack_encode(
                    *transfer.target, MissionResult.ACCEPTED, mission_type
                )
            )
            return items
        last = transfer.mav.mission_request_int_encode(*transfer.target, len(items), mission_type)
        transfer.link.send(last)
        item_wait.sent()


def _refused(transfer: Transfer, result: int, name: str) -> MissionTransferError:
    """The error of a download the vehicle ended with an error ``MISSION_ACK``."""
    if result == MissionResult.OPERATION_CANCELLED:
        return TransferTimeout(
            f"the autopilot gave up the download of the {name} "
            f"({describe_result(result)}){transfer.said()}",
            result=MissionResult.OPERATION_CANCELLED,
        )
    return rejection(
        result,
        f"the autopilot refused the download of the {name}: "
        f"{describe_result(result)}{transfer.said()}",
    )
