"""Zones on the voxel lattice (planner.space.zones): a wall with a ceiling is climbed over, one
with a floor flown under, the margin widens the band, a cost zone is dearer only in its layers;
every voxel and edge closed as a brute-force test of each against the zone says; and the flown
3-D curve checked against the banded zones.

The plans are the cheapest paths networkx finds on the zoned lattice (an oracle independent of
the planner's solvers)."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.errors import ZoneError
from planner.space.grid import SpaceGrid
from planner.space.moves import DIRECTIONS_3D, leaves_lattice
from planner.space.zones import UNBOUNDED, apply_space_zones, banded_violations
from planner.tiebreak import CurveReport
from planner.zones import Zone

INF = math.inf


def corridor(layers: int = 3, rows: int = 5, moves: str = "6", **kwargs) -> SpaceGrid:
    """One column of ``rows`` voxels northward, ``layers`` high, every edge of ``moves`` costing
    1: 1 m cells and layers, layer l at l metres above home (base_alt_m 0)."""
    return SpaceGrid.random(layers, rows, 1, ("distance",), low=1, high=1, moves=moves,
                            **kwargs)


#: Across the corridor at row 2 (north 1.8 .. 2.2 m; the corridor runs along east 0).
WALL = Zone("zones[0]", "exclusion", shapely.box(-0.5, 1.8, 0.5, 2.2))


def cheapest(grid: SpaceGrid, start: int, goal: int) -> tuple[float, list[tuple[int, int, int]]]:
    """The cheapest path's cost and voxels ``(layer, row, col)``, by networkx."""
    graph = nx.DiGraph()
    for direction, delta in DIRECTIONS_3D.items():
        if direction not in grid.edge_costs:
            continue
        costs = grid.travel_costs(direction)[0]
        for index in zip(*np.nonzero(np.isfinite(costs)), strict=True):
            to = tuple(int(i + d) for i, d in zip(index, delta, strict=True))
            graph.add_edge(tuple(map(int, index)), to, weight=float(costs[index]))
    source, target = grid.node_lrc(start), grid.node_lrc(goal)
    cost, path = nx.single_source_dijkstra(graph, source, target)
    return cost, path


def plan(zone: Zone, band: tuple[float, float], margin_m: float = 0.0,
         layer: int = 0) -> tuple[float, list[tuple[int, int, int]]]:
    """The cheapest path along the corridor (from row 0 to row 4, in ``layer``) past ``zone``."""
    grid = corridor()
    zoned = apply_space_zones(grid, [zone], [band], base_alt_m=0.0, margin_m=margin_m)
    return cheapest(zoned.grid, grid.node_id(layer, 0, 0), grid.node_id(layer, 4, 0))


def layers_at_wall(path: list[tuple[int, int, int]]) -> set[int]:
    return {layer for layer, row, _ in path if row == 2}


def test_a_wall_with_a_ceiling_below_the_top_layer_is_climbed_over() -> None:
    cost, path = plan(WALL, (-INF, 1.5))  # layers 0 and 1 closed at the wall
    assert cost == 8  # 4 north, 2 up, 2 down
    assert layers_at_wall(path) == {2}


def test_the_same_wall_without_bounds_blocks_every_layer() -> None:
    grid = corridor()
    zoned = apply_space_zones(grid, [WALL], [UNBOUNDED], base_alt_m=0.0)
    assert zoned.effect.closed_nodes[:, 2, 0].all()
    with pytest.raises(nx.NetworkXNoPath):
        cheapest(zoned.grid, 1, 5)
    assert zoned.sealing_zone(1, 5, "6") == "zones[0]"


@pytest.mark.parametrize(("band", "moves", "sealed"), [
    ((-INF, 1.5), "6", None), ((-INF, 1.5), "NWU", None), ((-INF, 2.0), "6", "zones[0]"),
    ((-1.0, 5.0), "NWUD", "zones[0]"),
])
def test_the_wall_is_blamed_when_its_band_covers_every_layer(band, moves, sealed) -> None:
    grid = corridor(moves="26")
    zoned = apply_space_zones(grid, [WALL], [band], base_alt_m=0.0)
    assert zoned.sealing_zone(1, grid.node_id(2, 4, 0), moves) == sealed


def test_a_wall_with_a_floor_above_the_lowest_layer_is_flown_under() -> None:
    cost, path = plan(WALL, (0.5, INF))
    assert (cost, path) == (4, [(0, row, 0) for row in range(5)])


def test_the_altitudes_count_from_base_alt() -> None:
    grid = corridor()
    # Layer 0 at 100 m: a ceiling of 101.5 m closes layers 0 and 1, as 1.5 m does at base 0.
    zoned = apply_space_zones(grid, [WALL], [(-INF, 101.5)], base_alt_m=100.0)
    assert zoned.effect.closed_nodes[:, 2, 0].tolist() == [True, True, False]


def test_the_margin_widens_the_band() -> None:
    assert plan(WALL, (-INF, 0.6))[0] == 6  # over at layer 1
    cost, path = plan(WALL, (-INF, 0.6), margin_m=0.5)  # up to 1.1 m: layer 1 closed too
    assert cost == 8
    assert layers_at_wall(path) == {2}
    assert plan(WALL, (1.7, INF), layer=1)[0] == 4  # under it at layer 1
    cost, path = plan(WALL, (1.7, INF), margin_m=0.8, layer=1)  # from 0.9 m: down to layer 0
    assert cost == 6
    assert layers_at_wall(path) == {0}


def test_a_band_between_two_layers_closes_the_edges_that_climb_through_it() -> None:
    grid = corridor(layers=2)
    zoned = apply_space_zones(grid, [WALL], [(0.3, 0.7)], base_alt_m=0.0)
    assert not zoned.effect.closed_nodes.any()
    assert zoned.effect.closed_edges["U"][:, :, 0].tolist() == [[0, 0, 1, 0, 0], [0] * 5]
    assert zoned.effect.closed_edges["D"][:, :, 0].tolist() == [[0] * 5, [0, 0, 1, 0, 0]]
    assert not zoned.effect.closed_edges["N"].any()


def test_a_cost_zone_makes_its_band_dearer_only_in_its_layers() -> None:
    grid = corridor(moves="26")
    slow = Zone("zones[0]", "cost", shapely.box(-0.5, -0.5, 0.5, 4.5), {"distance": 3.0})
    zoned = apply_space_zones(grid, [slow], [(-INF, 0.5)], base_alt_m=0.0)
    factor = {d: np.nan_to_num(zoned.grid.edge_costs[d][0]) for d in ("N", "U", "NU", "ND")}
    assert factor["N"][:, :4, 0].tolist() == [[3] * 4, [1] * 4, [1] * 4]
    # NU from layer 0 climbs through the band; from layer 1 it starts above it.
    assert factor["NU"][:2, :4, 0].tolist() == [[3] * 4, [1] * 4]
    # ND from layer 1 descends into it (its span reaches 0 m); from layer 2 it stays above.
    assert factor["ND"][1:, :4, 0].tolist() == [[3] * 4, [1] * 4]
    # Climbing in place covers no ground: not dearer.
    assert factor["U"][:2, :, 0].tolist() == [[1] * 5, [1] * 5]
    assert not zoned.effect.closed_nodes.any()
    # To layer 1 at the far end: up in place first (1), then north above the band (4), where
    # without the zone the climb is taken on the way (NU then 3 N: 4).
    goal = grid.node_id(1, 4, 0)
    assert cheapest(grid, 1, goal)[0] == 4
    cost, path = cheapest(zoned.grid, 1, goal)
    assert cost == 5
    assert path[:2] == [(0, 0, 0), (1, 0, 0)]


def test_an_inclusion_zone_closes_every_layer_outside_it() -> None:
    grid = corridor()
    keep = Zone("zones[0]", "inclusion", shapely.box(-1, -1, 1, 3.5))
    zoned = apply_space_zones(grid, [keep], [UNBOUNDED], base_alt_m=0.0)
    assert zoned.effect.closed_nodes[:, :, 0].tolist() == [[0, 0, 0, 0, 1]] * 3


def test_the_start_and_goal_are_checked_in_their_layer() -> None:
    grid = corridor()
    zone = Zone("zones[0]", "exclusion", shapely.box(-0.5, -0.5, 0.5, 0.5))  # over node 1
    zoned = apply_space_zones(grid, [zone], [(-INF, 0.5)], base_alt_m=0.0)
    zoned.check_endpoints(grid.node_id(1, 0, 0), 5)  # above the ceiling: open
    with pytest.raises(ZoneError) as caught:
        zoned.check_endpoints(1, 5)
    assert caught.value.field == "zones[0]"
    assert "start, node 1" in caught.value.reason
    assert zoned.closing_zone(grid.node_id(2, 0, 0)) is None


@pytest.mark.parametrize(("zone", "band", "field"), [
    (Zone("zones[0]", "inclusion", shapely.box(-1, -1, 1, 5)), (-INF, 3.0), "zones[0].floor_m"),
    (WALL, (2.0, 2.0), "zones[0].floor_m"),
    (WALL, (3.0, 1.0), "zones[0].floor_m"),
    (Zone("zones[0]", "cost", WALL.shape, {"risk": 2.0}), UNBOUNDED, "zones[0].factor.risk"),
])
def test_bad_bands_name_their_field(zone: Zone, band: tuple[float, float], field: str) -> None:
    with pytest.raises(ZoneError) as caught:
        apply_space_zones(corridor(), [zone], [band], base_alt_m=0.0)
    assert caught.value.field == field


def test_zones_sharing_a_band_are_applied_as_one_group() -> None:
    other = Zone("zones[1]", "exclusion", shapely.box(-0.5, 3.8, 0.5, 4.2))
    zoned = apply_space_zones(corridor(), [WALL, other], [(-INF, 1.5)] * 2, base_alt_m=0.0)
    assert len(zoned.effect.groups) == 1
    assert zoned.effect.closed_nodes[:, :, 0].tolist() == [[0, 0, 1, 0, 1]] * 2 + [[0] * 5]


def test_the_window_bound_holds_the_zones_of_every_band_together() -> None:
    # Each wall is tested over the corridor's 5 nodes (it reaches 2 m, a band and an edge, from
    # rows 1.8 .. 2.2): two walls, one per band, cover 10 in all, as they would sharing a band.
    # (A limit of 20 takes their bands' folding too, see the test below.)
    other = Zone("zones[1]", "exclusion", WALL.shape)
    for bands in ([(-INF, 0.5), (1.5, INF)], [UNBOUNDED] * 2):
        apply_space_zones(corridor(), [WALL, other], bands, base_alt_m=0.0, max_window_nodes=20)
        with pytest.raises(ZoneError, match="cover 10 grid nodes in all") as caught:
            apply_space_zones(corridor(), [WALL, other], bands, base_alt_m=0.0,
                              max_window_nodes=9)
        assert caught.value.field == "zones"


def test_the_bound_holds_the_folding_of_every_band_into_the_lattice() -> None:
    # Tiny zones, each in a band of its own: their windows are a node each, but each band is
    # folded into the whole plane of every layer it meets (and those the edges into it leave):
    # on 6 layers of 5 voxels, bands at 0 m, 2 m and 4 m touch 2, 3 and 3 layers: 40 voxels.
    dot = shapely.box(-0.1, 1.9, 0.1, 2.1)
    zones = [Zone(f"zones[{i}]", "exclusion", dot) for i in range(3)]
    bands = [(-0.5, 0.5), (1.5, 2.5), (3.5, 4.5)]
    lattice = corridor(layers=6)
    apply_space_zones(lattice, zones, bands, base_alt_m=0.0, max_window_nodes=40)
    with pytest.raises(ZoneError, match="3 altitude bands cover 40 voxels in all") as caught:
        apply_space_zones(lattice, zones, bands, base_alt_m=0.0, max_window_nodes=39)
    assert caught.value.field == "zones"


#: Box corners in sixteenths of a metre: every distance to a node or an edge then differs from
#: the margins (0.3 and 0.8 m are no such distance), so no test hangs on a rounding tie.
SIXTEENTHS = st.integers(-56, 8), st.integers(-8, 56)


@settings(max_examples=25, deadline=None)
@given(
    corners=st.tuples(SIXTEENTHS[0], SIXTEENTHS[0], SIXTEENTHS[1], SIXTEENTHS[1]),
    floor=st.sampled_from([-INF, -0.5, 0.3, 1.0, 1.6]),
    height=st.sampled_from([0.2, 0.9, 2.0, INF]),
    margin=st.sampled_from([0.0, 0.3, 0.8]),
)
def test_every_voxel_and_edge_is_closed_as_a_test_of_it_against_the_zone_says(
        corners, floor, height, margin) -> None:
    x0, x1, y0, y1 = (value / 16 for value in corners)
    zone = Zone("zones[0]", "exclusion",
                shapely.box(min(x0, x1), min(y0, y1), max(x0, x1) + 1 / 16, max(y0, y1) + 1 / 16))
    band = (floor, max(floor, 0.0) + height)
    grid = SpaceGrid.random(3, 4, 4, ("distance",), moves="26", layer_height_m=0.7,
                            cell_size_m=1.0)
    zoned = apply_space_zones(grid, [zone], [band], base_alt_m=0.2, margin_m=margin)
    low, high = band[0] - margin, band[1] + margin
    layer, row, col = np.indices(grid.shape)
    z = 0.2 + 0.7 * layer
    x, y = -col.astype(float), row.astype(float)
    near = shapely.dwithin(shapely.points(x, y), zone.shape, margin)
    assert np.array_equal(zoned.effect.closed_nodes, near & (low <= z) & (z <= high))
    for direction, (dl, dr, dc) in DIRECTIONS_3D.items():
        footprint = shapely.linestrings(
            np.stack([np.stack([x, y], -1), np.stack([x - dc, y + dr], -1)], axis=-2))
        z2 = z + 0.7 * dl
        meets = (np.minimum(z, z2) <= high) & (np.maximum(z, z2) >= low)
        expected = shapely.dwithin(footprint, zone.shape, margin) & meets
        expected &= ~leaves_lattice(grid.shape, (dl, dr, dc))
        assert np.array_equal(zoned.effect.closed_edges[direction], expected), direction


def straight(up_m: float) -> CurveReport:
    """A straight curve north along the corridor at ``up_m`` above layer 0."""
    nodes = np.array([[0.0, north, up_m] for north in range(5)])
    return CurveReport(nodes, "bezier", cell_size_m=1.0, profile_samples=50)


def test_the_banded_check_finds_a_curve_that_cuts_through_a_band() -> None:
    found = banded_violations(straight(1.0), [WALL], [(0.5, 1.5)], base_alt_m=0.0,
                              cell_size_m=1.0)
    assert [(v.zone, v.kind, v.clearance_m) for v in found] == [("zones[0]", "exclusion", 0.0)]
    assert found[0].at_m == pytest.approx(1.8, abs=0.13)  # where it enters the wall


def test_the_banded_check_finds_none_for_a_curve_above_or_below_the_band() -> None:
    for up_m in (0.0, 2.0):
        assert banded_violations(straight(up_m), [WALL], [(0.5, 1.5)], base_alt_m=0.0,
                                 cell_size_m=1.0) == ()
    # ... unless the margin reaches it: 2 m is within 0.6 m of the 1.5 m ceiling.
    assert len(banded_violations(straight(2.0), [WALL], [(0.5, 1.5)], base_alt_m=0.0,
                                 cell_size_m=1.0, margin_m=0.6)) == 1
    # Unbanded zones are fly_clear's: not checked here.
    assert banded_violations(straight(1.0), [WALL], [UNBOUNDED], base_alt_m=0.0,
                             cell_size_m=1.0) == ()
