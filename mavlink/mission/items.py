"""The mission item: one record that maps one to one onto ``MISSION_ITEM_INT``.

Every other module of :mod:`mavlink` (the builder, the file formats, the protocol client and
the mock autopilot) speaks in :class:`MissionItem`, so that what is planned, written, sent and
stored is the same value and can be compared with ``==``.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Sequence
from dataclasses import astuple, dataclass, fields, replace
from enum import IntEnum
from typing import Any

import numpy as np
from numpy.typing import ArrayLike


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


def as_float32(value: float) -> float:
    """``value`` rounded to the nearest float32 (as the wire carries it), as a Python float.
    Raises ``OverflowError`` if it is finite but beyond the float32 range."""
    return struct.unpack("<f", struct.pack("<f", float(value)))[0]


def as_float32_list(values: ArrayLike) -> list[float]:
    """:func:`as_float32` of each of ``values`` (shape ``(n,)``), in one array cast.

    The values must fit a float32 (no overflow check here): the cast rounds to nearest even,
    exactly as :func:`as_float32` does, so both give the same floats bit for bit."""
    return np.asarray(values, dtype=np.float64).astype(np.float32).astype(np.float64).tolist()


@dataclass(frozen=True, slots=True, eq=False)
class MissionItem:
    """One ``MISSION_ITEM_INT``.

    ``x`` and ``y`` are the integers the wire carries: latitude and longitude in degrees x 1e7
    where the item has a global position, metres x 1e4 where it has a local one, and params 5
    and 6 as plain integers where it has none (the rule and its table: :mod:`mavlink.mission.wire`).
    ``z`` is param 7: for a position, the altitude in metres in ``frame``.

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
            object.__setattr__(self, name, as_float32(getattr(self, name)))
        for name in _INT_FIELDS:
            object.__setattr__(self, name, int(getattr(self, name)))

    @classmethod
    def _from_checked(cls, values: Sequence[Any]) -> MissionItem:
        """The item with ``values`` in field order, taken as they are: for builders that made
        them what ``__post_init__`` would (plain ``int`` for the integer fields, float32-exact
        ``float`` for params and ``z``) and checked them in bulk. Several times faster than the
        validating constructor."""
        item = object.__new__(cls)
        for name, value in zip(_FIELD_NAMES, values, strict=True):
            object.__setattr__(item, name, value)
        return item

    @property
    def lat_deg(self) -> float:
        """``x`` as degrees: meaningful only for an item with a global position."""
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


_FIELD_NAMES = tuple(field.name for field in fields(MissionItem))
