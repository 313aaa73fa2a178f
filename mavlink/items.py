"""The mission item: one record that maps one to one onto ``MISSION_ITEM_INT``.

Every other module of :mod:`mavlink` (the builder, the file formats, the protocol client and
the mock autopilot) speaks in :class:`MissionItem`, so that what is planned, written, sent and
stored is the same value and can be compared with ``==``.
"""

from __future__ import annotations

import math
import struct
from dataclasses import astuple, dataclass, replace
from enum import IntEnum


class MissionType(IntEnum):
    """``MAV_MISSION_TYPE``: which of the vehicle's three lists an item belongs to."""

    MISSION = 0
    FENCE = 1
    RALLY = 2
    ALL = 255  # only valid for MISSION_CLEAR_ALL


class Frame(IntEnum):
    """The ``MAV_FRAME`` values curveplan writes or accepts."""

    GLOBAL = 0  # altitude above mean sea level
    MISSION = 2  # the frame of non-positional commands (e.g. DO_CHANGE_SPEED)
    GLOBAL_RELATIVE_ALT = 3  # altitude relative to home
    GLOBAL_INT = 5
    GLOBAL_RELATIVE_ALT_INT = 6
    GLOBAL_TERRAIN_ALT = 10
    GLOBAL_TERRAIN_ALT_INT = 11


class Command(IntEnum):
    """The ``MAV_CMD`` values curveplan builds missions from."""

    NAV_WAYPOINT = 16
    NAV_RETURN_TO_LAUNCH = 20
    NAV_LAND = 21
    NAV_TAKEOFF = 22
    DO_CHANGE_SPEED = 178


_FLOAT32_FIELDS = ("param1", "param2", "param3", "param4", "z")
_INT_FIELDS = ("seq", "frame", "command", "current", "autocontinue", "x", "y", "mission_type")


def _as_float32(value: float) -> float:
    return struct.unpack("<f", struct.pack("<f", float(value)))[0]


@dataclass(frozen=True, slots=True, eq=False)
class MissionItem:
    """One ``MISSION_ITEM_INT``.

    ``x`` and ``y`` are latitude and longitude in degrees x 1e7 (integers, as on the wire), ``z``
    the altitude in metres in ``frame``. Non-positional commands carry ``x = y = 0``.

    A parameter may be NaN ("unset": PX4 reads a NaN yaw as "keep the current heading", where 0
    would mean north), so equality treats NaN as equal to NaN; otherwise a mission downloaded
    back from a vehicle could never compare equal to the one that was sent.
    """

    seq: int
    frame: int
    command: int
    current: int = 0
    autocontinue: int = 1
    param1: float = 0.0
    param2: float = 0.0
    param3: float = 0.0
    param4: float = 0.0
    x: int = 0
    y: int = 0
    z: float = 0.0
    mission_type: int = MissionType.MISSION

    def __post_init__(self) -> None:
        # The wire carries params and z as float32: store them rounded the same way, so an item
        # compares equal to itself after a trip through a vehicle or a file.
        for name in _FLOAT32_FIELDS:
            object.__setattr__(self, name, _as_float32(getattr(self, name)))
        for name in _INT_FIELDS:
            object.__setattr__(self, name, int(getattr(self, name)))

    @property
    def lat_deg(self) -> float:
        return self.x / 1e7

    @property
    def lon_deg(self) -> float:
        return self.y / 1e7

    def with_seq(self, seq: int) -> MissionItem:
        return replace(self, seq=seq)

    def _key(self) -> tuple:
        return tuple("nan" if isinstance(v, float) and math.isnan(v) else v for v in astuple(self))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, MissionItem):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())
