r"""Geo-referencing: local east/north/up metres around an origin <-> WGS84 latitude/longitude.

A plan lives in a local frame: metres east and north of node 1 (the origin), optionally turned by
a grid rotation, with an optional height offset *up*. A mission lives in WGS84. This module maps
one onto the other with pymap3d's exact ENU <-> geodetic transforms (through ECEF, no flat-earth
approximation), vectorised over whole arrays.

Grid rotation
    ``rotation_deg`` turns the local grid **counter-clockwise, seen from above, about the origin**
    before it is geo-referenced:

    .. math::

        e = \cos\theta \, e_{grid} - \sin\theta \, n_{grid}, \qquad
        n = \sin\theta \, e_{grid} + \cos\theta \, n_{grid}

    so ``rotation_deg = 90`` sends the grid's east axis to true north and its north axis to true
    west. This is the same sense as the signed curvature of the design (a left turn is positive).

Horizontal positions, shape ``(n, 2)``
    An east/north pair is a point of the origin's tangent plane (``up = 0``); its latitude and
    longitude are those of the foot of the ellipsoid normal through it. The way back intersects the
    normal at (lat, lon) with the tangent plane, so both directions are exact inverses and a
    waypoint's map position does not depend on how high it is flown. The tangent plane shortens
    distances by about :math:`d^3 / (3 R^2)` against the geodesic (1 m at 50 km), which is the
    price of a planar grid.

Positions with height, shape ``(n, 3)``
    East/north/up go through ECEF both ways (pymap3d ``enu2geodetic`` / ``geodetic2enu``). The
    third geodetic column is the height in metres in the origin's vertical datum (``alt_m``, above
    mean sea level): the geoid-ellipsoid separation is taken as constant over a mission, which it
    is to a few metres over 50 km.

The round trip local -> WGS84 -> local is exact to well under a millimetre for missions of 50 km.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymap3d
from numpy.typing import ArrayLike, NDArray

from mavlink.errors import InvalidMission
from mavlink.mission.checks import (
    ALTITUDE_RANGE_M,
    LATITUDE_RANGE,
    LONGITUDE_RANGE,
    finite_number,
    within,
)

__all__ = [
    "GeoError",
    "Origin",
    "as_points",
    "enu_to_geodetic",
    "geodetic_columns",
    "geodetic_to_enu",
    "rotate_en",
]


# pymap3d's default ellipsoid, made once instead of twice per call.
_WGS84 = pymap3d.Ellipsoid.from_name("wgs84")


class GeoError(InvalidMission):
    """A bad origin, rotation or point array (an input error, a ``ValueError``, in
    :mod:`mavlink.errors`' tree). ``field`` names the offending request field, ``reason`` says
    what is wrong with it; the message is ``"<field>: <reason>"``."""


@dataclass(frozen=True, slots=True)
class Origin:
    """The geo-reference of node 1: WGS84 latitude and longitude in degrees, altitude in metres
    above mean sea level. Validated on construction; errors name ``origin.lat`` / ``origin.lon`` /
    ``origin.alt_m`` as the request JSON does.
    """

    lat: float
    lon: float
    alt_m: float

    def __post_init__(self) -> None:
        lat = finite_number(self.lat, "origin.lat", GeoError)
        lon = finite_number(self.lon, "origin.lon", GeoError)
        alt_m = finite_number(self.alt_m, "origin.alt_m", GeoError)
        within(lat, "origin.lat", "latitude", LATITUDE_RANGE, error=GeoError)
        within(lon, "origin.lon", "longitude", LONGITUDE_RANGE, error=GeoError)
        within(alt_m, "origin.alt_m", "altitude", ALTITUDE_RANGE_M, unit=" m", error=GeoError)
        object.__setattr__(self, "lat", lat)
        object.__setattr__(self, "lon", lon)
        object.__setattr__(self, "alt_m", alt_m)


def as_points(points: ArrayLike, field: str = "points") -> NDArray[np.float64]:
    """Validate a caller's ``(n, 2)`` or ``(n, 3)`` array of finite numbers and return it as
    float64 (a view when it already is one: nothing here writes to it). Errors name ``field``
    and, for a bad row, its index (``waypoints[3]``)."""
    try:
        array = np.asarray(points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise GeoError(field, f"expected an array of numbers: {exc}") from exc
    if array.ndim != 2 or array.shape[1] not in (2, 3):
        raise GeoError(field, f"expected an array of shape (n, 2) or (n, 3), got {array.shape}")
    bad = ~np.isfinite(array).all(axis=1)
    if bad.any():
        first = int(np.flatnonzero(bad)[0])
        row = array[first].tolist()
        raise GeoError(f"{field}[{first}]", f"coordinates must be finite, got {row}")
    return array


def rotate_en(east_north: NDArray[np.float64], rotation_deg: float) -> NDArray[np.float64]:
    """Turn ``(n, 2)`` east/north pairs counter-clockwise by ``rotation_deg`` about (0, 0).

    Returns a new array; ``rotate_en(rotate_en(p, a), -a)`` gives ``p`` back.

    >>> rotate_en(np.array([[1.0, 0.0]]), 90.0).round(12).tolist()
    [[0.0, 1.0]]
    """
    return np.column_stack(_rotated(east_north[:, 0], east_north[:, 1], rotation_deg))


def _rotated(
    east: NDArray[np.float64], north: NDArray[np.float64], rotation_deg: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """:func:`rotate_en` as separate ``(n,)`` east and north columns."""
    theta = math.radians(finite_number(rotation_deg, "rotation_deg", GeoError))
    cos, sin = math.cos(theta), math.sin(theta)
    return cos * east - sin * north, sin * east + cos * north


def enu_to_geodetic(
    points_enu: ArrayLike, origin: Origin, *, rotation_deg: float = 0.0
) -> NDArray[np.float64]:
    """Geo-reference local points.

    ``points_enu`` is ``(n, 2)`` grid east/north metres or ``(n, 3)`` east/north/up metres around
    ``origin``, in the grid's own axes (``rotation_deg`` is applied first, see the module
    docstring). Returns ``(n, 2)`` ``[lat, lon]`` degrees, or ``(n, 3)`` ``[lat, lon, alt_m]``
    with ``alt_m`` in the origin's datum. Longitudes come back within (-180, 180].

    >>> o = Origin(45.0, 10.0, 0.0)
    >>> lat, lon = enu_to_geodetic([[0.0, 100.0]], o)[0]
    >>> float(round((lat - 45.0) * 111_132.95, 2)), float(round(lon - 10.0, 12))
    (100.0, 0.0)
    """
    array = as_points(points_enu, "points_enu")
    lat, lon, alt = geodetic_columns(array, origin, rotation_deg)
    columns = (lat, lon, alt) if array.shape[1] == 3 else (lat, lon)
    return np.column_stack(columns).astype(np.float64, copy=False)


def geodetic_columns(
    array: NDArray[np.float64], origin: Origin, rotation_deg: float
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """:func:`enu_to_geodetic` of an array :func:`as_points` has checked, as separate ``(n,)``
    latitude, longitude and altitude columns (for a builder that needs them apart)."""
    east, north = _rotated(array[:, 0], array[:, 1], rotation_deg)
    up = array[:, 2] if array.shape[1] == 3 else np.zeros(len(array))
    lat, lon, alt = pymap3d.enu2geodetic(
        east, north, up, origin.lat, origin.lon, origin.alt_m, _WGS84
    )
    lon = np.where(lon == -180.0, 180.0, lon)  # atan2 gives -180 for a -0.0 y: one meridian
    return lat, lon, alt


def geodetic_to_enu(
    points_geodetic: ArrayLike, origin: Origin, *, rotation_deg: float = 0.0
) -> NDArray[np.float64]:
    r"""The inverse of :func:`enu_to_geodetic`.

    ``points_geodetic`` is ``(n, 2)`` ``[lat, lon]`` degrees or ``(n, 3)`` ``[lat, lon, alt_m]``.
    Returns ``(n, 2)`` grid east/north or ``(n, 3)`` east/north/up metres, in the grid's axes.

    For ``(n, 2)`` input the point is the intersection of the ellipsoid normal at (lat, lon) with
    the origin's tangent plane. Along the normal, ENU is affine in the height ``h``:
    :math:`p(h) = p(h_0) + (h - h_0)\,\hat{n}`, so with ``u(h_0)`` and the normal's up component
    :math:`\hat{n}_u` the plane is met at :math:`h - h_0 = -u(h_0) / \hat{n}_u`.
    """
    rotation = finite_number(rotation_deg, "rotation_deg", GeoError)
    array = as_points(points_geodetic, "points_geodetic")
    lat, lon = array[:, 0], array[:, 1]
    if np.any(np.abs(lat) > 90.0):
        first = int(np.flatnonzero(np.abs(lat) > 90.0)[0])
        within(float(lat[first]), f"points_geodetic[{first}]", "latitude", LATITUDE_RANGE,
               error=GeoError)
    if array.shape[1] == 3:
        east, north, up = pymap3d.geodetic2enu(
            lat, lon, array[:, 2], origin.lat, origin.lon, origin.alt_m
        )
    else:
        east, north, up = pymap3d.geodetic2enu(
            lat, lon, np.full(len(array), origin.alt_m), origin.lat, origin.lon, origin.alt_m
        )
        # ENU of the normal's unit vector: the difference of two points one metre apart on it.
        e1, n1, u1 = pymap3d.geodetic2enu(
            lat, lon, np.full(len(array), origin.alt_m + 1.0), origin.lat, origin.lon, origin.alt_m
        )
        step = -up / (u1 - up)  # the normal is within ~0.5 deg of vertical at 50 km: no 0/0
        east, north = east + step * (e1 - east), north + step * (n1 - north)
    grid_en = rotate_en(np.column_stack((east, north)), -rotation)
    if array.shape[1] == 3:
        return np.column_stack((grid_en, up))
    return grid_en
