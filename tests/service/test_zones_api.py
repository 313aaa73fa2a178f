"""Zones in the plan request: planned around, flown clear of, refused with the zone named.

The oracle for "planned around" is the planner's own blocked nodes, a separate code path: a
small zone around a node must plan exactly as blocking that node does.
"""

from __future__ import annotations

import copy

import numpy as np
import pymap3d
import pytest

from service.schemas import paper_example

CELL = 10.0  # the paper request's cell size
ORIGIN = paper_example()["origin"]


def node_en(node: int, cols: int = 4) -> tuple[float, float]:
    row, col = divmod(node - 1, cols)
    return -col * CELL, row * CELL


def lat_lon(east: float, north: float) -> list[float]:
    lat, lon, _ = pymap3d.enu2geodetic(east, north, 0.0, ORIGIN["lat"], ORIGIN["lon"],
                                       ORIGIN["alt_m"])
    return [float(lat), float(lon)]


def square_around(node: int, half: float) -> list[tuple[float, float]]:
    east, north = node_en(node)
    return [(east - half, north - half), (east + half, north - half),
            (east + half, north + half), (east - half, north + half)]


def with_zones(*zones: dict) -> dict:
    return paper_example() | {"zones": list(zones)}


def plan(client, request: dict) -> dict:
    response = client.post("/plan", json=request)
    assert response.status_code == 201, response.text
    return response.json()


@pytest.mark.parametrize("shape", ["circle_m", "polygon_m", "polygon", "circle"])
def test_a_zone_around_a_node_plans_as_blocking_that_node(client, shape: str) -> None:
    chosen = plan(client, paper_example())["path"]["nodes"]
    node = chosen[2]  # on the chosen path, neither end
    east, north = node_en(node)
    zone = {
        "circle_m": {"center": [east, north], "radius_m": 2.0},
        "polygon_m": square_around(node, 2.0),
        "polygon": [lat_lon(*corner) for corner in square_around(node, 2.0)],
        "circle": {"center": lat_lon(east, north), "radius_m": 2.0},
    }[shape]
    zoned = plan(client, with_zones({"kind": "exclusion", shape: zone}))
    blocked = plan(client, paper_example() | {"blocked": [node]})
    assert zoned["path"] == blocked["path"]
    assert node not in zoned["path"]["nodes"]
    assert zoned["zones"]["closed_nodes"] == 1
    assert zoned["zones"]["violations"] == []
    assert zoned["zones"]["clearance_m"] > 0


def test_a_geojson_feature_collection_plans_as_the_same_zones_listed(client) -> None:
    node = plan(client, paper_example())["path"]["nodes"][2]
    ring = [lat_lon(*corner)[::-1] for corner in square_around(node, 2.0)]
    collection = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"kind": "exclusion"},
         "geometry": {"type": "Polygon", "coordinates": [[*ring, ring[0]]]}},
    ]}
    listed = {"kind": "exclusion", "polygon": [[lat, lon] for lon, lat in ring]}
    from_geojson = plan(client, paper_example() | {"zones": collection})
    from_list = plan(client, with_zones(listed))
    assert from_geojson["path"] == from_list["path"]
    assert from_geojson["zones"] == from_list["zones"]


def l_shaped_request() -> dict:
    """A 4 x 4 grid whose one cheap path runs north three cells, then west three."""
    north = np.full((4, 4), 100.0)
    west = np.full((4, 4), 100.0)
    north[:3, 0] = 1.0
    west[3, :3] = 1.0
    return paper_example() | {
        "weights": {"arrays": {"distance": {"N": north.tolist(), "W": west.tolist()}}},
        "method": "dp",
        "objective": "distance",
    }


def test_the_bezier_curve_cutting_into_a_zone_is_flown_as_the_piecewise_curve(client) -> None:
    inner_corner = [(-12.0, 18.0), (-3.0, 18.0), (-3.0, 27.0), (-12.0, 27.0)]
    request = l_shaped_request() | {"zones": [{"kind": "exclusion", "polygon_m": inner_corner}]}
    document = plan(client, request)
    assert document["path"]["nodes"] == [1, 5, 9, 13, 14, 15, 16]
    assert document["curve"]["kind"] == "piecewise"
    assert document["zones"]["fallback"] == "piecewise"
    assert [a["kind"] for a in document["zones"]["attempts"]] == ["bezier", "piecewise"]
    assert document["zones"]["attempts"][0]["violated"] == ["zones[0]"]
    # Every waypoint keeps out of the zone too.
    for waypoint in document["waypoints"]:
        assert not (-12 <= waypoint["east_m"] <= -3 and 18 <= waypoint["north_m"] <= 27)


def test_the_vehicles_turn_limit_is_checked_on_the_flown_curve(client) -> None:
    loose = plan(client, l_shaped_request() | {"vehicle": {"min_turn_radius_m": 1.0}})
    assert loose["vehicle"]["ok"] is True
    banked = plan(client, l_shaped_request() | {"vehicle": {"speed_mps": 20, "max_bank_deg": 30}})
    assert banked["vehicle"]["min_turn_radius_m"] == pytest.approx(400 / (9.80665 * np.tan(
        np.radians(30))))
    assert banked["vehicle"]["ok"] is False
    assert banked["vehicle"]["tighter"]


BAD_ZONES = {
    "two vertices": ([{"kind": "exclusion", "polygon_m": [(0, 0), (-5, 0)]}], "zones[0].polygon_m"),
    "crosses itself": ([{"kind": "exclusion", "polygon_m": [(0, 5), (-20, 25), (-20, 5),
                                                            (0, 25)]}], "zones[0]"),
    "zero radius": ([{"kind": "exclusion", "circle_m": {"center": (0, 0), "radius_m": 0}}],
                    "zones[0].circle_m.radius_m"),
    "two shapes": ([{"kind": "exclusion", "circle_m": {"center": (0, 0), "radius_m": 1},
                     "polygon_m": [(0, 0), (-5, 0), (0, 5)]}], "zones[0]"),
    "factor not cost": ([{"kind": "exclusion", "polygon_m": [(-5, 5), (-6, 5), (-6, 6)],
                          "factor": {"time": 2}}], "zones[0].factor"),
    "unknown objective": ([{"kind": "cost", "polygon_m": [(-5, 5), (-6, 5), (-6, 6)],
                            "factor": {"risk": 2}}], "zones[0].factor.risk"),
    "start inside": ([{"kind": "exclusion", "circle_m": {"center": (0, 0), "radius_m": 1}}],
                     "zones[0]"),
    "goal outside the inclusion zone": (
        [{"kind": "inclusion", "polygon_m": [(1, -1), (1, 25), (-25, 25), (-25, -1)]}],
        "zones[0]"),
    "closes every path": (
        # Node 4 closed by the first, every northward edge out of row 1 by the second alone.
        [{"kind": "exclusion", "circle_m": {"center": (-30, 0), "radius_m": 0.5}},
         {"kind": "exclusion", "polygon_m": [(1, 12), (-31, 12), (-31, 18), (1, 18)]}],
        "zones[1]"),
}


@pytest.mark.parametrize("case", BAD_ZONES, ids=list(BAD_ZONES))
def test_a_bad_zone_is_refused_naming_it(client, assert_problem, case: str) -> None:
    zones, field = BAD_ZONES[case]
    response = client.post("/plan", json=copy.deepcopy(paper_example()) | {"zones": zones})
    assert_problem(response, 422, field)


def test_a_zone_on_the_map_needs_the_origin(client, assert_problem) -> None:
    request = paper_example() | {"origin": None, "zones": [
        {"kind": "exclusion", "circle": {"center": lat_lon(-10, 10), "radius_m": 1}}]}
    problem = assert_problem(client.post("/plan", json=request), 422, "zones[0]")
    assert "origin" in problem["detail"]


def test_a_zone_with_holes_is_refused(client, assert_problem) -> None:
    ring = [[8.5, 47.3], [8.6, 47.3], [8.6, 47.4], [8.5, 47.3]]
    collection = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"kind": "exclusion"},
         "geometry": {"type": "Polygon", "coordinates": [ring, ring]}}]}
    problem = assert_problem(client.post("/plan", json=paper_example() | {"zones": collection}),
                             422, "zones")
    assert "holes" in problem["detail"]


def test_zones_covering_the_grid_too_many_times_over_are_refused(make_client, assert_problem
                                                                 ) -> None:
    # At most 10 x 16 nodes of zone windows on a 16-node limit; eleven grid-wide zones hold more.
    client = make_client(max_grid_nodes=16)
    everywhere = {"kind": "cost", "factor": {"time": 2},
                  "polygon_m": [(5, -5), (-35, -5), (-35, 35), (5, 35)]}
    assert client.post("/plan", json=with_zones(*[everywhere] * 10)).status_code == 201
    problem = assert_problem(client.post("/plan", json=with_zones(*[everywhere] * 11)), 422,
                             "zones")
    assert "more than the limit of 160" in problem["detail"]
