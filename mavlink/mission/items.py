"""The mission item: one record that maps one to one onto ``MISSION_ITEM_INT``.

Every other module of :mod:`mavlink` (the builder, the file formats, the protocol client and
the mock autopilot) speaks in :class:`MissionItem`, so that what is planned, written, sent and
stored is the same value and can be compared with ``==``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import astuple, dataclass, fields, replace
from enum import IntEnum
from typing import Any

from mavlink.mission.float32 import as_float32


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
    """The ``MAV_CMD`` values curveplan builds missions, fences and rally points from."""

    NAV_WAYPOINT = 16
    NAV_RETURN_TO_LAUNCH = 20
    NAV_LAND = 21
    NAV_TAKEOFF = 22
    DO_CHANGE_SPEED = 178
    # The fence (MAV_MISSION_TYPE_FENCE): param1 is a polygon's vertex count (the same on each
    # of its vertices) or a circle's radius in metres, param2 an inclusion zone's group.
    NAV_FENCE_RETURN_POINT = 5000
    NAV_FENCE_POLYGON_VERTEX_INCLUSION = 5001
    NAV_FENCE_POLYGON_VERTEX_EXCLUSION = 5002
    NAV_FENCE_CIRCLE_INCLUSION = 5003
    NAV_FENCE_CIRCLE_EXCLUSION = 5004
    # The rally points (MAV_MISSION_TYPE_RALLY): params 5-7 are the point.
    NAV_RALLY_POINT = 5100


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
        for name in FLOAT_FIELDS:
            object.__setattr__(self, name, as_float32(getattr(self, name)))
        for name in INT_FIELDS:
            object.__setattr__(self, name, int(getattr(self, name)))

    @classmethod
    def _from_checked(cls, values: Sequence[Any]) -> MissionItem:
        """The item whose fields, in :data:`FIELDS` order, are ``values``, taken as they are,
        without ``__post_init__``.

        Only for the mission builder, which makes every value what ``__post_init__`` would
        (plain ``int`` for the integer fields, float32-exact ``float`` for params and ``z``) and
        checks them a whole column at a time: making each item through the constructor would
        make building a mission of hundreds of waypoints take twice as long.
        ``tests/mavlink/test_builder_items.py`` holds both ways to the same bits."""
        item = object.__new__(cls)
        for name, value in zip(FIELDS, values, strict=True):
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


#: The fields of :class:`MissionItem` in wire order; the integer ones, and the float32 ones
#: (params 1-4 and z), as the dataclass declares them.
FIELDS = tuple(field.name for field in fields(MissionItem))
INT_FIELDS = tuple(field.name for field in fields(MissionItem) if field.type == "int")
FLOAT_FIELDS = tuple(field.name for field in fields(MissionItem) if field.type == "float")

#: The most items one mission type can hold: ``MISSION_COUNT.count`` is a uint16.
MAX_ITEMS = 65_535

#: The three lists a vehicle keeps (every ``MissionType`` but ``ALL``).
STORED_TYPES = (MissionType.MISSION, MissionType.FENCE, MissionType.RALLY)
