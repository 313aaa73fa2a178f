"""The paper's request with a fence and rally points, for the tests of plans that carry them:
an inclusion polygon in WGS84 around the whole grid (and the vehicle's home, node 1), a cost zone
and an exclusion circle in metres, a return point and two rally points."""

from __future__ import annotations

import copy

import pymap3d

from mavlink.mission.geo import Origin
from service.schemas import paper_example

ORIGIN = paper_example()["origin"]
HOME = Origin(ORIGIN["lat"], ORIGIN["lon"], ORIGIN["alt_m"])


def lat_lon(east: float, north: float) -> list[float]:
    """WGS84 ``[lat, lon]`` of east/north metres of node 1 (pymap3d: not mavlink's own code)."""
    lat, lon, _ = pymap3d.enu2geodetic(east, north, 0.0, HOME.lat, HOME.lon, HOME.alt_m)
    return [float(lat), float(lon)]


#: Around the paper's whole grid (node 1 at 0, 0; node 16 at -30, 30), in WGS84.
AROUND_GRID = [lat_lon(e, n) for e, n in [(10, -10), (-40, -10), (-40, 40), (10, 40)]]
EXCLUDED_CIRCLE_M = {"center": [-20.0, 10.0], "radius_m": 3.0}  # node 7, off the optimum
COST_M = [[-5, 25], [-12, 25], [-12, 28], [-5, 28]]
RETURN_POINT = [47.3977, 8.5456, 30.0]
RALLY = [[47.39785, 8.54545, 40.0], [47.3979, 8.5452, 45.5]]


def zoned_body(**changes: object) -> dict:
    """The paper's request with the zones, return point and rally points (top-level
    ``changes`` in place of any of its fields); a fresh copy each call."""
    return copy.deepcopy(paper_example() | {
        "zones": [
            {"kind": "inclusion", "polygon": AROUND_GRID},
            {"kind": "cost", "polygon_m": COST_M, "factor": {"time": 2}},
            {"kind": "exclusion", "circle_m": EXCLUDED_CIRCLE_M},
        ],
        "fence": {"return_point": RETURN_POINT},
        "rally": RALLY,
    } | changes)


def with_flavour(body: dict, flavour: str) -> dict:
    """``body`` with its mission (and so its fence and rally points) for ``flavour``."""
    return body | {"mission": body["mission"] | {"flavour": flavour}}
