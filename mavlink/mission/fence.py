"""Geofences and rally points: the zones a vehicle must stay in or out of, and where it may go
instead of home, as the mission items of their own mission types.

:func:`build_fence` makes the fence (``MAV_MISSION_TYPE_FENCE``) of polygons and circles, each an
inclusion or an exclusion zone, and an optional return point; :func:`build_rally` the rally
points (``MAV_MISSION_TYPE_RALLY``). Both give a :class:`~mavlink.mission.model.Mission` of
that type, ``seq`` contiguous from 0, which the client uploads like a flight plan
(``client.upload(fence.items, MissionType.FENCE)``). :func:`fence_zones` and
:func:`rally_points` read the zones and points back out of such a mission (for the files).

The items, in this order, as QGroundControl sends them (its ``GeoFenceManager`` and
``RallyPointManager``):

==============================  ========================  ==========================================
item                            frame                     contents
==============================  ========================  ==========================================
polygon vertex, each in turn    GLOBAL (0)                5001 inclusion / 5002 exclusion, p1 vertex
                                                          count, p2 inclusion group, z = 0
circle                          GLOBAL (0)                5003 inclusion / 5004 exclusion, p1 radius
                                                          m, p2 inclusion group, z = 0
return point (at most one)      GLOBAL_RELATIVE_ALT (3)   5000, z = altitude above home
rally point                     GLOBAL_RELATIVE_ALT (3)   5100, z = altitude above home
==============================  ========================  ==========================================

``current`` is 0 and ``autocontinue`` 1 on every item. The inclusion group (MAVLink: the vehicle
must be inside every inclusion zone of a group, and inside at least one group) is 0 unless
given; ArduPilot and PX4 keep no group, so for them all inclusion zones are one. Fence altitudes
are 0: neither firmware has a floor or ceiling per zone (ArduPilot reads none back).

Errors are :class:`~mavlink.mission.checks.MissionError` naming the input as the request
JSON does: ``fence.polygons[2]`` (fewer than 3 vertices), ``fence.polygons[2].vertices[1]``
(a latitude of 300), ``fence.circles[0].radius_m``, ``fence.return_point``,
``rally.points[4]``.

What a vehicle gives back
    ArduPilot reads a fence item back with its command, param1, latitude and longitude only
    (``MissionItemProtocol_Fence::get_item_as_mission_item``: frame 0, z 0, no group); PX4 adds
    the altitude, in frame GLOBAL_INT (``MavlinkMissionManager::send_mission_item``). Rally
    points come back from ArduPilot in frame GLOBAL_RELATIVE_ALT with whole metres, from PX4 in
    GLOBAL_RELATIVE_ALT_INT. :func:`as_vehicles_keep` is the part of an item both keep, which
    is what a read-back is compared by.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

from mavlink.mission.checks import (
    ALTITUDE_RANGE_M,
    LATITUDE_RANGE,
    LONGITUDE_RANGE,
    MissionError,
    check_float32,
    check_radius,
    check_vertex_count,
    finite_number,
    is_integer,
    within,
)
from mavlink.mission.float32 import as_float32
from mavlink.mission.geo import Origin
from mavlink.mission.items import Command, Frame, MissionItem, MissionType
from mavlink.mission.model import FLAVOURS, Mission, check_choice, check_fits
from mavlink.mission.wire import DEG_E7

__all__ = [
    "FenceCircle",
    "FencePolygon",
    "FenceZones",
    "as_vehicles_keep",
    "build_fence",
    "build_rally",
    "fence_zones",
    "inside_inclusion_zones",
    "rally_points",
]

#: Mean Earth radius (m), as PX4's geo library measures distances to fence circles with.
_EARTH_RADIUS_M = 6_371_000.0

_POLYGON_COMMAND = {
    True: Command.NAV_FENCE_POLYGON_VERTEX_INCLUSION,
    False: Command.NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
}
_CIRCLE_COMMAND = {
    True: Command.NAV_FENCE_CIRCLE_INCLUSION,
    False: Command.NAV_FENCE_CIRCLE_EXCLUSION,
}
_INCLUSION = {
    command: inclusion
    for table in (_POLYGON_COMMAND, _CIRCLE_COMMAND)
    for inclusion, command in table.items()
}

#: Frames that say the same as another, older or newer name (MAVLink deprecates the _INT ones:
#: MISSION_ITEM_INT's x/y are integers whatever the frame's name).
_SAME_FRAME = {
    Frame.GLOBAL_INT: Frame.GLOBAL,
    Frame.GLOBAL_RELATIVE_ALT_INT: Frame.GLOBAL_RELATIVE_ALT,
    Frame.GLOBAL_TERRAIN_ALT_INT: Frame.GLOBAL_TERRAIN_ALT,
}


@dataclass(frozen=True, slots=True)
class FencePolygon:
    """A polygon zone: ``vertices`` as ``(lat, lon)`` degrees in order (not closed: the last
    vertex joins the first), an inclusion zone (the vehicle stays inside) or an exclusion zone
    (it stays out). ``group`` is an inclusion zone's group (param2). Checked by
    :func:`build_fence`, which names it by its place in the list."""

    vertices: Sequence[tuple[float, float]]
    inclusion: bool = True
    group: int = 0


@dataclass(frozen=True, slots=True)
class FenceCircle:
    """A circle zone: centre ``lat``, ``lon`` (degrees), ``radius_m`` > 0, inclusion or
    exclusion, and an inclusion zone's ``group``. Checked by :func:`build_fence`."""

    lat: float
    lon: float
    radius_m: float
    inclusion: bool = True
    group: int = 0


@dataclass(frozen=True, slots=True)
class FenceZones:
    """The zones a fence mission holds, as :func:`build_fence` takes them: what a ``.plan``'s
    ``geoFence`` and a GeoJSON map show. ``return_point`` is ``(lat, lon, alt_m)``, the
    altitude above home, or ``None``."""

    polygons: tuple[FencePolygon, ...] = ()
    circles: tuple[FenceCircle, ...] = ()
    return_point: tuple[float, float, float] | None = None


def build_fence(
    polygons: Sequence[FencePolygon] = (),
    circles: Sequence[FenceCircle] = (),
    *,
    return_point: Sequence[float] | None = None,
    flavour: str = "ardupilot",
    home: Origin | None = None,
    capacity: int | None = None,
) -> Mission:
    """The fence mission of ``polygons``, ``circles`` and ``return_point`` ``(lat, lon, alt_m)``
    (altitude above home), items as the module docstring shows. ``home`` is the vehicle's
    home, kept with the mission (not an item); ``capacity`` the target's fence item limit.

    >>> fence = build_fence([FencePolygon([(47.0, 8.0), (47.0, 8.01), (47.01, 8.0)])],
    ...                     [FenceCircle(47.005, 8.005, 50.0, inclusion=False)])
    >>> [(Command(item.command).name, item.param1) for item in fence.items][2:]
    [('NAV_FENCE_POLYGON_VERTEX_INCLUSION', 3.0), ('NAV_FENCE_CIRCLE_EXCLUSION', 50.0)]
    >>> try:
    ...     build_fence([FencePolygon([(47.0, 8.0), (47.0, 8.01)])])
    ... except MissionError as error:
    ...     print(error.field, "|", error.reason)
    fence.polygons[0] | a polygon needs at least 3 vertices, got 2
    """
    flavour = check_choice(flavour, FLAVOURS, "fence.flavour")
    polygons = _sequence(polygons, "fence.polygons")
    circles = _sequence(circles, "fence.circles")
    items: list[MissionItem] = []
    for index, polygon in enumerate(polygons):
        items += _polygon_items(polygon, f"fence.polygons[{index}]", len(items))
    for index, circle in enumerate(circles):
        items.append(_circle_item(circle, f"fence.circles[{index}]", len(items)))
    if return_point is not None:
        lat, lon, alt = _point(return_point, "fence.return_point")
        items.append(
            _relative_item(
                Command.NAV_FENCE_RETURN_POINT, lat, lon, alt, len(items), MissionType.FENCE
            )
        )
    if not items:
        raise MissionError(
            "fence", "no zones and no return point: a fence needs one (to remove a fence, clear it)"
        )
    _check_fits(len(items), capacity, "fence")
    return Mission.from_items(items, flavour=flavour, home=home)


def build_rally(
    points: Sequence[Sequence[float]],
    *,
    flavour: str = "ardupilot",
    home: Origin | None = None,
    capacity: int | None = None,
) -> Mission:
    """The rally mission of ``points``, each ``(lat, lon, alt_m)`` (altitude above home).

    >>> rally = build_rally([(47.0, 8.0, 30.0)])
    >>> rally.mission_type.name, rally.items[0].frame, rally.items[0].z
    ('RALLY', 3, 30.0)
    """
    flavour = check_choice(flavour, FLAVOURS, "rally.flavour")
    points = _sequence(points, "rally.points")
    if not points:
        raise MissionError("rally.points", "at least one rally point is needed, got none")
    _check_fits(len(points), capacity, "rally")
    items = [
        _relative_item(
            Command.NAV_RALLY_POINT, *_point(point, f"rally.points[{seq}]"), seq, MissionType.RALLY
        )
        for seq, point in enumerate(points)
    ]
    return Mission.from_items(items, flavour=flavour, home=home)


# --- the inputs, checked as they become items ---------------------------------------------------


def _sequence(value: object, field: str) -> Sequence:
    if isinstance(value, str | bytes) or not isinstance(value, Sequence):
        raise MissionError(field, f"expected a list, got {type(value).__name__}")
    return value


def _check_fits(count: int, capacity: int | None, field: str) -> None:
    """:func:`~mavlink.mission.model.check_fits`, its errors named for the fence or rally."""
    try:
        check_fits(count, capacity)
    except MissionError as exc:
        raise MissionError(field if exc.field == "mission" else exc.field, exc.reason) from None


def _check_bool(value: object, field: str) -> bool:
    if not isinstance(value, bool):
        raise MissionError(field, f"expected true or false, got {value!r}")
    return value


def _check_group(value: object, field: str) -> int:
    """An inclusion group: param2, a float32 that holds whole numbers exactly up to 2**24."""
    if not is_integer(value) or not 0 <= value <= 2**24:
        raise MissionError(field, f"expected a whole number in [0, 16777216], got {value!r}")
    return value


def _lat_lon(lat: object, lon: object, field: str) -> tuple[int, int]:
    """A latitude and longitude in degrees, as the wire's integers (degrees x 1e7)."""
    lat = within(finite_number(lat, field), field, "latitude", LATITUDE_RANGE)
    lon = within(finite_number(lon, field), field, "longitude", LONGITUDE_RANGE)
    return round(lat * DEG_E7), round(lon * DEG_E7)


def _point(value: object, field: str) -> tuple[int, int, float]:
    """``(lat, lon, alt_m)`` as the wire carries it; the altitude within the mission range."""
    if isinstance(value, str | bytes) or not isinstance(value, Sequence) or len(value) != 3:
        raise MissionError(field, f"expected [lat, lon, alt_m], got {value!r}")
    x, y = _lat_lon(value[0], value[1], field)
    alt = within(finite_number(value[2], field), field, "altitude", ALTITUDE_RANGE_M, unit=" m")
    return x, y, alt


def _polygon_items(polygon: object, field: str, first_seq: int) -> list[MissionItem]:
    if not isinstance(polygon, FencePolygon):
        raise MissionError(field, f"expected a FencePolygon, got {type(polygon).__name__}")
    inclusion = _check_bool(polygon.inclusion, f"{field}.inclusion")
    group = _check_group(polygon.group, f"{field}.group")
    vertices = _sequence(polygon.vertices, f"{field}.vertices")
    count = check_vertex_count(len(vertices), field)
    items = []
    for index, vertex in enumerate(vertices):
        where = f"{field}.vertices[{index}]"
        if isinstance(vertex, str | bytes) or not isinstance(vertex, Sequence) or len(vertex) != 2:
            raise MissionError(where, f"expected [lat, lon], got {vertex!r}")
        x, y = _lat_lon(vertex[0], vertex[1], where)
        items.append(
            _fence_item(first_seq + index, _POLYGON_COMMAND[inclusion], float(count), group, x, y)
        )
    return items


def _circle_item(circle: object, field: str, seq: int) -> MissionItem:
    if not isinstance(circle, FenceCircle):
        raise MissionError(field, f"expected a FenceCircle, got {type(circle).__name__}")
    inclusion = _check_bool(circle.inclusion, f"{field}.inclusion")
    group = _check_group(circle.group, f"{field}.group")
    x, y = _lat_lon(circle.lat, circle.lon, field)
    where = f"{field}.radius_m"
    radius = check_float32(check_radius(finite_number(circle.radius_m, where), where), where)
    # float32 is the wire's: a radius below its smallest positive value would arrive as 0.
    check_radius(as_float32(radius), where)
    return _fence_item(seq, _CIRCLE_COMMAND[inclusion], radius, group, x, y)


def _fence_item(seq: int, command: int, param1: float, group: int, x: int, y: int) -> MissionItem:
    return MissionItem(
        seq=seq,
        frame=Frame.GLOBAL,
        command=command,
        param1=param1,
        param2=float(group),
        x=x,
        y=y,
        mission_type=MissionType.FENCE,
    )


def _relative_item(
    command: int, x: int, y: int, alt: float, seq: int, mission_type: MissionType
) -> MissionItem:
    return MissionItem(
        seq=seq,
        frame=Frame.GLOBAL_RELATIVE_ALT,
        command=command,
        x=x,
        y=y,
        z=alt,
        mission_type=mission_type,
    )


# --- reading zones and points back --------------------------------------------------------------


def fence_zones(fence: Mission) -> FenceZones:
    """The zones of a fence mission (the inverse of :func:`build_fence`: ``build_fence`` of them
    gives back every fence it made). Positions in degrees, as exact decimals of the wire's
    1e-7; the return point's altitude as its item has it."""
    _check_type(fence, MissionType.FENCE, "fence")
    polygons, circles, return_point = [], [], None
    items, index = fence.items, 0
    while index < len(items):
        item = items[index]
        if item.command in _CIRCLE_COMMAND.values():
            circles.append(
                FenceCircle(
                    item.lat_deg,
                    item.lon_deg,
                    item.param1,
                    _INCLUSION[item.command],
                    int(item.param2),
                )
            )
            index += 1
        elif item.command == Command.NAV_FENCE_RETURN_POINT:
            return_point = (item.lat_deg, item.lon_deg, item.z)
            index += 1
        else:  # a polygon: the Mission checked that its vertices are in a row
            count = int(item.param1)
            vertices = tuple((v.lat_deg, v.lon_deg) for v in items[index : index + count])
            polygons.append(FencePolygon(vertices, _INCLUSION[item.command], int(item.param2)))
            index += count
    return FenceZones(tuple(polygons), tuple(circles), return_point)


def rally_points(rally: Mission) -> list[tuple[float, float, float]]:
    """The ``(lat, lon, alt_m)`` of each rally point (the inverse of :func:`build_rally`)."""
    _check_type(rally, MissionType.RALLY, "rally")
    return [(item.lat_deg, item.lon_deg, item.z) for item in rally.items]


def _check_type(mission: object, mission_type: MissionType, field: str) -> None:
    if not isinstance(mission, Mission):
        raise MissionError(field, f"expected a Mission, got {type(mission).__name__}")
    if not mission.items or mission.mission_type != mission_type:
        raise MissionError(
            f"{field}.mission_type",
            f"expected a {mission_type.name.lower()} ({int(mission_type)}), got "
            f"{'no items' if not mission.items else mission.mission_type.name.lower()}",
        )


def inside_inclusion_zones(fence: Mission, lat: float, lon: float) -> bool:
    """Whether ``lat``, ``lon`` lies inside every inclusion polygon and circle of ``fence``
    (PX4's rule since 1.15: the vehicle must be inside all of them). Polygons are tested on the
    plane of latitude and longitude and circles by great-circle distance, as PX4 tests them."""
    zones = fence_zones(fence)
    for polygon in zones.polygons:
        if polygon.inclusion and not _inside_polygon(polygon.vertices, lat, lon):
            return False
    return all(
        _distance_m(lat, lon, circle.lat, circle.lon) <= circle.radius_m
        for circle in zones.circles
        if circle.inclusion
    )


def _inside_polygon(vertices: Sequence[tuple[float, float]], lat: float, lon: float) -> bool:
    """Ray casting: an odd number of edges crossed eastward from the point means inside."""
    inside = False
    for (lat1, lon1), (lat2, lon2) in zip(vertices, [*vertices[1:], vertices[0]], strict=True):
        if (lat1 > lat) != (lat2 > lat):
            crossing = lon1 + (lat - lat1) * (lon2 - lon1) / (lat2 - lat1)
            if lon < crossing:
                inside = not inside
    return inside


def _distance_m(lat1: float, lon1: float, lat2: float, lon2: float) -> float:
    """Haversine distance on the mean Earth sphere."""
    phi1, phi2 = math.radians(lat1), math.radians(lat2)
    dphi, dlambda = phi2 - phi1, math.radians(lon2 - lon1)
    a = math.sin(dphi / 2) ** 2 + math.cos(phi1) * math.cos(phi2) * math.sin(dlambda / 2) ** 2
    return 2 * _EARTH_RADIUS_M * math.asin(math.sqrt(min(a, 1.0)))


def as_vehicles_keep(item: MissionItem) -> MissionItem:
    """``item`` as far as both ArduPilot and PX4 keep it (see the module docstring): what a
    read-back of it can be compared by. A flight-plan item is returned as it is; a fence item
    keeps its command, param1 and position (frame GLOBAL, no group, z 0); a rally point its
    command, frame (the _INT names read as the others) and position. Neither keeps
    ``autocontinue`` or ``current`` of them (PX4 and MAVSDK mark item 0 current on download)."""
    # What neither firmware keeps of a fence item or a rally point.
    dropped = {"current": 0, "autocontinue": 0, "param2": 0.0, "param3": 0.0, "param4": 0.0}
    if item.mission_type == MissionType.FENCE:
        return replace(item, frame=Frame.GLOBAL, z=0.0, **dropped)
    if item.mission_type == MissionType.RALLY:
        return replace(item, frame=_SAME_FRAME.get(item.frame, item.frame), param1=0.0, **dropped)
    return item
