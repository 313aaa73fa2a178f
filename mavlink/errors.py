"""The one exception tree of :mod:`mavlink`.

Everything that can go wrong while talking to a vehicle is a :class:`MissionTransferError`, so a
caller (the REST API) can catch one class and map the branches to answers::

    MissionTransferError
    ├── InvalidMission        the caller's items cannot be sent as they are (also a ValueError)
    ├── LinkError             the link cannot be opened, or was lost
    │   └── InvalidLinkUrl    a malformed connection URL (also a ValueError)
    ├── LinkBusy              another transfer is running on this link (blocking=False)
    ├── TransferTimeout       the vehicle stopped answering (or gave up waiting for us)
    ├── TransferCancelled     cancelled on this side: MISSION_ACK(OPERATION_CANCELLED) was sent
    ├── ProtocolError         the vehicle broke the protocol (e.g. ACCEPTED before the last item)
    ├── VerificationFailed    the mission read back differs from the one sent
    └── MissionRejected       the vehicle answered with an error MAV_MISSION_RESULT
        ├── TransferDenied    MAV_MISSION_DENIED
        ├── NoSpace           MAV_MISSION_NO_SPACE
        ├── InvalidSequence   MAV_MISSION_INVALID_SEQUENCE
        ├── UnsupportedFrame  MAV_MISSION_UNSUPPORTED_FRAME
        ├── Unsupported       MAV_MISSION_UNSUPPORTED
        └── InvalidParam      MAV_MISSION_INVALID, MAV_MISSION_INVALID_PARAM1 .. 7

Every error carries ``.result``: the :class:`MissionResult` the vehicle sent, or ``None`` where
there was none (a timeout, a malformed URL), and a message that says what happened in plain
words. Errors from third-party code (sockets, pymavlink) are mapped with ``raise ... from exc``.
"""

# The names read as what happened (TransferTimeout, NoSpace), as httpx's do; an "Error" suffix
# on each would add nothing.
# ruff: noqa: N818

from __future__ import annotations

import copyreg
from enum import IntEnum


class MissionResult(IntEnum):
    """``MAV_MISSION_RESULT``: the ``type`` field of ``MISSION_ACK``."""

    ACCEPTED = 0
    ERROR = 1
    UNSUPPORTED_FRAME = 2
    UNSUPPORTED = 3
    NO_SPACE = 4
    INVALID = 5
    INVALID_PARAM1 = 6
    INVALID_PARAM2 = 7
    INVALID_PARAM3 = 8
    INVALID_PARAM4 = 9
    INVALID_PARAM5_X = 10
    INVALID_PARAM6_Y = 11
    INVALID_PARAM7 = 12
    INVALID_SEQUENCE = 13
    DENIED = 14
    OPERATION_CANCELLED = 15

    @property
    def label(self) -> str:
        """``MAV_MISSION_NO_SPACE (4)``: the name a MAVLink user searches for, and the number."""
        return f"MAV_MISSION_{self.name} ({self.value})"


def describe_result(value: int) -> str:
    """Name a ``MAV_MISSION_RESULT`` value, even one this version does not know."""
    try:
        return MissionResult(value).label
    except ValueError:
        return f"unknown MAV_MISSION_RESULT ({value})"


class MissionTransferError(Exception):
    """Base of every error raised by :mod:`mavlink`."""

    def __init__(self, message: str, *, result: MissionResult | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.result = result

    def __reduce__(self) -> tuple:
        # Pickled with its attributes, rebuilt without calling the constructor (whose
        # arguments vary by subclass): the service re-raises errors of its worker processes.
        return copyreg.__newobj__, (type(self), *self.args), self.__dict__


class InvalidMission(MissionTransferError, ValueError):
    """The items handed to an upload are inconsistent (numbering, mission type, size)."""

    def __init__(self, message: str, *, field: str) -> None:
        super().__init__(message)
        self.field = field


class LinkError(MissionTransferError):
    """The link cannot be opened, or stopped working."""


class InvalidLinkUrl(LinkError, ValueError):
    """A connection URL that does not parse; the message names the part that is wrong."""


class LinkBusy(MissionTransferError):
    """Another transfer is in flight on this link and the caller asked not to wait."""


class TransferTimeout(MissionTransferError):
    """The vehicle stopped answering: nothing of the transfer was heard for its patience.

    ``vehicle_mission`` is what a download found on the vehicle after an upload whose end could
    not be confirmed (``None`` when nothing could be read back).
    """

    def __init__(
        self,
        message: str,
        *,
        result: MissionResult | None = None,
        vehicle_mission: list | None = None,
    ) -> None:
        super().__init__(message, result=result)
        self.vehicle_mission = vehicle_mission


class TransferCancelled(MissionTransferError):
    """The transfer was cancelled on this side (``MISSION_ACK`` with OPERATION_CANCELLED)."""


class ProtocolError(MissionTransferError):
    """The vehicle sent something the mission protocol does not allow at that point."""


class VerificationFailed(MissionTransferError):
    """The mission read back from the vehicle differs from the one uploaded.

    ``report`` is the upload report (``verified=False``); ``differences`` lists
    ``(seq, sent, stored)`` with ``None`` where one side has no item at that seq.
    """

    def __init__(self, message: str, *, report: object, differences: list[tuple]) -> None:
        super().__init__(message)
        self.report = report
        self.differences = differences


class MissionRejected(MissionTransferError):
    """The vehicle ended the transfer with an error ``MAV_MISSION_RESULT`` (in ``.result``)."""


class TransferDenied(MissionRejected):
    """MAV_MISSION_DENIED: the vehicle will not take a transfer now (busy, armed, locked)."""


class NoSpace(MissionRejected):
    """MAV_MISSION_NO_SPACE: the mission is larger than the vehicle can store."""


class InvalidSequence(MissionRejected):
    """MAV_MISSION_INVALID_SEQUENCE, or a sequence number the vehicle does not hold."""


class UnsupportedFrame(MissionRejected):
    """MAV_MISSION_UNSUPPORTED_FRAME: an item uses a coordinate frame the vehicle lacks."""


class Unsupported(MissionRejected):
    """MAV_MISSION_UNSUPPORTED: an item uses a command (or a type) the vehicle lacks."""


class InvalidParam(MissionRejected):
    """MAV_MISSION_INVALID or INVALID_PARAMn: an item has a parameter out of range."""


_REJECTION_CLASSES: dict[MissionResult, type[MissionRejected]] = {
    MissionResult.DENIED: TransferDenied,
    MissionResult.NO_SPACE: NoSpace,
    MissionResult.INVALID_SEQUENCE: InvalidSequence,
    MissionResult.UNSUPPORTED_FRAME: UnsupportedFrame,
    MissionResult.UNSUPPORTED: Unsupported,
    **{
        MissionResult(value): InvalidParam
        for value in range(MissionResult.INVALID, MissionResult.INVALID_PARAM7 + 1)
    },
}


def rejection(result: int, message: str) -> MissionRejected:
    """The typed error for an error ``MISSION_ACK``; unknown codes become MissionRejected."""
    try:
        known = MissionResult(result)
    except ValueError:
        return MissionRejected(message)
    return _REJECTION_CLASSES.get(known, MissionRejected)(message, result=known)
