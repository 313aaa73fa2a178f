"""What a mission may hold, checked once: numbers, ranges, float32, and the items themselves.

Every check raises an input error naming the field as the request JSON does (``mission.speed_mps``,
``mission.items[2].x``) with the reason; by default a :class:`MissionError`, or the ``error``
class a caller's inputs are named by (:class:`~mavlink.mission.geo.GeoError` for an origin). The
file readers turn the field into a line and column or a JSON path.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Collection, Sequence

import numpy as np

from mavlink.errors import InvalidInput, InvalidMission
from mavlink.mission.items import FLOAT_FIELDS, STORED_TYPES, Command, MissionItem, MissionType
from mavlink.mission.wire import GLOBAL_FRAMES, has_global_position

__all__ = [
    "ALTITUDE_RANGE_M",
    "LATITUDE_RANGE",
    "LONGITUDE_RANGE",
    "MIN_POLYGON_VERTICES",
    "MissionError",
    "check_fence_items",
    "check_float32",
    "check_item",
    "check_position",
    "check_radius",
    "check_rally_items",
    "check_vertex_count",
    "finite_number",
    "is_integer",
    "is_number",
    "within",
]

#: Altitudes a mission may use, metres (AMSL, or relative to home): below the Dead Sea shore to
#: above Everest; anything outside is a unit or sign mistake.
ALTITUDE_RANGE_M = (-500.0, 10_000.0)
LATITUDE_RANGE = (-90.0, 90.0)
LONGITUDE_RANGE = (-180.0, 180.0)

# The range of every integer field of MISSION_ITEM_INT but mission_type (an enum, checked by
# value), so that packing can never fail.
_INT_RANGES = {
    "seq": (0, 65_535),
    "frame": (0, 255),
    "command": (0, 65_535),
    "current": (0, 1),
    "autocontinue": (0, 1),
    "x": (-(2**31), 2**31 - 1),
    "y": (-(2**31), 2**31 - 1),
}


class MissionError(InvalidMission):
    """A mission or one of its inputs is invalid (an input error, a ``ValueError``, in
    :mod:`mavlink.errors`' tree). ``field`` names it as the request JSON does
    (``mission.speed_mps``, ``waypoints[3]``, ``mission.items[2].x``); ``reason`` says why; the
    message is ``"<field>: <reason>"``."""


ErrorType = type[InvalidInput]


def is_number(value: object) -> bool:
    """A real number, Python's or numpy's, but not a bool (JSON's ``true`` is no number)."""
    return isinstance(value, _NUMBER_TYPES) and not isinstance(value, bool)


_NUMBER_TYPES = (int, float, np.integer, np.floating)


def is_integer(value: object) -> bool:
    """A Python ``int`` but not a bool."""
    return not isinstance(value, bool) and isinstance(value, int)


def finite_number(value: object, field: str, error: ErrorType = MissionError) -> float:
    """``value`` as a float if it is a finite real number (:func:`is_number`), else ``error``.

    >>> finite_number(3, "mission.altitude_m")
    3.0
    >>> finite_number(float("inf"), "mission.altitude_m")
    Traceback (most recent call last):
    mavlink.mission.checks.MissionError: mission.altitude_m: must be a finite number, got inf
    """
    if not is_number(value):
        raise error(field, f"expected a number, got {value!r}")
    number = float(value)  # type: ignore[arg-type]
    if not math.isfinite(number):
        raise error(field, f"must be a finite number, got {number!r}")
    return number


def within(
    value: float,
    field: str,
    what: str,
    bounds: tuple[float, float],
    *,
    unit: str = "",
    error: ErrorType = MissionError,
) -> float:
    """``value`` if it lies within ``bounds`` (closed; never for NaN), else ``error`` saying
    ``"<what> <value><unit> is outside [<low>, <high>]<unit>"``."""
    low, high = bounds
    if not low <= value <= high:
        raise error(field, f"{what} {value!r}{unit} is outside [{low:g}, {high:g}]{unit}")
    return value


def check_float32(value: float, field: str) -> float:
    """``value`` if a float32 can hold it (NaN and infinities can; 1e39 cannot, while
    3.4028235e+38, the shortest decimal of the largest float32, can)."""
    try:
        struct.pack("<f", value)
    except OverflowError:
        raise MissionError(field, f"{value!r} is outside the float32 range of MAVLink") from None
    return value


def check_item(item: MissionItem, field: str) -> None:
    """Raise :class:`MissionError` (``field.<name>``) unless ``item`` can be sent as it is.

    Latitude, longitude and altitude are checked only where x, y and z are a position (a global
    frame and a command with one, see :mod:`mavlink.mission.wire`): elsewhere params 5 to 7 are
    plain numbers, such as NAV_SCRIPT_TIME's arguments, and need only fit the wire. The position
    comes first so that a latitude of 300 is refused as a latitude, not as an int32."""
    if has_global_position(item.frame, item.command):
        check_position(item, field)
        within(item.z, f"{field}.z", "altitude", ALTITUDE_RANGE_M, unit=" m")
    for name, (low, high) in _INT_RANGES.items():
        value = getattr(item, name)
        if not low <= value <= high:
            raise MissionError(f"{field}.{name}", f"{value} is outside [{low}, {high}]")
    if item.mission_type not in STORED_TYPES:
        raise MissionError(f"{field}.mission_type", f"expected 0, 1 or 2, got {item.mission_type}")
    for name in FLOAT_FIELDS:
        if math.isinf(getattr(item, name)):
            raise MissionError(f"{field}.{name}", "must be finite, or NaN for unset")


def check_position(item: MissionItem, field: str) -> None:
    """Raise :class:`MissionError` (``field.x`` / ``field.y``) unless the item's x and y, read
    as degrees x 1e7, are a latitude and a longitude."""
    within(item.lat_deg, f"{field}.x", "latitude", LATITUDE_RANGE)
    within(item.lon_deg, f"{field}.y", "longitude", LONGITUDE_RANGE)


# --- fences and rally points ---------------------------------------------------------------------

#: The fewest vertices a fence polygon has: MAVLink's definition, and what ArduPilot
#: (``AC_PolyFence_loader::validate_fence``) and PX4 (``MavlinkMissionManager``) refuse below.
MIN_POLYGON_VERTICES = 3

_POLYGONS = frozenset(
    {Command.NAV_FENCE_POLYGON_VERTEX_INCLUSION, Command.NAV_FENCE_POLYGON_VERTEX_EXCLUSION}
)
_CIRCLES = frozenset({Command.NAV_FENCE_CIRCLE_INCLUSION, Command.NAV_FENCE_CIRCLE_EXCLUSION})
_FENCE_COMMANDS = frozenset({*_POLYGONS, *_CIRCLES, Command.NAV_FENCE_RETURN_POINT})


def check_vertex_count(count: float, field: str) -> int:
    """``count`` as a polygon's vertex count (a whole number, at least
    :data:`MIN_POLYGON_VERTICES`), else a :class:`MissionError`.

    A fraction is refused rather than rounded: ArduPilot truncates param1 to an integer and PX4
    rounds it, so a vertex count of 3.5 means a different polygon to each.

    >>> check_vertex_count(2, "zone")
    Traceback (most recent call last):
    mavlink.mission.checks.MissionError: zone: a polygon needs at least 3 vertices, got 2
    """
    if not float(count).is_integer():
        raise MissionError(field, f"a vertex count is a whole number, got {count!r}")
    if count < MIN_POLYGON_VERTICES:
        raise MissionError(
            field, f"a polygon needs at least {MIN_POLYGON_VERTICES} vertices, got {int(count)}"
        )
    return int(count)


def check_radius(radius: float, field: str) -> float:
    """``radius`` if a fence circle can have it (finite and > 0 metres, as ArduPilot's
    ``validate_fence`` requires), else a :class:`MissionError`."""
    if not (math.isfinite(radius) and radius > 0):
        raise MissionError(field, f"a circle's radius must be > 0 m, got {radius!r}")
    return radius


def check_fence_items(items: Sequence[MissionItem], field: str) -> None:
    """Raise :class:`MissionError` (``field.items[i]...``) unless ``items`` are a fence as
    MAVLink defines one, which is what ArduPilot's ``AC_PolyFence_loader::validate_fence`` checks
    of an upload before it stores it:

    * fence commands only (5000-5004), each a position in a global frame;
    * each polygon's vertices in a row, every one with the polygon's command, its vertex count
      (:func:`check_vertex_count`) in param1 and its inclusion group in param2;
    * each circle's radius (param1) > 0 (:func:`check_radius`);
    * at most one return point.
    """
    index, return_point = 0, None
    while index < len(items):
        item = items[index]
        where = f"{field}.items[{index}]"
        _check_zone_item(item, where, _FENCE_COMMANDS, "a fence item (5000-5004)")
        if item.command in _CIRCLES:
            check_radius(item.param1, f"{where}.param1")
        elif item.command == Command.NAV_FENCE_RETURN_POINT:
            if return_point is not None:
                raise MissionError(
                    where, f"a fence has at most one return point; item {return_point} is one"
                )
            return_point = index
        else:
            count = check_vertex_count(item.param1, f"{where}.param1")
            _check_polygon(items, index, count, field)
            index += count
            continue
        index += 1


def _check_polygon(items: Sequence[MissionItem], first: int, count: int, field: str) -> None:
    """The ``count`` vertices of the polygon that starts at item ``first``."""
    head = items[first]
    if first + count > len(items):
        raise MissionError(
            f"{field}.items[{first}].param1",
            f"the polygon has {count} vertices, but only {len(items) - first} items are left",
        )
    for index in range(first + 1, first + count):
        item, where = items[index], f"{field}.items[{index}]"
        _check_zone_item(item, where, _FENCE_COMMANDS, "a fence item (5000-5004)")
        for name, what in (("command", "command"), ("param1", "vertex count"), ("param2", "group")):
            if getattr(item, name) != getattr(head, name):
                raise MissionError(
                    f"{where}.{name}",
                    f"vertex {index - first} of the polygon at item {first} has {what} "
                    f"{getattr(item, name)!r}, the polygon's is {getattr(head, name)!r}",
                )


def check_rally_items(items: Sequence[MissionItem], field: str) -> None:
    """Raise :class:`MissionError` (``field.items[i]...``) unless every item is a rally point
    (NAV_RALLY_POINT, 5100) at a position in a global frame."""
    for index, item in enumerate(items):
        _check_zone_item(item, f"{field}.items[{index}]", {Command.NAV_RALLY_POINT}, "5100")


def _check_zone_item(item: MissionItem, where: str, commands: Collection, what: str) -> None:
    if item.command not in commands:
        raise MissionError(f"{where}.command", f"expected {what}, got {item.command}")
    if item.frame not in GLOBAL_FRAMES:
        raise MissionError(
            f"{where}.frame",
            f"a fence or rally item is a position in a global frame, got {item.frame}",
        )
    check_position(item, where)


#: What :class:`~mavlink.mission.model.Mission` checks of the items of each type beyond each
#: item on its own.
TYPE_CHECKS = {MissionType.FENCE: check_fence_items, MissionType.RALLY: check_rally_items}
