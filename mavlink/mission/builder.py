"""The mission builder: waypoints in local metres -> the :class:`~mavlink.mission.model.Mission`
that flies them.

What :func:`build_mission` produces, in order (``seq`` contiguous from 0, ``current = 1`` on the
first item as QGroundControl and Mission Planner write it, ``autocontinue = 1`` everywhere):

====================  ======================  ===========================================
item                  frame                   contents
====================  ======================  ===========================================
home (ardupilot)      GLOBAL (0)              NAV_WAYPOINT at the origin, z = alt AMSL
NAV_TAKEOFF           GLOBAL_RELATIVE_ALT (3) p4 yaw NaN, z = ``altitude_m``; x/y see below
DO_CHANGE_SPEED       MISSION (2)             p1 = 1 (ground speed), p2 m/s, p3 = -1
NAV_WAYPOINT per wp   GLOBAL_RELATIVE_ALT (3) p1 hold 0, p2 acceptance radius, p3 pass
                                              radius, p4 yaw NaN (keep heading), z = rel. alt
NAV_RETURN_TO_LAUNCH  MISSION (2)             all zero (``end="rtl"``)
NAV_LAND              GLOBAL_RELATIVE_ALT (3) at the last waypoint, z = 0, p4 NaN
====================  ======================  ===========================================

Flavours
    ``ardupilot`` keeps home at seq 0 (ArduPilot does, and Mission Planner files start with it);
    its takeoff has x = y = 0 because ArduPilot takes off where it stands and ground stations
    draw a non-zero takeoff position as a leg to fly. ``px4`` has no home item; its takeoff
    carries the first waypoint's position, as QGroundControl writes for PX4 (PX4 uses it for the
    takeoff location).

Altitudes
    Waypoint altitudes are relative to home: ``altitude_m``, plus the waypoint's ``up`` offset
    when waypoints are ``(n, 3)``. Every relative or absolute altitude must lie within
    [-500, 10000] m (:data:`~mavlink.mission.checks.ALTITUDE_RANGE_M`: below the Dead Sea shore
    to above Everest; anything outside is a unit or sign mistake), and a takeoff needs
    ``altitude_m > 0``. A waypoint's map position is that of its east/north alone (see
    :mod:`mavlink.mission.geo`), so an ``up`` offset changes only its altitude. Waypoints farther
    than :data:`MAX_RANGE_M` (100 km) from the origin are refused: the planar grid drifts from the
    ground by metres beyond (about 1 m at 50 km, 8 m at 100 km).

Speeds and radii must be finite, > 0 and fit a float32 (the wire's type); ``capacity`` (the
target's item limit) and the protocol's own limit of 65535 items are checked before any item is
built.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mavlink.mission.checks import (
    ALTITUDE_RANGE_M,
    MissionError,
    check_float32,
    finite_number,
    within,
)
from mavlink.mission.float32 import as_float32
from mavlink.mission.geo import GeoError, Origin, as_points, geodetic_columns
from mavlink.mission.items import Command, Frame, MissionItem, MissionType
from mavlink.mission.model import FLAVOURS, Mission, check_choice, check_fits, home_item, home_of
from mavlink.mission.wire import DEG_E7

__all__ = ["DEFAULT_ACCEPTANCE_RADIUS_M", "END_ACTIONS", "MAX_RANGE_M", "build_mission"]

END_ACTIONS = ("rtl", "land", "none")
DEFAULT_ACCEPTANCE_RADIUS_M = 2.0  # ArduPilot's WPNAV_RADIUS default; PX4 multicopters use 2 m
# Farther than this from the origin the tangent-plane grid (mavlink.mission.geo) distorts by metres.
MAX_RANGE_M = 100_000.0

_RELATIVE = Frame.GLOBAL_RELATIVE_ALT  # the frame of the takeoff, the waypoints and a landing
_NAN = math.nan  # the yaw of those: unset, keep the heading
_MISSION = int(MissionType.MISSION)  # every item's type, as the constructor stores it


@dataclass(frozen=True, slots=True)
class _Options:
    """The caller's options, checked."""

    flavour: str
    end: str
    takeoff: bool
    pass_through: bool
    altitude: float
    speed: float | None
    radius: float


def build_mission(
    waypoints_enu: ArrayLike,
    origin: Origin,
    *,
    altitude_m: float,
    rotation_deg: float = 0.0,
    takeoff: bool = True,
    speed_mps: float | None = None,
    end: str = "rtl",
    acceptance_radius_m: float = DEFAULT_ACCEPTANCE_RADIUS_M,
    pass_through: bool = True,
    flavour: str = "ardupilot",
    capacity: int | None = None,
) -> Mission:
    """Build the mission that flies ``waypoints_enu`` (see the module docstring for the items).

    ``waypoints_enu`` is ``(n, 2)`` grid east/north metres from ``origin`` (node 1), or ``(n, 3)``
    with an ``up`` offset added to ``altitude_m``; it is not modified. ``pass_through=False``
    sets each waypoint's pass radius (p3) to ``acceptance_radius_m``: the vehicle may pass by
    the waypoint at that distance instead of through it. ``capacity`` is the target's item limit
    (ArduPilot's home item counts). Every check runs before any item is built; errors are
    :class:`MissionError` naming the request field.
    """
    options = _check_options(
        flavour, end, takeoff, pass_through, altitude_m, speed_mps, acceptance_radius_m
    )
    if not isinstance(origin, Origin):
        raise MissionError("origin", f"expected an Origin, got {type(origin).__name__}")
    waypoints = _check_waypoints(waypoints_enu)
    altitudes = _relative_altitudes(waypoints, options.altitude)
    check_fits(_item_count(options, len(waypoints)), capacity)
    x, y = _wire_positions(waypoints, origin, rotation_deg)
    # Every value the items are made of is checked above, is a constant, or is a position that
    # pymap3d keeps within [-90, 90] x [-180, 180]; home is made by the validating constructor
    # from an Origin, which holds what check_item checks. So the items and the Mission are
    # taken as they are, without checking each item again.
    home = home_item(origin)
    items = [home] if options.flavour == "ardupilot" else []
    items += _flight(options, x, y, altitudes, first_seq=len(items))
    return Mission._from_checked(tuple(items), options.flavour, home_of(home))


# --- the steps, in the order their errors are reported -----------------------------------------


def _check_options(
    flavour: object,
    end: object,
    takeoff: object,
    pass_through: object,
    altitude_m: object,
    speed_mps: object,
    acceptance_radius_m: object,
) -> _Options:
    flavour = check_choice(flavour, FLAVOURS, "mission.flavour")
    end = check_choice(end, END_ACTIONS, "mission.end")
    takeoff = _check_bool(takeoff, "mission.takeoff")
    pass_through = _check_bool(pass_through, "mission.pass_through")
    altitude = finite_number(altitude_m, "mission.altitude_m")
    within(altitude, "mission.altitude_m", "altitude", ALTITUDE_RANGE_M, unit=" m")
    if takeoff and altitude <= 0:
        raise MissionError(
            "mission.altitude_m", f"a takeoff needs an altitude above home (> 0), got {altitude!r}"
        )
    speed = None if speed_mps is None else _check_positive(speed_mps, "mission.speed_mps")
    radius = _check_positive(acceptance_radius_m, "mission.acceptance_radius_m")
    return _Options(flavour, end, takeoff, pass_through, altitude, speed, radius)


def _check_bool(value: object, field: str) -> bool:
    if not isinstance(value, bool):
        raise MissionError(field, f"expected true or false, got {value!r}")
    return value


def _check_positive(value: object, field: str) -> float:
    number = finite_number(value, field)
    if number <= 0:
        raise MissionError(field, f"must be > 0, got {number!r}")
    return check_float32(number, field)


def _check_waypoints(waypoints_enu: ArrayLike) -> NDArray[np.float64]:
    """The caller's waypoints as a float64 array (not a copy): at least one, none too far."""
    try:
        waypoints = as_points(waypoints_enu, "waypoints")
    except GeoError as exc:  # one error class from the builder, with the same field and reason
        raise MissionError(exc.field, exc.reason) from exc
    if len(waypoints) == 0:
        raise MissionError("waypoints", "at least one waypoint is needed, got none")
    distance = np.hypot(waypoints[:, 0], waypoints[:, 1])
    if distance.max() > MAX_RANGE_M:
        index = int(np.argmax(distance > MAX_RANGE_M))
        raise MissionError(
            f"waypoints[{index}]",
            f"{distance[index]:.0f} m from the origin, beyond the {MAX_RANGE_M:.0f} m "
            "within which the local grid is geo-referenced accurately",
        )
    return waypoints


def _relative_altitudes(waypoints: NDArray[np.float64], altitude: float) -> NDArray[np.float64]:
    """Each waypoint's altitude above home (``altitude_m`` plus its ``up``), all in range."""
    up = waypoints[:, 2] if waypoints.shape[1] == 3 else np.zeros(len(waypoints))
    relative = altitude + up
    low, high = ALTITUDE_RANGE_M
    outside = np.flatnonzero(~((relative >= low) & (relative <= high)))
    if outside.size:
        index = int(outside[0])
        within(
            float(relative[index]),
            f"waypoints[{index}]",
            "altitude relative to home (altitude_m + up)",
            ALTITUDE_RANGE_M,
            unit=" m",
        )
    return relative


def _item_count(options: _Options, waypoints: int) -> int:
    return (
        (options.flavour == "ardupilot")
        + options.takeoff
        + (options.speed is not None)
        + waypoints
        + (options.end != "none")
    )


def _wire_positions(
    waypoints: NDArray[np.float64], origin: Origin, rotation_deg: object
) -> tuple[list[int], list[int]]:
    """The waypoints' latitudes and longitudes as the wire's integers (degrees x 1e7)."""
    rotation = finite_number(rotation_deg, "rotation_deg")
    lat_deg, lon_deg, _ = geodetic_columns(waypoints[:, :2], origin, rotation)
    x = np.rint(lat_deg * DEG_E7).astype(np.int64).tolist()
    y = np.rint(lon_deg * DEG_E7).astype(np.int64).tolist()
    return x, y


def _flight(
    options: _Options, x: list[int], y: list[int], altitudes: NDArray[np.float64], first_seq: int
) -> list[MissionItem]:
    """Every item after home: the takeoff, the speed, the waypoints, the end action."""
    altitude32, radius32 = as_float32(options.altitude), as_float32(options.radius)
    pass_radius32 = 0.0 if options.pass_through else radius32
    seqs = itertools.count(first_seq)
    items = []
    if options.takeoff:
        # ArduPilot takes off where it stands (x = y = 0); PX4 takes the takeoff position.
        tx, ty = (x[0], y[0]) if options.flavour == "px4" else (0, 0)
        items.append(
            _built_item(
                next(seqs), _RELATIVE, Command.NAV_TAKEOFF, param4=_NAN, x=tx, y=ty, z=altitude32
            )
        )
    if options.speed is not None:
        items.append(
            _built_item(
                next(seqs),
                Frame.MISSION,
                Command.DO_CHANGE_SPEED,
                param1=1.0,
                param2=as_float32(options.speed),
                param3=-1.0,
            )
        )
    items.extend(
        _built_item(
            next(seqs),
            _RELATIVE,
            Command.NAV_WAYPOINT,
            param2=radius32,
            param3=pass_radius32,
            param4=_NAN,
            x=lat,
            y=lon,
            z=alt,
        )
        for lat, lon, alt in zip(x, y, map(as_float32, altitudes.tolist()), strict=True)
    )
    if options.end == "rtl":
        items.append(_built_item(next(seqs), Frame.MISSION, Command.NAV_RETURN_TO_LAUNCH))
    elif options.end == "land":
        items.append(
            _built_item(next(seqs), _RELATIVE, Command.NAV_LAND, param4=_NAN, x=x[-1], y=y[-1])
        )
    return items


def _built_item(
    seq: int,
    frame: int,
    command: int,
    *,
    param1: float = 0.0,
    param2: float = 0.0,
    param3: float = 0.0,
    param4: float = 0.0,
    x: int = 0,
    y: int = 0,
    z: float = 0.0,
) -> MissionItem:
    """An item from values checked in bulk (floats already float32-exact): ``current`` on seq 0,
    ``autocontinue`` everywhere, type MISSION."""
    current, autocontinue, mission_type = int(seq == 0), 1, _MISSION
    return MissionItem._from_checked(
        # Every field by its name, in MissionItem's (the wire's) order.
        (
            seq,
            int(frame),
            int(command),
            current,
            autocontinue,
            param1,
            param2,
            param3,
            param4,
            x,
            y,
            z,
            mission_type,
        )
    )
