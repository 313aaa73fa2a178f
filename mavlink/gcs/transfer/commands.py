"""The small exchanges: clear a mission type, make an item current, send a command, wait for
the vehicle's heartbeat, ask for its AUTOPILOT_VERSION.

Each sends one request and waits for its one answer, sending the request again on its timer
until the vehicle has been silent for the patience
(:meth:`~mavlink.gcs.transfer.exchange.Transfer.answers`).
"""

from __future__ import annotations

from collections.abc import Callable

from mavlink.errors import (
    InvalidSequence,
    LinkError,
    MissionResult,
    TransferTimeout,
    Unsupported,
    describe_result,
    rejection,
)
from mavlink.gcs.transfer.exchange import Message, Transfer
from mavlink.mission.items import MissionType
from mavlink.protocol.link import mavlink

__all__ = ["autopilot_version", "clear", "command", "set_current", "wait_for_heartbeat"]

#: MAV_RESULT names by value, for error messages.
_COMMAND_RESULTS = {
    getattr(mavlink, name): name
    for name in dir(mavlink)
    if name.startswith("MAV_RESULT_") and not name.endswith("ENUM_END")
}


def clear(transfer: Transfer, mission_type: MissionType) -> None:
    """Delete the vehicle's items of ``mission_type`` (``MissionType.ALL``: all three)."""
    name = MissionType(mission_type).name.lower()
    ack = _answer(
        transfer,
        transfer.mav.mission_clear_all_encode(*transfer.target, mission_type),
        lambda msg: msg.get_type() == "MISSION_ACK" and msg.mission_type == mission_type,
        f"clearing the {name}",
        "MISSION_CLEAR_ALL",
    )
    if ack.type != MissionResult.ACCEPTED:
        raise rejection(
            ack.type,
            f"the autopilot refused to clear the {name}: "
            f"{describe_result(ack.type)}{transfer.said()}",
        )


def set_current(transfer: Transfer, seq: int, method: str) -> str:
    """Make item ``seq`` current; returns the way that worked ("command" or "message").

    ``"command"`` sends MAV_CMD_DO_SET_MISSION_CURRENT, ``"message"`` MISSION_SET_CURRENT,
    ``"auto"`` the command and, should the vehicle answer UNSUPPORTED, the message."""
    if method != "message":
        result = command(transfer, mavlink.MAV_CMD_DO_SET_MISSION_CURRENT, float(seq), 0.0)
        if result == mavlink.MAV_RESULT_ACCEPTED:
            return "command"
        label = _command_result(result)
        if result != mavlink.MAV_RESULT_UNSUPPORTED:
            raise InvalidSequence(
                f"the autopilot refused to make item {seq} current: "
                f"MAV_CMD_DO_SET_MISSION_CURRENT answered {label}"
                f"{transfer.said()}"
            )
        if method == "command":
            raise Unsupported(
                f"the autopilot does not support MAV_CMD_DO_SET_MISSION_CURRENT ({label})"
            )
    return _set_current_by_message(transfer, seq)


def _set_current_by_message(transfer: Transfer, seq: int) -> str:
    def is_answer(msg: Message) -> bool:
        if msg.get_type() == "STATUSTEXT" and msg.severity <= mavlink.MAV_SEVERITY_ERROR:
            # the devguide: a vehicle that cannot set the item says why in a STATUSTEXT
            raise InvalidSequence(
                f"the autopilot refused to make item {seq} current{transfer.said()}"
            )
        return msg.get_type() == "MISSION_CURRENT" and msg.seq == seq

    _answer(
        transfer,
        transfer.mav.mission_set_current_encode(*transfer.target, seq),
        is_answer,
        f"setting item {seq} current",
        "MISSION_SET_CURRENT",
    )
    return "message"


def _answer(
    transfer: Transfer,
    request: Message,
    is_answer: Callable[[Message], bool],
    doing: str,
    waited_for: str,
) -> Message:
    """Send ``request``, again on its timer, until a message ``is_answer``; return that one.
    ``doing`` and ``waited_for`` word the timeout of a vehicle gone silent."""
    waiter = transfer.new_wait(transfer.timing.timeout)
    replies = transfer.answers(waiter, lambda _: request, doing, waited_for)
    answer = next(msg for msg in replies if is_answer(msg))
    waiter.answered()
    return answer


def command(transfer: Transfer, command: int, *params: float) -> int:
    """Send COMMAND_LONG and return the MAV_RESULT of its COMMAND_ACK."""
    values = [*params, *([0.0] * (7 - len(params)))]
    waiter = transfer.new_wait(transfer.timing.timeout)
    answers = transfer.answers(
        waiter,
        # the command protocol counts retransmissions in the confirmation field
        lambda confirmation: transfer.mav.command_long_encode(
            *transfer.target, command, confirmation, *values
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


def wait_for_heartbeat(transfer: Transfer, within: float) -> Message:
    """The first HEARTBEAT from the target, or LinkError after ``within`` seconds."""
    waiter = transfer.new_wait(within, adaptive=False, patience=within)
    waiter.sent()
    while True:
        msg = transfer.wait(waiter, cancellable=False)
        if msg is None:
            raise LinkError(
                f"no heartbeat from system {transfer.target[0]} component "
                f"{transfer.target[1]} on {transfer.link.url} within {within} s"
            )
        if msg.get_type() == "HEARTBEAT":
            return msg


def autopilot_version(transfer: Transfer) -> Message | None:
    """AUTOPILOT_VERSION, asked for with MAV_CMD_REQUEST_MESSAGE; ``None`` when the vehicle
    refuses or does not answer (it is optional: MAVSDK's autopilot side has none)."""
    try:
        result = command(
            transfer,
            mavlink.MAV_CMD_REQUEST_MESSAGE,
            float(mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION),
        )
    except TransferTimeout:
        return None
    if result != mavlink.MAV_RESULT_ACCEPTED:
        return None
    waiter = transfer.new_wait(transfer.timing.timeout, adaptive=False)
    waiter.sent()
    while (msg := transfer.wait(waiter, cancellable=False)) is not None:
        if msg.get_type() == "AUTOPILOT_VERSION":
            return msg
    return None


def _command_result(result: int) -> str:
    return f"{_COMMAND_RESULTS.get(result, 'MAV_RESULT')} ({result})"
