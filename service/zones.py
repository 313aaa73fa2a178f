"""The request's zones, from the map to the grid and to the vehicle's geofence.

A zone is given in WGS84 (``polygon``: ``[[lat, lon], ...]``; ``circle``: ``{"center": [lat,
lon], "radius_m": r}``) or in the plan's local metres (``polygon_m``, ``circle_m``: east and north
of node 1 in the grid's own axes, as the plan's waypoints are), or as a GeoJSON
``FeatureCollection``. The planner takes them in grid metres (:func:`planner_zones`); the
autopilot takes the exclusion and inclusion zones as its fence, in WGS84 (:func:`request_fence`),
and the rally points as its rally list (:func:`request_rally`).

On a lattice with layers an exclusion or cost zone may act between ``floor_m`` and
``ceiling_m`` only (:mod:`planner.space.zones`): it is planned around in 3-D, but a MAVLink fence
has no altitude bounds (the vehicle would breach it flying over the zone), so such a zone is
left out of the fence (the zones document lists it under ``not_in_fence``), and the flown curve
is checked against it in 3-D (``banded_violations``) rather than on the map.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

import planner
from mavlink.mission import (
    FenceCircle,
    FencePolygon,
    Mission,
    MissionError,
    build_fence,
    build_rally,
)
from mavlink.mission.geo import Origin, enu_to_geodetic, geodetic_to_enu
from planner.clearance import Violation
from planner.space.grid import SpaceGrid
from planner.space.solve import solve_space
from planner.space.zones import UNBOUNDED, Band, ZonedSpace, apply_space_zones, banded_violations
from planner.tiebreak import CurveReport
from service.schemas import PlanRequest
from service.space import base_alt_m, terrain_check
from service.zone_specs import VehicleSpec, ZoneSpec


@dataclass(frozen=True)
class Frame:
    """Where the grid lies on the map: the request's origin (None without one) and rotation."""

    origin: Origin | None
    rotation_deg: float

    def to_grid(self, lat_lon: Sequence[Sequence[float]], field: str) -> np.ndarray:
        """``(n, 2)`` grid east/north metres of WGS84 ``[lat, lon]`` points."""
        if self.origin is None:
            raise planner.ZoneError(field, "a zone in latitude and longitude needs the "
                                    "request's origin; give one, or the zone in metres")
        return geodetic_to_enu(np.asarray(lat_lon, dtype=np.float64), self.origin,
                               rotation_deg=self.rotation_deg)

    def to_map(self, east_north: np.ndarray) -> np.ndarray:
        """``(n, 2)`` ``[lat, lon]`` of grid east/north metres."""
        assert self.origin is not None
        return enu_to_geodetic(east_north, self.origin, rotation_deg=self.rotation_deg)[:, :2]


def planner_zones(specs: Sequence[ZoneSpec], frame: Frame) -> list[planner.Zone]:
    """The zones in grid metres, each named by its place in the request (``zones[2]``)."""
    zones = []
    for index, spec in enumerate(specs):
        name = f"zones[{index}]"
        factor = spec.factor
        if spec.polygon is not None:
            zone = planner.polygon_zone(name, spec.kind, frame.to_grid(spec.polygon, name),
                                        factor)
        elif spec.polygon_m is not None:
            zone = planner.polygon_zone(name, spec.kind, spec.polygon_m, factor)
        elif spec.circle is not None:
            center = frame.to_grid([spec.circle.center], name)[0]
            zone = planner.circle_zone(name, spec.kind, tuple(center), spec.circle.radius_m,
                                       factor)
        else:
            zone = planner.circle_zone(name, spec.kind, tuple(spec.circle_m.center),
                                       spec.circle_m.radius_m, factor)
        zones.append(zone)
    return zones


def request_frame(request: PlanRequest) -> Frame:
    origin = request.origin
    return Frame(None if origin is None else Origin(origin.lat, origin.lon, origin.alt_m),
                 request.rotation_deg)


def zone_bands(request: PlanRequest) -> list[Band]:
    """Each zone's ``(floor_m, ceiling_m)`` above home, ``-inf`` / ``+inf`` where not given;
    :class:`planner.ZoneError` naming ``zones[i].floor_m`` (or ``.ceiling_m``) on a request
    without ``grid.layers``: a flat plan has no altitude to compare them with."""
    bands = []
    for index, spec in enumerate(request.zones):
        if spec.banded and request.grid.layers is None:
            field = "floor_m" if spec.floor_m is not None else "ceiling_m"
            raise planner.ZoneError(f"zones[{index}].{field}", "needs grid.layers: a flat plan "
                                    "has no altitude to compare it with")
        bands.append((UNBOUNDED[0] if spec.floor_m is None else spec.floor_m,
                      UNBOUNDED[1] if spec.ceiling_m is None else spec.ceiling_m))
    return bands


Zoned = planner.ZonedGrid | ZonedSpace


def apply_request_zones(request: PlanRequest, grid: planner.Grid | SpaceGrid,
                        max_zone_nodes: int) -> Zoned:
    """``grid`` with the request's zones applied (their windows holding at most
    ``max_zone_nodes`` nodes in all, on a lattice whatever their altitude bounds); the start and
    goal checked against them. A lattice (:class:`SpaceGrid`) gets a
    :class:`ZonedSpace`, the zones acting between their altitude bounds."""
    zones, bands = planner_zones(request.zones, request_frame(request)), zone_bands(request)
    if isinstance(grid, SpaceGrid):
        zoned: Zoned = apply_space_zones(grid, zones, bands, base_alt_m(request),
                                         request.margin_m, max_zone_nodes)
    else:
        zoned = planner.apply_zones(grid, zones, request.margin_m, max_zone_nodes)
    start, goal = _endpoints(request, grid)
    if 1 <= start <= grid.n_nodes and 1 <= goal <= grid.n_nodes:  # else solve names them
        zoned.check_endpoints(start, goal)
    return zoned


def solve_around(zoned: Zoned, request: PlanRequest, **solve_arguments: Any) -> planner.Solution:
    """:func:`planner.solve` on the zoned grid (:func:`planner.space.solve.solve_space` on a
    zoned lattice); when the goal is out of reach and one zone alone keeps it away, the
    :class:`planner.ZoneError` names that zone."""
    solve = solve_space if isinstance(zoned, ZonedSpace) else planner.solve
    try:
        return solve(zoned.grid, start=request.start, goal=request.goal, moves=request.moves,
                     **solve_arguments)
    except planner.UnreachableError as unreachable:
        start, goal = _endpoints(request, zoned.grid)
        zone = zoned.sealing_zone(start, goal, request.moves)
        if zone is None:
            raise
        raise planner.ZoneError(zone, f"closes every path from node {start} to node {goal} "
                                f"with moves {request.moves!r}") from unreachable


def closes_anything(zones: Sequence[planner.Zone]) -> bool:
    """Whether some zone is a boundary the flown curve must keep clear of (not a cost zone)."""
    return any(zone.kind != "cost" for zone in zones)


def clear_of(zoned: Zoned) -> tuple[planner.Zone, ...]:
    """The zones :func:`planner.fly_clear` keeps the flown curve clear of, on the map: all of a
    zoned grid's, a zoned lattice's without altitude bounds (the banded ones are checked in 3-D,
    :func:`banded_check`)."""
    return zoned.unbanded_zones if isinstance(zoned, ZonedSpace) else zoned.zones


def banded_check(zoned: Zoned, report: CurveReport) -> tuple[Violation, ...]:
    """The banded exclusion zones the flown curve (``report``'s) cuts into, within the margin
    across and up and down (:func:`planner.space.zones.banded_violations`); none on a grid."""
    if not isinstance(zoned, ZonedSpace):
        return ()
    return banded_violations(report, zoned.zones, zoned.bands, base_alt_m=zoned.base_alt_m,
                             cell_size_m=zoned.grid.cell_size_m, margin_m=zoned.margin_m)


def space_violations(request: PlanRequest, zoned: Zoned | None,
                     ) -> Callable[[CurveReport], tuple[Violation, ...]] | None:
    """What :func:`planner.fly_clear` measures of each curve beyond the zones on the map: the
    zones with altitude bounds it cuts into and its approach to the terrain; None on the plane
    and on a lattice with neither."""
    banded = isinstance(zoned, ZonedSpace) and bool(zoned.banded_exclusions)
    if request.grid.layers is None or not (banded or request.grid.terrain_m is not None):
        return None

    def violations(report: CurveReport) -> tuple[Violation, ...]:
        terrain = terrain_check(request, report)
        return (*(banded_check(zoned, report) if zoned is not None else ()),
                *(terrain.violations() if terrain is not None else ()))

    return violations


def zones_document(zoned: Zoned, flight: planner.Flight | None, margin_m: float,
                   banded: Sequence[Violation] = ()) -> dict[str, Any]:
    """The plan document's ``"zones"``: what the zones closed (on a lattice: voxels and the
    edges between them), the flown curve's clearance on the map, the exclusion zones with
    altitude bounds the fence leaves out (``not_in_fence``) and those the curve cuts into in 3-D
    (``banded_violations``, from :func:`banded_check`)."""
    effect = zoned.effect
    return {
        "margin_m": margin_m,
        "closed_nodes": int(effect.closed_nodes.sum()),
        "closed_edges": int(sum(int(closed.sum()) for closed in effect.closed_edges.values())),
        **(flight.clearance.as_dict() if flight else {"clearance_m": None, "violations": []}),
        "fallback": flight.fallback if flight else None,
        "attempts": [attempt.as_dict() for attempt in flight.attempts] if flight else [],
        "not_in_fence": list(zoned.banded_exclusions) if isinstance(zoned, ZonedSpace) else [],
        "banded_violations": [violation.as_dict() for violation in banded],
    }


def min_turn_radius(vehicle: VehicleSpec) -> float:
    """The vehicle's smallest turn radius, given or from its speed and bank."""
    if vehicle.min_turn_radius_m is not None:
        return vehicle.min_turn_radius_m
    return planner.turn_radius(vehicle.speed_mps, vehicle.max_bank_deg)


# --- the vehicle's fence and rally points ---------------------------------------------------

#: The fence builder's name of one of its zones (``fence.polygons[2]``) and what follows it.
_FENCE_ZONE = re.compile(r"fence\.(polygons|circles)\[(\d+)\](.*)")


@dataclass(frozen=True)
class FenceSources:
    """Where a fence's zones came from: the request's name of its ``k``-th polygon's and
    circle's shape (``zones[4].polygon_m``), so that a fence error names what the user wrote."""

    polygons: tuple[str, ...]
    circles: tuple[str, ...]

    def request_field(self, field: str) -> str:
        """The request's name of the fence builder's ``field``: ``fence.polygons[1]`` (too few
        vertices) is ``zones[4].polygon_m``, ``fence.polygons[1].vertices[3]``
        ``zones[4].polygon_m[3]``, ``fence.circles[0]`` (its centre) ``zones[2].circle.center``,
        ``fence.circles[0].radius_m`` ``zones[2].circle.radius_m``; the return point is the
        request's ``fence.return_point`` and the flavour its ``mission.flavour``; the fence as
        a whole (more items than MAVLink counts) is the ``zones``."""
        if field.startswith("fence.return_point"):
            return field
        if field == "fence.flavour":
            return "mission.flavour"
        match = _FENCE_ZONE.fullmatch(field)
        if match is None:
            return "zones"
        kind, index, rest = match.groups()
        shape = (self.polygons if kind == "polygons" else self.circles)[int(index)]
        if kind == "polygons" and (rest == "" or rest.startswith(".vertices[")):
            return shape + rest.removeprefix(".vertices")
        if kind == "circles" and rest in ("", ".radius_m"):
            return shape + (rest or ".center")
        return shape.rpartition(".")[0]  # the zone: its kind or group


def rally_field(field: str) -> str:
    """The request's name of the rally builder's ``field``: ``rally.points[4]`` is
    ``rally[4]``, the flavour ``mission.flavour``, anything else the ``rally`` list."""
    if field == "rally.flavour":
        return "mission.flavour"
    if field.startswith("rally.points["):
        return "rally" + field.removeprefix("rally.points")
    return "rally"


def _shape(spec: ZoneSpec) -> str:
    return next(name for name in ("polygon", "circle", "polygon_m", "circle_m")
                if getattr(spec, name) is not None)


def _fence_zone(spec: ZoneSpec, frame: Frame) -> FencePolygon | FenceCircle:
    """An exclusion or inclusion zone as a fence zone, in WGS84."""
    inclusion = spec.kind == "inclusion"
    if spec.polygon is not None:
        return FencePolygon([tuple(vertex) for vertex in spec.polygon], inclusion)
    if spec.polygon_m is not None:
        vertices = frame.to_map(np.asarray(spec.polygon_m, dtype=np.float64)).tolist()
        return FencePolygon([tuple(vertex) for vertex in vertices], inclusion)
    if spec.circle is not None:
        return FenceCircle(*spec.circle.center, spec.circle.radius_m, inclusion)
    center = frame.to_map(np.asarray([spec.circle_m.center], dtype=np.float64))[0].tolist()
    return FenceCircle(*center, spec.circle_m.radius_m, inclusion)


def request_fence(request: PlanRequest) -> Mission | None:
    """The vehicle's fence of ``request``: its exclusion and inclusion zones (cost zones are
    the planner's alone, and so are exclusion zones with ``floor_m`` / ``ceiling_m``: a fence
    has no altitude bounds) and ``fence.return_point``, in the request's ``mission.flavour``;
    None without an origin (no zone in metres can be placed) or with nothing to fence.

    A zone in WGS84 keeps the vertices it was given; one in metres is placed with the origin
    and rotation, as the waypoints are. Polygons come first, then circles, each in request
    order (the builder's order). Errors name the request's field (``zones[2].circle_m``)."""
    frame = request_frame(request)
    if frame.origin is None:
        return None
    polygons: list[FencePolygon] = []
    circles: list[FenceCircle] = []
    polygon_fields: list[str] = []
    circle_fields: list[str] = []
    for index, spec in enumerate(request.zones):
        if spec.kind == "cost" or spec.banded:
            continue
        zone = _fence_zone(spec, frame)
        field = f"zones[{index}].{_shape(spec)}"
        if isinstance(zone, FencePolygon):
            polygons.append(zone)
            polygon_fields.append(field)
        else:
            circles.append(zone)
            circle_fields.append(field)
    return_point = request.fence.return_point
    if not (polygons or circles or return_point):
        return None
    try:
        return build_fence(polygons, circles, return_point=return_point,
                           flavour=request.mission.flavour)
    except MissionError as exc:
        field = FenceSources(tuple(polygon_fields), tuple(circle_fields)).request_field(exc.field)
        reason = exc.reason if field != "zones" else f"the fence they make: {exc.reason}"
        raise MissionError(field, reason) from exc


def request_rally(request: PlanRequest) -> Mission | None:
    """The vehicle's rally points of ``request``, in its ``mission.flavour``; None without an
    origin (the plan has no mission to go with them) or without points. Errors name
    ``rally[4]``."""
    if request.origin is None or not request.rally:
        return None
    try:
        return build_rally(request.rally, flavour=request.mission.flavour)
    except MissionError as exc:
        raise MissionError(rally_field(exc.field), exc.reason) from exc


def _endpoints(request: PlanRequest, grid: planner.Grid | SpaceGrid) -> tuple[int, int]:
    return request.start or 1, request.goal or grid.n_nodes
