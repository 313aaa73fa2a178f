"""GeoJSON (RFC 7946) of a mission and the curve it flies, for map viewers.

A FeatureCollection: the flown curve as a LineString and each positioned item as a Point,
``[lon, lat]`` with 8 decimals (about 1 mm); altitudes are properties, not a third
coordinate, because RFC 7946 heights are above the ellipsoid and mission heights are not.
Given a fence, each polygon zone is a Polygon (its ring closed, vertices in the fence's order)
and each circle zone a Point with a ``radius_m`` property (GeoJSON has no circle), both with
``kind`` ``inclusion`` or ``exclusion``; its return point and each rally point are Points of
``kind`` ``return_point`` and ``rally_point``.
A curve that crosses the antimeridian is not cut in two (RFC 7946 section 3.1.9 asks for it);
missions there are rare enough that this is left to the viewer. GeoJSON is written, never read.
"""

from __future__ import annotations

import json
from typing import Any

from numpy.typing import ArrayLike

from mavlink.mission.checks import MissionError
from mavlink.mission.fence import fence_zones, rally_points
from mavlink.mission.geo import GeoError, Origin, as_points, enu_to_geodetic
from mavlink.mission.items import Command, Frame, MissionItem
from mavlink.mission.model import Mission
from mavlink.mission.wire import has_global_position

__all__ = ["dumps_geojson", "geojson_document"]


def _lonlat(lat: float, lon: float) -> list[float]:
    return [round(float(lon), 8), round(float(lat), 8)]


def geojson_document(
    mission: Mission,
    *,
    curve_enu: ArrayLike | None = None,
    origin: Origin | None = None,
    rotation_deg: float = 0.0,
    curve_latlon: ArrayLike | None = None,
    fence: Mission | None = None,
    rally: Mission | None = None,
) -> dict[str, Any]:
    """The mission (and the flown curve, the ``fence`` and the ``rally`` points, when given) as
    an RFC 7946 FeatureCollection.

    The curve is given either as ``curve_enu`` ``(m, 2|3)`` grid metres around ``origin``
    (default: ``mission.home``) turned by ``rotation_deg``, or as ``curve_latlon`` ``(m, 2)``
    ``[lat, lon]`` degrees; it becomes a LineString feature (``"name": "curve"``). Every item
    with a position (a global frame and a command whose params 5/6 are one, see
    :mod:`mavlink.mission.wire`) becomes a Point with properties ``seq``, ``command`` (number),
    ``name`` (e.g. ``NAV_WAYPOINT``), ``frame``, ``altitude_rel_m`` (above home) and
    ``altitude_amsl_m``; ArduPilot's takeoff at 0, 0 ("here") is left out, it has no position.
    The fence's zones and points and the rally points follow (see the module docstring), each
    with ``zone`` (its index among the polygons, the circles, the rally points); zones with
    ``group``, points with ``altitude_rel_m``.
    """
    if curve_enu is not None and curve_latlon is not None:
        raise MissionError("curve", "give curve_enu or curve_latlon, not both")
    features = []
    if curve_enu is not None or curve_latlon is not None:
        try:
            if curve_enu is not None:
                reference = origin if origin is not None else mission.home
                if reference is None:
                    raise MissionError(
                        "origin", "curve_enu needs an origin; the mission has no home"
                    )
                latlon = enu_to_geodetic(
                    as_points(curve_enu, "curve_enu")[:, :2], reference, rotation_deg=rotation_deg
                )
            else:
                latlon = as_points(curve_latlon, "curve_latlon")[:, :2]
        except GeoError as exc:
            raise MissionError(exc.field, exc.reason) from exc
        if len(latlon) < 2:
            raise MissionError("curve", f"a LineString needs at least 2 points, got {len(latlon)}")
        features.append(
            {
                "type": "Feature",
                "geometry": {
                    "type": "LineString",
                    "coordinates": [_lonlat(lat, lon) for lat, lon in latlon],
                },
                "properties": {"name": "curve"},
            }
        )
    features.extend(
        _point_feature(item, mission.home)
        for item in mission.items
        if has_global_position(item.frame, item.command) and (item.x, item.y) != (0, 0)
    )
    if fence is not None:
        features.extend(_fence_features(fence))
    if rally is not None:
        features.extend(
            _point("rally_point", lat, lon, {"zone": index, "altitude_rel_m": alt})
            for index, (lat, lon, alt) in enumerate(rally_points(rally))
        )
    return {"type": "FeatureCollection", "features": features}


def _kind(inclusion: bool) -> str:
    return "inclusion" if inclusion else "exclusion"


def _point(kind: str, lat: float, lon: float, properties: dict[str, Any]) -> dict[str, Any]:
    return {
        "type": "Feature",
        "geometry": {"type": "Point", "coordinates": _lonlat(lat, lon)},
        "properties": {"kind": kind, **properties},
    }


def _fence_features(fence: Mission) -> list[dict[str, Any]]:
    zones = fence_zones(fence)
    features = [
        {
            "type": "Feature",
            "geometry": {
                "type": "Polygon",
                # RFC 7946: a linear ring's last position is its first.
                "coordinates": [
                    [_lonlat(lat, lon) for lat, lon in (*polygon.vertices, polygon.vertices[0])]
                ],
            },
            "properties": {"kind": _kind(polygon.inclusion), "zone": index, "group": polygon.group},
        }
        for index, polygon in enumerate(zones.polygons)
    ]
    features.extend(
        _point(
            _kind(circle.inclusion),
            circle.lat,
            circle.lon,
            {"zone": index, "radius_m": circle.radius_m, "group": circle.group},
        )
        for index, circle in enumerate(zones.circles)
    )
    if zones.return_point is not None:
        lat, lon, alt = zones.return_point
        features.append(_point("return_point", lat, lon, {"altitude_rel_m": alt}))
    return features


def _point_feature(item: MissionItem, home: Origin | None) -> dict[str, Any]:
    relative = amsl = None
    if item.frame in (Frame.GLOBAL_RELATIVE_ALT, Frame.GLOBAL_RELATIVE_ALT_INT):
        relative = item.z
        amsl = None if home is None else home.alt_m + item.z
    elif item.frame in (Frame.GLOBAL, Frame.GLOBAL_INT):
        amsl = item.z
        relative = None if home is None else item.z - home.alt_m
    try:
        name = Command(item.command).name
    except ValueError:
        name = None
    return {
        "type": "Feature",
        "geometry": {"type": "Point", "coordinates": _lonlat(item.lat_deg, item.lon_deg)},
        "properties": {
            "seq": item.seq,
            "command": item.command,
            "name": name,
            "frame": item.frame,
            "altitude_rel_m": relative,
            "altitude_amsl_m": amsl,
        },
    }


def dumps_geojson(mission: Mission, **curve: Any) -> str:
    """:func:`geojson_document` as JSON text (same keyword arguments)."""
    return json.dumps(geojson_document(mission, **curve), indent=2, allow_nan=False) + "\n"
