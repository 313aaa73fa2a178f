"""Zones on the grid (planner.zones) against a brute force: every node and every edge of the
grid measured by shapely alone, one geometry at a time, with no window, band or bound."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.grid import DIRECTIONS
from planner.zones import MAX_CIRCLE_SIDES, Zone, ZoneError, circle_zone, polygon_zone, zone_effect


def brute_force(rows: int, cols: int, cell: float, zones: list[Zone], margin_m: float
                ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Closed nodes and edges by the rules of planner.zones, one shapely call per geometry. An
    edge and its reverse are one segment, drawn from its lower node id to its higher (GEOS may
    round a distance of 1e-16 differently for the two orientations)."""
    exclusions = [zone.shape for zone in zones if zone.kind == "exclusion"]
    inclusions = [zone.shape for zone in zones if zone.kind == "inclusion"]
    union = shapely.union_all(inclusions) if inclusions else None

    def closed(geometry: shapely.Geometry) -> bool:
        if any(geometry.distance(shape) <= margin_m for shape in exclusions):
            return True
        return union is not None and (
            not geometry.within(union) or geometry.distance(union.boundary) <= margin_m)

    def at(r: int, c: int) -> tuple[float, float]:
        return -c * cell, r * cell

    nodes = np.array([[closed(shapely.Point(at(r, c))) for c in range(cols)]
                      for r in range(rows)])
    edges = {}
    for direction, (dr, dc) in DIRECTIONS.items():
        edges[direction] = np.array([
            [0 <= r + dr < rows and 0 <= c + dc < cols
             and closed(shapely.LineString(sorted([at(r, c), at(r + dr, c + dc)],
                                                  key=lambda xy: (xy[1], -xy[0]))))
             for c in range(cols)] for r in range(rows)])
    return nodes, edges


def on_grid(rows: int, cols: int, direction: str) -> np.ndarray:
    dr, dc = DIRECTIONS[direction]
    r, c = np.arange(rows)[:, None] + dr, np.arange(cols)[None, :] + dc
    return (r >= 0) & (r < rows) & (c >= 0) & (c < cols)


@st.composite
def zoned_grids(draw: st.DrawFn) -> tuple[int, int, float, list[Zone], float]:
    rows, cols = draw(st.integers(2, 12)), draw(st.integers(2, 12))
    cell = draw(st.sampled_from([1.0, 2.5, 10.0]))
    zones = []
    for k in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["exclusion", "inclusion"]))
        cx = -draw(st.floats(0, cols * cell))
        cy = draw(st.floats(0, rows * cell))
        radius = draw(st.floats(0.3, 4.0)) * cell
        if draw(st.booleans()):
            zones.append(circle_zone(f"zones[{k}]", kind, (cx, cy), radius))
            continue
        n = draw(st.integers(3, 8))
        angles = np.sort(draw(st.lists(st.floats(0, 2 * math.pi), min_size=n, max_size=n,
                                       unique=True)))
        shape = shapely.Polygon(np.column_stack((cx + radius * np.cos(angles),
                                                 cy + radius * np.sin(angles))))
        if shape.is_valid and shape.area > 0:
            zones.append(Zone(f"zones[{k}]", kind, shape))
    margin = draw(st.sampled_from([0.0, 0.3 * cell, 1.7 * cell]))
    return rows, cols, cell, zones, margin


@settings(max_examples=150, deadline=None)
@given(zoned_grids())
def test_closed_nodes_and_edges_agree_with_a_brute_force(case) -> None:
    rows, cols, cell, zones, margin = case
    effect = zone_effect(rows, cols, cell, DIRECTIONS, zones, margin)
    nodes, edges = brute_force(rows, cols, cell, zones, margin)
    assert np.array_equal(effect.closed_nodes, nodes)
    for direction in DIRECTIONS:
        inside = on_grid(rows, cols, direction)
        assert np.array_equal(effect.closed_edges[direction][inside], edges[direction][inside])


def square(x0: float, y0: float, x1: float, y1: float) -> list[tuple[float, float]]:
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def test_a_zone_touching_a_node_closes_it_and_every_edge_that_meets_it() -> None:
    # A 1 m square whose corner is node (1, 1) at x = -1, y = 1.
    zone = polygon_zone("zones[0]", "exclusion", square(-2.0, 1.0, -1.0, 2.0))
    effect = zone_effect(3, 3, 1.0, {"N": (1, 0), "W": (0, 1)}, [zone])
    assert effect.closed_nodes.tolist() == [[False, False, False], [False, True, True],
                                            [False, True, True]]
    assert effect.closed_edges["N"][0, 1]
    assert not effect.closed_edges["N"][0, 0]


def test_a_margin_closes_what_comes_within_it_and_no_more() -> None:
    zone = polygon_zone("zones[0]", "exclusion", square(-10.25, 4.75, -9.75, 5.25))
    directions = {"N": (1, 0)}
    near = zone_effect(11, 11, 1.0, directions, [zone], margin_m=0.75)
    # Node (5, 10) is inside the square, (5, 9) exactly 0.75 m from it, (5, 8) 1.75 m.
    assert near.closed_nodes[5].tolist() == [False] * 9 + [True, True]
    far = zone_effect(11, 11, 1.0, directions, [zone], margin_m=0.74)
    assert far.closed_nodes[5].tolist() == [False] * 10 + [True]


def test_inclusion_zones_close_everything_outside_their_union_and_on_its_boundary() -> None:
    left = polygon_zone("zones[0]", "inclusion", square(-2.5, -0.5, 0.5, 2.5))
    right = polygon_zone("zones[1]", "inclusion", square(-5.5, -0.5, -2.5, 2.5))
    effect = zone_effect(4, 6, 1.0, {"W": (0, 1)}, [left, right])
    # The two touch along x = -2.5: crossing from one into the other is inside their union.
    assert not effect.closed_edges["W"][0, 2]
    assert effect.closed_nodes[3].all()
    assert not effect.closed_nodes[:3].any()
    assert set(effect.closures) == {"inclusion"}


def test_a_cost_zone_covers_each_edge_by_the_fraction_inside_it() -> None:
    zone = polygon_zone("zones[0]", "cost", square(-0.25, -1.0, 1.0, 1.0), {"time": 3.0})
    effect = zone_effect(1, 3, 1.0, {"W": (0, 1)}, [zone])
    # The edge from x = 0 to x = -1 runs a quarter of its length in the zone: 1 + 2 * 0.25.
    assert effect.cost_factors["W"]["time"][0].tolist() == pytest.approx([1.5, 1.0, 1.0])
    assert not effect.closed_edges["W"].any()


@pytest.mark.parametrize(("vertices", "reason"), [
    ([(0, 0), (1, 0)], "at least 3 distinct vertices"),
    ([(0, 0), (1, 0), (0, 0), (1, 0)], "at least 3 distinct vertices"),
    ([(0, 0), (2, 2), (2, 0), (0, 2)], "Self-intersection"),
    ([(0, 0), (1, 0), (float("nan"), 1)], "finite numbers"),
])
def test_a_bad_polygon_is_refused_naming_the_zone_and_why(vertices, reason) -> None:
    with pytest.raises(ZoneError, match=reason) as raised:
        polygon_zone("zones[3]", "exclusion", vertices)
    assert raised.value.field == "zones[3]"


@pytest.mark.parametrize("radius", [0.0, -1.0, float("inf"), float("nan")])
def test_a_circle_needs_a_positive_finite_radius(radius: float) -> None:
    with pytest.raises(ZoneError) as raised:
        circle_zone("zones[1]", "exclusion", (0.0, 0.0), radius)
    assert raised.value.field == "zones[1].radius_m"


def test_a_circle_is_drawn_on_the_safe_side_within_a_centimetre() -> None:
    def reach(shape: shapely.Polygon) -> tuple[float, float]:
        """Nearest and farthest distance of the outline from the centre (3, 4)."""
        ring = shapely.get_coordinates(shape.exterior) - (3.0, 4.0)
        midpoints = (ring[:-1] + ring[1:]) / 2
        return float(np.hypot(*midpoints.T).min()), float(np.hypot(*ring.T).max())

    outer = reach(circle_zone("zones[0]", "exclusion", (3.0, 4.0), 500.0).shape)
    inner = reach(circle_zone("zones[1]", "inclusion", (3.0, 4.0), 500.0).shape)
    # Around the circle for an exclusion zone (its edges touch it), inside it for an inclusion.
    assert outer[0] >= 500.0 - 1e-9
    assert outer[1] <= 500.0 + 0.01
    assert inner[0] >= 500.0 - 0.01
    assert inner[1] <= 500.0 + 1e-9


def test_factors_belong_to_cost_zones_and_are_finite_and_not_negative() -> None:
    with pytest.raises(ZoneError, match="only a cost zone"):
        polygon_zone("zones[0]", "exclusion", square(0, 0, 1, 1), {"time": 2.0})
    with pytest.raises(ZoneError) as raised:
        polygon_zone("zones[0]", "cost", square(0, 0, 1, 1), {"time": -2.0})
    assert raised.value.field == "zones[0].factor.time"
    with pytest.raises(ZoneError, match="kind"):
        polygon_zone("zones[0]", "forbidden", square(0, 0, 1, 1))


def test_zones_covering_more_nodes_than_the_limit_are_refused_before_any_is_tested() -> None:
    # Each square covers the whole 10 x 10 grid: its window is the 100 nodes.
    big = [polygon_zone(f"zones[{k}]", "cost", square(1.0, -1.0, -10.0, 10.0), {"time": 2.0})
           for k in range(3)]
    zone_effect(10, 10, 1.0, {"N": (1, 0)}, big, max_window_nodes=300)
    with pytest.raises(ZoneError, match="cover 300 grid nodes in all") as raised:
        zone_effect(10, 10, 1.0, {"N": (1, 0)}, big, max_window_nodes=299)
    assert raised.value.field == "zones"


def test_a_huge_circle_has_a_bounded_number_of_sides_and_stays_on_the_safe_side() -> None:
    outer = circle_zone("zones[0]", "exclusion", (0.0, 0.0), 1e6).shape
    inner = circle_zone("zones[1]", "inclusion", (0.0, 0.0), 1e6).shape
    assert len(outer.exterior.coords) - 1 == MAX_CIRCLE_SIDES
    ring = shapely.get_coordinates(outer.exterior)
    midpoints = (ring[:-1] + ring[1:]) / 2
    assert np.hypot(*midpoints.T).min() >= 1e6 * (1 - 1e-12)  # around the circle
    assert np.hypot(*shapely.get_coordinates(inner.exterior).T).max() <= 1e6 * (1 + 1e-12)
    assert np.hypot(*midpoints.T).max() - 1e6 <= 1e6 / 50_000
