"""A grid with zones applied (planner.zoned_grid): the paths it leaves, against every monotone
path of a small grid costed by hand; and which zone is blamed when a plan fails."""

from __future__ import annotations

import itertools
import math

import pytest
import shapely

from planner import Grid, solve
from planner.errors import ZoneError
from planner.zoned_grid import apply_zones
from planner.zones import Zone, circle_zone, polygon_zone

#: The paper's numbering: node 1 at (row 0, col 0), x = -col, y = row (1 m cells).


def node_xy(grid: Grid, node: int) -> tuple[float, float]:
    row, col = divmod(node - 1, grid.cols)
    return -col * grid.cell_size_m, row * grid.cell_size_m


def monotone_paths(grid: Grid) -> list[list[int]]:
    """Every N/W path from node 1 to the last node, as node ids."""
    paths = []
    moves = (grid.rows - 1) * "N" + (grid.cols - 1) * "W"
    for order in sorted(set(itertools.permutations(moves))):
        node, path = 1, [1]
        for move in order:
            node += grid.cols if move == "N" else 1
            path.append(node)
        paths.append(path)
    return paths


def cost(grid: Grid, path: list[int], objective: str) -> float:
    return math.fsum(grid.edge_cost(a, b)[objective] for a, b in itertools.pairwise(path))


def clear_of(grid: Grid, path: list[int], zone: Zone) -> bool:
    line = shapely.LineString([node_xy(grid, node) for node in path])
    return not line.intersects(zone.shape)


def test_a_zone_on_the_cheapest_path_sends_the_plan_along_the_cheapest_path_clear_of_it() -> None:
    grid = Grid.random(4, 4, ("distance",), seed=3)
    best = solve(grid, "distance").path
    # A small circle on the middle node of the cheapest path.
    middle = best.nodes[len(best.nodes) // 2]
    zone = circle_zone("zones[0]", "exclusion", node_xy(grid, middle), 0.3)
    zoned = apply_zones(grid, [zone])
    around = solve(zoned.grid, "distance").path
    expected = min(cost(grid, p, "distance") for p in monotone_paths(grid)
                   if clear_of(grid, p, zone))
    assert middle not in around.nodes
    assert math.fsum(around.costs.values()) == expected  # whole-number weights: exact sums


def test_a_cost_zone_makes_the_paths_through_it_dearer_by_the_length_inside() -> None:
    grid = Grid.random(3, 3, ("distance", "time"), seed=5)
    # Covers the middle row's west half: edges run in it wholly or half.
    zone = polygon_zone("zones[0]", "cost", [(-2.5, 0.5), (-1.0, 0.5), (-1.0, 1.5), (-2.5, 1.5)],
                        {"time": 4.0})
    zoned = apply_zones(grid, [zone])
    for path in monotone_paths(grid):
        expected = math.fsum(
            grid.edge_cost(a, b)["time"] * (1 + 3 * shapely.LineString(
                [node_xy(grid, a), node_xy(grid, b)]).intersection(zone.shape).length)
            for a, b in itertools.pairwise(path))
        assert cost(zoned.grid, path, "time") == pytest.approx(expected, rel=1e-12)
        assert cost(zoned.grid, path, "distance") == cost(grid, path, "distance")


def test_a_zone_across_the_grid_is_named_as_the_one_that_closes_every_path() -> None:
    grid = Grid.random(4, 4, ("distance",), seed=1)
    wall = Zone("zones[1]", "exclusion", shapely.box(-3.5, 1.2, 0.5, 1.8))
    corner = circle_zone("zones[0]", "exclusion", node_xy(grid, 4), 0.2)
    zoned = apply_zones(grid, [corner, wall])
    assert zoned.sealing_zone(1, 16, "NW") == "zones[1]"
    with pytest.raises(Exception, match="unreachable"):
        solve(zoned.grid, "distance")


def test_two_zones_that_only_together_close_every_path_are_not_blamed_alone() -> None:
    grid = Grid.random(3, 3, ("distance",), seed=1)
    # Node 2 (x = -1, y = 0) and node 4 (x = 0, y = 1): the only ways out of node 1.
    zones = [circle_zone("zones[0]", "exclusion", node_xy(grid, 2), 0.2),
             circle_zone("zones[1]", "exclusion", node_xy(grid, 4), 0.2)]
    zoned = apply_zones(grid, zones)
    assert zoned.sealing_zone(1, 9, "NW") is None
    assert apply_zones(grid, zones[:1]).sealing_zone(1, 9, "NW") is None  # a way is left


def test_a_start_or_goal_inside_a_zone_is_refused_naming_the_zone() -> None:
    grid = Grid.random(3, 3, ("distance",), seed=1)
    zone = circle_zone("zones[2]", "exclusion", node_xy(grid, 9), 0.5)
    zoned = apply_zones(grid, [zone], margin_m=0.1)
    with pytest.raises(ZoneError, match="closes the goal, node 9") as raised:
        zoned.check_endpoints(1, 9)
    assert raised.value.field == "zones[2]"
    zoned.check_endpoints(1, 5)


def test_a_factor_for_an_objective_the_grid_lacks_is_refused() -> None:
    grid = Grid.random(2, 2, ("distance",), seed=1)
    zone = polygon_zone("zones[0]", "cost", [(0, 0), (-1, 0), (-1, 1)], {"risk": 2.0})
    with pytest.raises(ZoneError) as raised:
        apply_zones(grid, [zone])
    assert raised.value.field == "zones[0].factor.risk"
