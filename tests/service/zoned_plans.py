"""Requests with zones for the figure, page and browser tests: the paper's 4 x 4 grid with a zone
of every kind in every way of giving one, a margin, rally points and a return point.

Map positions are made here with pymap3d from east/north metres (the service converts with its
own geodesy), so the figures' positions can be checked against numbers from outside curveplan.
"""

from __future__ import annotations

import pymap3d

from service.schemas import paper_example

ORIGIN = paper_example()["origin"]

#: The zones of :func:`zoned_request`, in metres east and north of node 1.
EXCLUSION_CIRCLE = ((-10.0, 20.0), 2.5)  # around node 10
EXCLUSION_SQUARE = [(-22.0, 4.0), (-26.0, 4.0), (-26.0, 8.0), (-22.0, 8.0)]
INCLUSION_RECTANGLE = [(5.0, -5.0), (-35.0, -5.0), (-35.0, 35.0), (5.0, 35.0)]
COST_STRIP = [(-5.0, 5.0), (-25.0, 5.0), (-25.0, 12.0), (-5.0, 12.0)]
COST_CIRCLE = ((-5.0, 25.0), 4.0)
MARGIN_M = 1.0
RALLY_EN = [(-15.0, 32.0, 30.0), (2.0, 2.0, 20.0)]
RETURN_EN = (-30.0, -3.0, 25.0)
MIN_TURN_RADIUS_M = 8.0


def lat_lon(east: float, north: float) -> list[float]:
    lat, lon, _ = pymap3d.enu2geodetic(east, north, 0.0, ORIGIN["lat"], ORIGIN["lon"],
                                       ORIGIN["alt_m"])
    return [float(lat), float(lon)]


def zoned_request(**extra: object) -> dict:
    """Two exclusion zones (a circle in metres, a square in WGS84), an inclusion rectangle in
    metres around the grid, two cost zones (a strip in metres, factor 3 on time; a circle in
    WGS84, factor 1.5 on distance), a margin, two rally points, a return point, a vehicle."""
    (circle_en, circle_r), (cost_en, cost_r) = EXCLUSION_CIRCLE, COST_CIRCLE
    return paper_example() | {
        "zones": [
            {"kind": "exclusion", "circle_m": {"center": list(circle_en), "radius_m": circle_r}},
            {"kind": "exclusion", "polygon": [lat_lon(*corner) for corner in EXCLUSION_SQUARE]},
            {"kind": "inclusion", "polygon_m": [list(corner) for corner in INCLUSION_RECTANGLE]},
            {"kind": "cost", "factor": {"time": 3}, "polygon_m": [list(c) for c in COST_STRIP]},
            {"kind": "cost", "factor": {"distance": 1.5},
             "circle": {"center": lat_lon(*cost_en), "radius_m": cost_r}},
        ],
        "margin_m": MARGIN_M,
        "rally": [[*lat_lon(east, north), alt] for east, north, alt in RALLY_EN],
        "fence": {"return_point": [*lat_lon(*RETURN_EN[:2]), RETURN_EN[2]]},
        "vehicle": {"min_turn_radius_m": MIN_TURN_RADIUS_M},
    } | extra


def fallback_request() -> dict:
    """The paper's grid with a small exclusion zone where its Bézier cuts the corner at node 5
    and no node or edge comes near: the Bézier enters it, the piecewise curve is flown, and its
    rounded corners turn tighter than a vehicle that needs 20 m."""
    return paper_example() | {
        "zones": [{"kind": "exclusion", "circle_m": {"center": [-3.2, 7.5], "radius_m": 0.8}}],
        "vehicle": {"min_turn_radius_m": 20.0},
    }
