"""GeoJSON (RFC 7946) of a mission and the curve it flies, for map viewers.

A FeatureCollection: the flown curve as a LineString and each positioned item as a Point,
``[lon, lat]`` with 8 decimals (about 1 mm); altitudes are properties, not a third
coordinate, because RFC 7946 heights are above the ellipsoid and mission heights are not.
A curve that crosses the antimeridian is not cut in two (RFC 7946 section 3.1.9 asks for it);
missions there are rare enough that this is left to the viewer. GeoJSON is written, never read.
"""

from __future__ import annotations

import json
from typing import Any

from numpy.typing import ArrayLike

from mavlink.mission.checks import MissionError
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
) -> dict[str, Any]:
    """The mission (and the flown curve) as an RFC 7946 FeatureCollection.

    The curve is given either as ``curve_enu`` ``(m, 2|3)`` grid metres around ``origin``
    (default: ``mission.home``) turned by ``rotation_deg``, or as ``curve_latlon`` ``(m, 2)``
    ``[lat, lon]`` degrees; it becomes a LineString feature (``"name": "curve"``). Every item
    with a position (a global frame and a command whose params 5/6 are one, see
    :mod:`mavlink.mission.wire`) becomes a Point with properties ``seq``, ``command`` (number),
    ``name`` (e.g. ``NAV_WAYPOINT``), ``frame``, ``altitude_rel_m`` (above home) and
    ``altitude_amsl_m``; ArduPilot's takeoff at 0, 0 ("here") is left out, it has no position.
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
    return {"type": "FeatureCollection", "features": features}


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
