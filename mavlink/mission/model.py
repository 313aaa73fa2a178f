"""Missions: the items of one mission type, and the builder that makes them from waypoints.

A :class:`Mission` is what is uploaded, written to a file, downloaded back and compared: a tuple
of :class:`~mavlink.mission.items.MissionItem` with contiguous ``seq`` from 0, the autopilot
``flavour`` it was built for, and its ``home`` position. It is validated on construction, so a
``Mission`` that exists is one that can leave (every wire field in range, every position on the
globe, every altitude sane); :func:`build_mission` and the file readers only make valid ones.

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
    [-500, 10000] m (:data:`ALTITUDE_RANGE_M`: below the Dead Sea shore to above Everest; anything
    outside is a unit or sign mistake), and a takeoff needs ``altitude_m > 0``. A waypoint's
    map position is that of its east/north alone (see :mod:`mavlink.mission.geo`), so an ``up``
    offset changes only its altitude. Waypoints farther than :data:`MAX_RANGE_M` (100 km) from the
    origin are refused: the planar grid drifts from the ground by metres beyond (about 1 m
    at 50 km, 8 m at 100 km).

Speeds and radii must be finite, > 0 and fit a float32 (the wire's type); ``capacity`` (the
target's item limit) and the protocol's own limit of 65535 items are checked before any item is
built.
"""

from __future__ import annotations

import functools
import itertools
import math
import struct
from collections.abc import Collection, Iterable, Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from mavlink.errors import InvalidMission
from mavlink.mission.geo import (
    ALTITUDE_RANGE_M,
    GeoError,
    Origin,
    _geodetic_columns,
    as_points,
    finite_number,
)
from mavlink.mission.items import (
    Command,
    Frame,
    MissionItem,
    MissionType,
    as_float32,
    as_float32_list,
)
from mavlink.mission.wire import GLOBAL_FRAMES, has_global_position

__all__ = [
    "ALTITUDE_RANGE_M",
    "DEFAULT_ACCEPTANCE_RADIUS_M",
    "END_ACTIONS",
    "FLAVOURS",
    "MAX_ITEMS",
    "MAX_RANGE_M",
    "Mission",
    "MissionError",
    "build_mission",
    "check_float32",
    "check_item",
    "compact_float32",
    "diff_items",
    "home_item",
    "item_from_dict",
    "item_to_dict",
    "mission_from_dict",
    "mission_to_dict",
]

FLAVOURS = ("ardupilot", "px4")
END_ACTIONS = ("rtl", "land", "none")
DEFAULT_ACCEPTANCE_RADIUS_M = 2.0  # ArduPilot's WPNAV_RADIUS default; PX4 multicopters use 2 m
MAX_ITEMS = 65_535  # MISSION_COUNT.count is a uint16
# Farther than this from the origin the tangent-plane grid (mavlink.mission.geo) distorts by metres.
MAX_RANGE_M = 100_000.0

_DEG_E7 = 1e7  # MISSION_ITEM_INT carries latitude and longitude in degrees x 1e7

# The range of every integer field of MISSION_ITEM_INT, so that packing can never fail.
_INT_RANGES = {
    "seq": (0, 65_535),
    "frame": (0, 255),
    "command": (0, 65_535),
    "current": (0, 1),
    "autocontinue": (0, 1),
    "x": (-(2**31), 2**31 - 1),
    "y": (-(2**31), 2**31 - 1),
}
_PARAMS = ("param1", "param2", "param3", "param4")


class MissionError(InvalidMission):
    """A mission or one of its inputs is invalid (an input error, a ``ValueError``, in
    :mod:`mavlink.errors`' tree). ``field`` names it as the request JSON does
    (``mission.speed_mps``, ``waypoints[3]``, ``mission.items[2].x``); ``reason`` says why; the
    message is ``"<field>: <reason>"``."""


def compact_float32(value: float) -> float | None:
    """The shortest decimal that reads back as the same float32, as a float; ``None`` for NaN.

    Files and JSON then show ``0.1`` rather than ``0.10000000149011612`` and still round-trip
    exactly through :class:`MissionItem`, which rounds to float32 on construction.

    >>> compact_float32(0.1), compact_float32(float("nan"))
    (0.1, None)
    """
    if math.isnan(value):
        return None
    if type(value) is float:  # what items hold; other numbers (numpy scalars, ints) are rare
        # ±0.0 is its own shortest decimal, and the cache would take -0.0 for 0.0 (equal keys)
        return _shortest_float32(value) if value else value
    return _format_float32(value)


def _format_float32(value: float) -> float:
    return float(str(np.float32(value)))


# A mission repeats a few values (the radii, the altitude, -1, 1) over and over, and formatting a
# float32 costs ~20 times a cache hit. Keys are non-zero, non-NaN plain floats only, so equal
# keys are the same number; bounded for a long-running server.
_shortest_float32 = functools.lru_cache(maxsize=4096)(_format_float32)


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
        if not -90.0 <= item.lat_deg <= 90.0:
            raise MissionError(f"{field}.x", f"latitude {item.lat_deg} is outside [-90, 90]")
        if not -180.0 <= item.lon_deg <= 180.0:
            raise MissionError(f"{field}.y", f"longitude {item.lon_deg} is outside [-180, 180]")
        low, high = ALTITUDE_RANGE_M
        if not low <= item.z <= high:  # False for NaN as well
            raise MissionError(f"{field}.z", f"altitude {item.z} m is outside [{low:g}, {high:g}]")
    for name, (low, high) in _INT_RANGES.items():
        value = getattr(item, name)
        if not low <= value <= high:
            raise MissionError(f"{field}.{name}", f"{value} is outside [{low}, {high}]")
    if item.mission_type not in (MissionType.MISSION, MissionType.FENCE, MissionType.RALLY):
        raise MissionError(f"{field}.mission_type", f"expected 0, 1 or 2, got {item.mission_type}")
    for name in (*_PARAMS, "z"):
        if math.isinf(getattr(item, name)):
            raise MissionError(f"{field}.{name}", "must be finite, or NaN for unset")


def home_item(home: Origin, *, seq: int = 0, current: int = 1) -> MissionItem:
    """The home position as ArduPilot stores it at seq 0 and Mission Planner writes it on line 0:
    a NAV_WAYPOINT in frame GLOBAL (altitude above mean sea level), all params zero."""
    return MissionItem(
        seq=seq,
        frame=Frame.GLOBAL,
        command=Command.NAV_WAYPOINT,
        current=current,
        x=round(home.lat * _DEG_E7),
        y=round(home.lon * _DEG_E7),
        z=home.alt_m,
    )


def _home_of(item: MissionItem) -> Origin:
    return Origin(item.lat_deg, item.lon_deg, item.z)


@dataclass(frozen=True, slots=True)
class Mission:
    """The items of one mission type, validated, with the metadata mission files need.

    ``home`` is quantised as the wire carries it (1e-7 degree, float32 altitude) so that a mission
    written to a file and read back compares equal. For ``ardupilot`` it is item 0 (given or
    not: a different one is an error), a command with a position in a global frame, its altitude
    as that frame has it (GLOBAL's is above mean sea level); for ``px4`` it is separate and may
    be unknown (``None``), e.g. for a mission downloaded from a vehicle.
    """

    items: tuple[MissionItem, ...]
    flavour: str = "ardupilot"
    home: Origin | None = None

    def __post_init__(self) -> None:
        items = tuple(self.items)
        object.__setattr__(self, "items", items)
        _check_choice(self.flavour, FLAVOURS, "mission.flavour")
        if len(items) > MAX_ITEMS:
            raise MissionError("mission", _too_many(len(items), MAX_ITEMS))
        for index, item in enumerate(items):
            field = f"mission.items[{index}]"
            if not isinstance(item, MissionItem):
                raise MissionError(field, f"expected a MissionItem, got {type(item).__name__}")
            if item.seq != index:
                raise MissionError(
                    f"{field}.seq", f"expected {index} (contiguous from 0), got {item.seq}"
                )
            if item.mission_type != items[0].mission_type:
                raise MissionError(
                    f"{field}.mission_type",
                    f"{item.mission_type} differs from item 0's {items[0].mission_type}",
                )
            check_item(item, field)
        if self.home is not None and not isinstance(self.home, Origin):
            raise MissionError(
                "mission.home", f"expected an Origin, got {type(self.home).__name__}"
            )
        home = None if self.home is None else _home_of(home_item(self.home))
        if self.flavour == "ardupilot" and items:
            # Home has a position. Its frame may be any global one: ArduPilot replaces item 0
            # with the home it knows, and its own autotest files write some in frame 3.
            if items[0].frame not in GLOBAL_FRAMES:
                raise MissionError(
                    "mission.items[0].frame",
                    "an ardupilot mission's item 0 is home, in a global frame (e.g. GLOBAL, 0); "
                    f"got {items[0].frame}",
                )
            if not has_global_position(items[0].frame, items[0].command):
                raise MissionError(
                    "mission.items[0].command",
                    "an ardupilot mission's item 0 is home, a command with a position "
                    f"(e.g. NAV_WAYPOINT, 16); got {items[0].command}",
                )
            item_home = _home_of(items[0])
            if home is not None and home != item_home:
                raise MissionError(
                    "mission.home", f"{home} differs from item 0 (the ardupilot home), {item_home}"
                )
            home = item_home
        object.__setattr__(self, "home", home)

    @classmethod
    def from_items(
        cls, items: Iterable[MissionItem], *, flavour: str = "ardupilot", home: Origin | None = None
    ) -> Mission:
        """A validated mission from items (e.g. downloaded from a vehicle or read from a file)."""
        return cls(tuple(items), flavour, home)

    @classmethod
    def _from_checked(
        cls, items: tuple[MissionItem, ...], flavour: str, home: Origin | None
    ) -> Mission:
        """The mission taken as it is, without ``__post_init__``: for :func:`build_mission`,
        which checked every value its items are made of and made ``home`` as the wire carries
        it (what ``__post_init__`` would store)."""
        mission = object.__new__(cls)
        object.__setattr__(mission, "items", items)
        object.__setattr__(mission, "flavour", flavour)
        object.__setattr__(mission, "home", home)
        return mission

    @property
    def mission_type(self) -> MissionType:
        return MissionType(self.items[0].mission_type) if self.items else MissionType.MISSION

    @property
    def speed_mps(self) -> float | None:
        """The speed set by the first DO_CHANGE_SPEED item, or ``None`` if there is none."""
        for item in self.items:
            if item.command == Command.DO_CHANGE_SPEED:
                return item.param2
        return None

    def check_capacity(self, capacity: int) -> None:
        """Raise :class:`MissionError` if the items do not fit a vehicle holding ``capacity``."""
        if len(self.items) > _check_capacity(capacity):
            raise MissionError("mission", _too_many(len(self.items), capacity))


def _too_many(count: int, capacity: int) -> str:
    return f"{count} items exceed the capacity of {capacity}"


def _check_choice(value: object, choices: Sequence[str], field: str) -> str:
    if value not in choices:
        names = ", ".join(repr(c) for c in choices[:-1]) + f" or {choices[-1]!r}"
        raise MissionError(field, f"expected {names}, got {value!r}")
    return str(value)


def _mission_error(exc: GeoError) -> MissionError:
    """The geo helpers' GeoError as a MissionError (same field, same reason), so that the
    builder raises one class. (A plain ``except``: a context manager costs more than the check.)"""
    return MissionError(exc.field, exc.reason)


def _check_number(value: object, field: str) -> float:
    try:
        return finite_number(value, field)
    except GeoError as exc:
        raise _mission_error(exc) from exc


def _check_positive(value: object, field: str) -> float:
    number = _check_number(value, field)
    if number <= 0:
        raise MissionError(field, f"must be > 0, got {number!r}")
    return check_float32(number, field)


def _check_bool(value: object, field: str) -> bool:
    if not isinstance(value, bool):
        raise MissionError(field, f"expected true or false, got {value!r}")
    return value


def _check_capacity(capacity: object) -> int:
    if isinstance(capacity, bool) or not isinstance(capacity, int) or capacity < 1:
        raise MissionError("capacity", f"expected a positive whole number, got {capacity!r}")
    return capacity


def _check_altitude(altitude: float, field: str, what: str) -> None:
    low, high = ALTITUDE_RANGE_M
    if not low <= altitude <= high:
        raise MissionError(field, f"{what} {altitude!r} m is outside [{low:g}, {high:g}] m")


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
    """One item of :func:`build_mission` from values it checked (floats already float32-exact),
    ``current`` on seq 0, ``autocontinue`` everywhere, type MISSION, without validating it again."""
    current = int(seq == 0)
    return MissionItem._from_checked(
        (seq, int(frame), int(command), current, 1, param1, param2, param3, param4, x, y, z, 0)
    )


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
    flavour = _check_choice(flavour, FLAVOURS, "mission.flavour")
    end = _check_choice(end, END_ACTIONS, "mission.end")
    takeoff = _check_bool(takeoff, "mission.takeoff")
    pass_through = _check_bool(pass_through, "mission.pass_through")
    altitude = _check_number(altitude_m, "mission.altitude_m")
    _check_altitude(altitude, "mission.altitude_m", "altitude")
    if takeoff and altitude <= 0:
        raise MissionError(
            "mission.altitude_m", f"a takeoff needs an altitude above home (> 0), got {altitude!r}"
        )
    speed = None if speed_mps is None else _check_positive(speed_mps, "mission.speed_mps")
    radius = _check_positive(acceptance_radius_m, "mission.acceptance_radius_m")
    if not isinstance(origin, Origin):
        raise MissionError("origin", f"expected an Origin, got {type(origin).__name__}")
    try:
        waypoints = as_points(waypoints_enu, "waypoints")
    except GeoError as exc:
        raise _mission_error(exc) from exc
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
    up = waypoints[:, 2] if waypoints.shape[1] == 3 else np.zeros(len(waypoints))
    relative = altitude + up
    low, high = ALTITUDE_RANGE_M
    outside = np.flatnonzero(~((relative >= low) & (relative <= high)))
    if outside.size:
        index = int(outside[0])
        _check_altitude(
            float(relative[index]),
            f"waypoints[{index}]",
            "altitude relative to home (altitude_m + up)",
        )
    count = (flavour == "ardupilot") + takeoff + (speed is not None) + len(waypoints)
    count += end != "none"
    limit = MAX_ITEMS if capacity is None else _check_capacity(capacity)
    if count > limit:
        raise MissionError("mission", _too_many(count, limit))
    try:
        lat_deg, lon_deg, _ = _geodetic_columns(waypoints[:, :2], origin, rotation_deg)
    except GeoError as exc:
        raise _mission_error(exc) from exc

    x = np.rint(lat_deg * _DEG_E7).astype(np.int64).tolist()
    y = np.rint(lon_deg * _DEG_E7).astype(np.int64).tolist()
    z = as_float32_list(relative)
    altitude32, radius32 = as_float32_list([altitude, radius])
    pass_radius32 = 0.0 if pass_through else radius32
    # Every value below was checked above, is a constant, or is a position that pymap3d keeps
    # within [-90, 90] x [-180, 180]: the items are made as they are, without validating each
    # again. The exception is home, made from the caller's origin altitude: it is built by the
    # validating constructor and, as item 0 of an ardupilot mission, checked as Mission would.
    home = home_item(origin)
    if flavour == "ardupilot":
        check_item(home, "mission.items[0]")
    relative_frame, nan = Frame.GLOBAL_RELATIVE_ALT, math.nan
    items = [home] if flavour == "ardupilot" else []
    seqs = itertools.count(len(items))
    if takeoff:
        # ArduPilot takes off where it stands (x = y = 0); PX4 takes the takeoff position.
        tx, ty = (x[0], y[0]) if flavour == "px4" else (0, 0)
        items.append(
            _built_item(
                next(seqs),
                relative_frame,
                Command.NAV_TAKEOFF,
                param4=nan,
                x=tx,
                y=ty,
                z=altitude32,
            )
        )
    if speed is not None:
        speed32 = as_float32(speed)
        items.append(
            _built_item(
                next(seqs),
                Frame.MISSION,
                Command.DO_CHANGE_SPEED,
                param1=1.0,
                param2=speed32,
                param3=-1.0,
            )
        )
    items.extend(
        _built_item(
            next(seqs),
            relative_frame,
            Command.NAV_WAYPOINT,
            param2=radius32,
            param3=pass_radius32,
            param4=nan,
            x=lat,
            y=lon,
            z=alt,
        )
        for lat, lon, alt in zip(x, y, z, strict=True)
    )
    if end == "rtl":
        items.append(_built_item(next(seqs), Frame.MISSION, Command.NAV_RETURN_TO_LAUNCH))
    elif end == "land":
        items.append(
            _built_item(next(seqs), relative_frame, Command.NAV_LAND, param4=nan, x=x[-1], y=y[-1])
        )
    return Mission._from_checked(tuple(items), flavour, _home_of(home))


# --- comparing ---------------------------------------------------------------------------------

_COMPARED = tuple(f.name for f in fields(MissionItem) if f.name != "seq")
_POSITION = ("x", "y", "z")


def _show(value: object) -> str:
    if isinstance(value, float):
        shown = compact_float32(value)
        return "nan" if shown is None else repr(shown)
    return repr(value)


def diff_items(
    sent: Sequence[MissionItem],
    received: Sequence[MissionItem],
    *,
    ignore_home: bool = False,
    ignore: Collection[str] = (),
) -> list[str]:
    """Human-readable differences between two item lists, item by item; empty when equal.

    NaN equals NaN (an unset parameter stays unset). ``ignore_home=True`` skips the position of
    seq 0: ArduPilot replaces the home item with the vehicle's actual home when it gets a fix.
    ``ignore`` names item fields not to compare (e.g. ``{"current"}``, which a vehicle may set
    to its own current item).

    >>> a = MissionItem(seq=0, frame=3, command=16, param2=2.0)
    >>> diff_items([a], [MissionItem(seq=0, frame=3, command=16, param2=3.0)])
    ['seq 0: param2 sent 2.0, received 3.0']
    """
    unknown = set(ignore) - set(_COMPARED) - {"seq"}
    if unknown:
        raise MissionError("ignore", f"not MissionItem fields: {sorted(unknown)}")
    compared = [name for name in ("seq", *_COMPARED) if name not in ignore]
    differences = []
    if len(sent) != len(received):
        differences.append(f"item count: sent {len(sent)}, received {len(received)}")
    for index, (mine, theirs) in enumerate(zip(sent, received, strict=False)):
        for name in compared:
            if ignore_home and index == 0 and name in _POSITION:
                continue
            ours, yours = getattr(mine, name), getattr(theirs, name)
            if ours != yours and not (_is_nan(ours) and _is_nan(yours)):
                differences.append(
                    f"seq {index}: {name} sent {_show(ours)}, received {_show(yours)}"
                )
    return differences


def _is_nan(value: object) -> bool:
    return isinstance(value, float) and math.isnan(value)


# --- plain dictionaries (the plan document's "mission" and the API) -------------------------------

_ITEM_INTS = ("seq", "frame", "command", "current", "autocontinue", "x", "y", "mission_type")
_ITEM_FLOATS = (*_PARAMS, "z")
_ITEM_DEFAULTS = {"current": 0, "autocontinue": 1, "mission_type": int(MissionType.MISSION)}


def item_to_dict(item: MissionItem) -> dict[str, Any]:
    """One item as JSON-ready data: the MISSION_ITEM_INT field names, plus ``lat``/``lon`` in
    degrees for readers (``x``/``y`` stay the truth); NaN becomes ``None``."""
    # Spelt out (the keys of _ITEM_INTS, then _ITEM_FLOATS): a literal is twice as fast as a loop.
    return {
        "seq": item.seq,
        "frame": item.frame,
        "command": item.command,
        "current": item.current,
        "autocontinue": item.autocontinue,
        "x": item.x,
        "y": item.y,
        "mission_type": item.mission_type,
        "param1": compact_float32(item.param1),
        "param2": compact_float32(item.param2),
        "param3": compact_float32(item.param3),
        "param4": compact_float32(item.param4),
        "z": compact_float32(item.z),
        "lat": item.lat_deg,
        "lon": item.lon_deg,
    }


def item_from_dict(data: Mapping[str, Any], field: str = "item") -> MissionItem:
    """The inverse of :func:`item_to_dict` (``lat``/``lon`` are ignored: ``x``/``y`` rule;
    ``current``, ``autocontinue`` and ``mission_type`` may be left out). Errors name
    ``field.<key>``."""
    if not isinstance(data, Mapping):
        raise MissionError(field, f"expected an object, got {type(data).__name__}")
    values: dict[str, Any] = {}
    for name in _ITEM_INTS:
        value = data.get(name, _ITEM_DEFAULTS.get(name))
        if isinstance(value, bool) or not isinstance(value, int):
            raise MissionError(f"{field}.{name}", f"expected an integer, got {value!r}")
        values[name] = value
    for name in _ITEM_FLOATS:
        if name not in data:
            raise MissionError(f"{field}.{name}", "missing")
        value = data[name]
        if value is None:
            values[name] = math.nan
        elif isinstance(value, bool) or not isinstance(value, int | float):
            raise MissionError(f"{field}.{name}", f"expected a number or null, got {value!r}")
        else:
            values[name] = check_float32(float(value), f"{field}.{name}")
    item = MissionItem(**values)
    check_item(item, field)
    return item


def mission_to_dict(mission: Mission) -> dict[str, Any]:
    """``{"flavour", "home": {"lat", "lon", "alt_m"} | None, "speed_mps", "items": [...]}``;
    ``speed_mps`` is informative (it is read from the items)."""
    home = mission.home
    return {
        "flavour": mission.flavour,
        "home": None if home is None else {"lat": home.lat, "lon": home.lon, "alt_m": home.alt_m},
        "speed_mps": mission.speed_mps,
        "items": [item_to_dict(item) for item in mission.items],
    }


def mission_from_dict(data: Mapping[str, Any]) -> Mission:
    """The inverse of :func:`mission_to_dict`; errors name ``mission.<key>``."""
    if not isinstance(data, Mapping):
        raise MissionError("mission", f"expected an object, got {type(data).__name__}")
    items = data.get("items")
    if not isinstance(items, list):
        raise MissionError("mission.items", f"expected a list, got {items!r}")
    home = data.get("home")
    if home is not None:
        if not isinstance(home, Mapping) or set(home) != {"lat", "lon", "alt_m"}:
            raise MissionError("mission.home", f"expected {{lat, lon, alt_m}} or null, got {home}")
        try:
            home = Origin(home["lat"], home["lon"], home["alt_m"])
        except GeoError as exc:
            raise MissionError(exc.field.replace("origin", "mission.home"), exc.reason) from exc
    return Mission.from_items(
        (item_from_dict(item, f"mission.items[{i}]") for i, item in enumerate(items)),
        flavour=data.get("flavour", "ardupilot"),
        home=home,
    )
