"""The one exception tree of :mod:`mavlink`.

Everything :mod:`mavlink` raises is a :class:`MavlinkError`. Bad input (a mission, a latitude, a
file, a link URL: the caller's to fix) and a failed transfer (the link or the vehicle: worth a
retry, or a word to the operator) are sibling branches, so that a caller (the REST API, the CLI)
catches what it means::

    MavlinkError
    ├── InvalidInput              bad input, the caller's to fix (also a ValueError)
    │   ├── InvalidMission        items that cannot be sent as they are
    │   │   ├── MissionError      mavlink.mission: a mission or one of its inputs
    │   │   ├── MissionFileError  mavlink.mission.files: a file that cannot be read
    │   │   └── GeoError          mavlink.mission.geo: an origin, rotation or point array
    │   └── InvalidLinkUrl        a malformed connection URL
    └── MissionTransferError      the transfer failed
        ├── LinkError             the link cannot be opened, or was lost
        ├── LinkBusy              the link is taken: blocking=False, or the vehicle's line
        │                         is full or stayed busy for the operation's time limit
        ├── TransferTimeout       the vehicle stopped answering (or gave up waiting for us)
        ├── TransferCancelled     cancelled on this side: MISSION_ACK(OPERATION_CANCELLED) sent
        ├── ProtocolError         the vehicle broke the protocol (ACCEPTED before the last item)
        ├── VerificationFailed    the mission read back differs from the one sent
        └── MissionRejected       the vehicle answered with an error MAV_MISSION_RESULT
            ├── TransferDenied    MAV_MISSION_DENIED
            ├── NoSpace           MAV_MISSION_NO_SPACE
            ├── InvalidSequence   MAV_MISSION_INVALID_SEQUENCE
            ├── UnsupportedFrame  MAV_MISSION_UNSUPPORTED_FRAME
            ├── Unsupported       MAV_MISSION_UNSUPPORTED
            └── InvalidParam      MAV_MISSION_INVALID, MAV_MISSION_INVALID_PARAM1 .. 7

Every input error carries ``.field`` (the input at fault, named as the request JSON does:
``mission.items[2].x``, ``origin.lat``; ``url`` for a link URL), ``.reason`` (why, in plain words)
and ``.value`` (the offending value, where one was given; else ``None``). Every error carries
``.result``: the :class:`MissionResult` the vehicle sent, or ``None`` where there was none (a
timeout, any input error), and a message that says what happened in plain words. Errors from
third-party code (sockets, pymavlink) are mapped with ``raise ... from exc``.

>>> error = InvalidMission("items[3].seq", "is 4: items must be numbered 0..9 in order",
...                        message="items[3].seq is 4: items must be numbered 0..9 in order")
>>> isinstance(error, ValueError), isinstance(error, MissionTransferError)
(True, False)
>>> error.field, error.result
('items[3].seq', None)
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


class MavlinkError(Exception):
    """Base of every error raised by :mod:`mavlink`."""

    #: The MAV_MISSION_RESULT the vehicle sent; ``None`` where there was none.
    result: MissionResult | None = None

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message

    def __reduce__(self) -> tuple:
        # Pickled with its attributes, rebuilt without calling the constructor (whose
        # arguments vary by subclass): the service re-raises errors of its worker processes.
        return copyreg.__newobj__, (type(self), *self.args), self.__dict__


class InvalidInput(MavlinkError, ValueError):
    """Bad input: ``field`` names it (as the request JSON does), ``reason`` says why and
    ``value`` is the offending value where one was given. The message is
    ``"<field>: <reason>"`` unless ``message`` words it otherwise."""

    def __init__(
        self, field: str, reason: str, *, value: object = None, message: str | None = None
    ) -> None:
        super().__init__(f"{field}: {reason}" if message is None else message)
        self.field = field
        self.reason = reason
        self.value = value


class InvalidMission(InvalidInput):
    """The items handed to an upload are inconsistent (numbering, mission type, size)."""


class InvalidLinkUrl(InvalidInput):
    """A connection URL that does not parse (``field`` is ``"url"``, ``value`` the URL); the
    message names the URL and the part that is wrong."""

    def __init__(self, url: object, reason: str) -> None:
        # "link URL 'udpout:h:70000': port must be 0..65535, got 70000"; a URL that is no
        # non-empty string reads "link URL must be a non-empty string, got ''".
        named = isinstance(url, str) and url.strip()
        super().__init__(
            "url", reason, value=url,
            message=f"link URL {url!r}: {reason}" if named else f"link URL {reason}",
        )


class MissionTransferError(MavlinkError):
    """Base of the errors of a transfer: the link or the vehicle failed."""

    def __init__(self, message: str, *, result: MissionResult | None = None) -> None:
        super().__init__(message)
        self.result = result


class LinkError(MissionTransferError):
    """The link cannot be opened, or stopped working."""


class LinkBusy(MissionTransferError):
    """The link is taken by other transfers: the caller asked not to wait
    (``blocking=False``), or the vehicle's line (:mod:`mavlink.gcs.vehicles`) is full or stayed busy
    for all of the operation's time limit."""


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
