"""What each firmware the mock plays checks of a fence or rally upload, and what it keeps.

The mission server (:mod:`mavlink.mock.mission_server`) asks the flavour's :class:`Firmware`
about each fence or rally item as it arrives (:meth:`~Firmware.item_problem`), about the whole
upload once its last item is in (:meth:`~Firmware.upload_problem`), and stores what the firmware
keeps of each item (:meth:`~Firmware.kept`). A refused upload leaves the stored fence or rally
points as they were: both firmwares check a fence before they replace the old one.

ArduPilot (``GCS_MAVLink/MissionItemProtocol_Fence.cpp``, ``MissionItemProtocol_Rally.cpp``,
``AC_Fence/AC_PolyFence_loader.cpp``)
    Fence items: a global frame, else UNSUPPORTED_FRAME; param1 finite, and a vertex count
    within 0..255, else INVALID_PARAM1. The whole fence (``validate_fence``, at the end of the
    upload): vertex counts that agree within each polygon, at least 3 vertices, radius > 0, at
    most one return point, valid positions; else MAV_MISSION_ERROR, with a STATUSTEXT saying
    why. Its altitudes are not stored (a download gives z = 0). Rally points: frame
    GLOBAL_RELATIVE_ALT(_INT), else UNSUPPORTED_FRAME; latitude INVALID_PARAM5_X, longitude
    INVALID_PARAM6_Y, an altitude outside int16 metres INVALID_PARAM7.
    Item limits (``StorageManager`` on a Pixhawk, the layout of 724 flight-plan items): 84 fence
    items, 50 rally points.

PX4 (``mavlink/mavlink_mission.cpp``, ``navigator/geofence.cpp``)
    Fence and rally items: frame GLOBAL, GLOBAL_RELATIVE_ALT or their _INT forms, else
    UNSUPPORTED_FRAME; a polygon vertex with fewer than 3 vertices (param1 rounded) ends the
    upload with MAV_MISSION_ERROR ("Fence: too few vertices"). Since 1.15 (PX4-Autopilot
    #22394) a fence whose inclusion zones do not all contain home is not taken; PX4's
    navigator refuses it after the transfer, where the mock refuses it in the transfer, with the
    MAV_MISSION_ERROR PX4's mission manager gives for its own fence checks, so that the ground
    station learns of it. Item limits (``dataman.h``): 64 fence items, 32 rally points.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Protocol

from mavlink.errors import MissionResult
from mavlink.mission.checks import LATITUDE_RANGE, LONGITUDE_RANGE, MissionError, check_fence_items
from mavlink.mission.fence import inside_inclusion_zones
from mavlink.mission.geo import Origin
from mavlink.mission.items import Command, Frame, MissionItem, MissionType
from mavlink.mission.model import Mission
from mavlink.mission.wire import GLOBAL_FRAMES

__all__ = ["ArduPilotFirmware", "Firmware", "Problem", "Px4Firmware", "firmware_for"]

#: A refusal: the MAV_MISSION_RESULT to answer and the STATUSTEXT that says why.
Problem = tuple[MissionResult, str]

_POLYGON_VERTICES = frozenset(
    {Command.NAV_FENCE_POLYGON_VERTEX_INCLUSION, Command.NAV_FENCE_POLYGON_VERTEX_EXCLUSION}
)
_RELATIVE_FRAMES = frozenset({Frame.GLOBAL_RELATIVE_ALT, Frame.GLOBAL_RELATIVE_ALT_INT})
#: The global frames PX4's mission manager parses (``parse_mavlink_mission_item``).
_PX4_FRAMES = frozenset(
    {Frame.GLOBAL, Frame.GLOBAL_RELATIVE_ALT, Frame.GLOBAL_INT, Frame.GLOBAL_RELATIVE_ALT_INT}
)
_INT16 = (-(2**15), 2**15 - 1)


class Firmware(Protocol):
    """A firmware's rules for fences and rally points (flight-plan items are asked about only
    by :meth:`kept`, which keeps them as they are)."""

    #: The most items of each type it stores (MISSION_COUNT beyond: NO_SPACE).
    capacity: dict[MissionType, int]

    def item_problem(self, item: MissionItem) -> Problem | None:
        """Why the firmware refuses a fence or rally item as it arrives, or ``None``."""

    def upload_problem(self, mission_type: MissionType, items: list[MissionItem]) -> Problem | None:
        """Why it refuses a complete fence or rally upload, or ``None``."""

    def kept(self, item: MissionItem) -> MissionItem:
        """What it stores of an item of an accepted upload (and reads back)."""


def _unsupported_frame(item: MissionItem) -> Problem:
    return (
        MissionResult.UNSUPPORTED_FRAME,
        f"{_name(item)} {item.seq}: frame {item.frame} unsupported",
    )


def _name(item: MissionItem) -> str:
    return "Fence item" if item.mission_type == MissionType.FENCE else "Rally point"


class ArduPilotFirmware:
    """ArduPilot's rules (see the module docstring)."""

    def __init__(self, mission_capacity: int, fence: int = 84, rally: int = 50) -> None:
        self.capacity = {
            MissionType.MISSION: mission_capacity,
            MissionType.FENCE: fence,
            MissionType.RALLY: rally,
        }

    def item_problem(self, item: MissionItem) -> Problem | None:
        if item.mission_type == MissionType.FENCE:
            if item.frame not in GLOBAL_FRAMES:
                return _unsupported_frame(item)
            if not math.isfinite(item.param1) or (
                item.command in _POLYGON_VERTICES and not 0 <= item.param1 <= 255
            ):
                return MissionResult.INVALID_PARAM1, f"Fence item {item.seq}: bad param1"
            return None
        if item.frame not in _RELATIVE_FRAMES:
            return _unsupported_frame(item)
        for name, bounds, result in (
            ("lat_deg", LATITUDE_RANGE, MissionResult.INVALID_PARAM5_X),
            ("lon_deg", LONGITUDE_RANGE, MissionResult.INVALID_PARAM6_Y),
            ("z", _INT16, MissionResult.INVALID_PARAM7),
        ):
            low, high = bounds
            if not low <= getattr(item, name) <= high:
                return result, f"Rally point {item.seq}: bad {name.removesuffix('_deg')}"
        return None

    def upload_problem(self, mission_type: MissionType, items: list[MissionItem]) -> Problem | None:
        if mission_type != MissionType.FENCE:
            return None
        try:
            check_fence_items(items, "fence")
        except MissionError as exc:
            # ArduPilot says what is wrong, then "Fence validation failed": the first fits the
            # 50 characters of a STATUSTEXT better.
            return MissionResult.ERROR, exc.reason
        return None

    def kept(self, item: MissionItem) -> MissionItem:
        # AC_PolyFenceItem holds no altitude: every fence item reads back with z = 0.
        return replace(item, z=0.0) if item.mission_type == MissionType.FENCE else item


class Px4Firmware:
    """PX4's rules (see the module docstring); ``home`` is the vehicle's."""

    def __init__(
        self, mission_capacity: int, home: Origin, fence: int = 64, rally: int = 32
    ) -> None:
        self.capacity = {
            MissionType.MISSION: mission_capacity,
            MissionType.FENCE: fence,
            MissionType.RALLY: rally,
        }
        self.home = home

    def item_problem(self, item: MissionItem) -> Problem | None:
        if item.frame not in _PX4_FRAMES:
            return _unsupported_frame(item)
        # PX4 takes the vertex count as (uint16_t)(param1 + 0.5); NaN compares false here.
        if item.command in _POLYGON_VERTICES and not item.param1 + 0.5 >= 3:
            return MissionResult.ERROR, "Fence: too few vertices"
        return None

    def upload_problem(self, mission_type: MissionType, items: list[MissionItem]) -> Problem | None:
        if mission_type != MissionType.FENCE:
            return None
        try:
            fence = Mission.from_items(items, flavour="px4")
        except MissionError:
            # PX4 checks no more of a fence's structure than each vertex count: it takes a fence
            # that is no MAVLink fence, and there is no inside to test home against.
            return None
        if not inside_inclusion_zones(fence, self.home.lat, self.home.lon):
            return MissionResult.ERROR, "Geofence invalid, doesn't contain Home position"
        return None

    def kept(self, item: MissionItem) -> MissionItem:
        return item


def firmware_for(
    flavour: str,
    *,
    mission_capacity: int,
    home: Origin,
    fence_capacity: int | None = None,
    rally_capacity: int | None = None,
) -> Firmware:
    """The rules of ``flavour`` (``ardupilot`` or ``px4``), with its default item limits where a
    capacity is ``None``."""
    limits = {
        name: value
        for name, value in (("fence", fence_capacity), ("rally", rally_capacity))
        if value is not None
    }
    if flavour == "px4":
        return Px4Firmware(mission_capacity, home, **limits)
    return ArduPilotFirmware(mission_capacity, **limits)
