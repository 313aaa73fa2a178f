"""What a mission may hold, checked once: numbers, ranges, float32, and the items themselves.

Every check raises an input error naming the field as the request JSON does (``mission.speed_mps``,
``mission.items[2].x``) with the reason; by default a :class:`MissionError`, or the ``error``
class a caller's inputs are named by (:class:`~mavlink.mission.geo.GeoError` for an origin). The
file readers turn the field into a line and column or a JSON path.
"""

from __future__ import annotations

import math
import struct

import numpy as np

from mavlink.errors import InvalidInput, InvalidMission
from mavlink.mission.items import FLOAT_FIELDS, STORED_TYPES, MissionItem
from mavlink.mission.wire import has_global_position

__all__ = [
    "ALTITUDE_RANGE_M",
    "LATITUDE_RANGE",
    "LONGITUDE_RANGE",
    "MissionError",
    "check_float32",
    "check_item",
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
        within(item.lat_deg, f"{field}.x", "latitude", LATITUDE_RANGE)
        within(item.lon_deg, f"{field}.y", "longitude", LONGITUDE_RANGE)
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
