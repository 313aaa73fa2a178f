"""The voxel lattice: numbering, positions, the weight forms, validation, terrain, the plane."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.errors import GridError, PlannerError
from planner.grid import Grid
from planner.moves import DIRECTION_ORDER
from planner.space.grid import SpaceGrid, terrain_blocked
from planner.space.moves import DIRECTION_ORDER_3D

NAN = float("nan")


def costs_2x2x2(value_of) -> list[list[list]]:
    """A (2, 2, 2) nested list of ``value_of(l, r, c)``."""
    return [[[value_of(layer, row, col) for col in range(2)] for row in range(2)]
            for layer in range(2)]


# ----------------------------------------------------------------- numbering and positions

def test_ids_go_on_layer_by_layer_as_the_plane_numbers_each_layer() -> None:
    grid = SpaceGrid.random(2, 3, 4)
    assert grid.shape == (2, 3, 4)
    assert grid.n_nodes == 24
    assert grid.node_id(0, 0, 0) == 1
    assert grid.node_id(0, 2, 3) == 12  # the plane's last node
    assert grid.node_id(1, 0, 0) == 13  # the next layer starts where the plane stopped
    assert grid.node_id(1, 1, 2) == 12 + 4 + 2 + 1
    assert [grid.node_lrc(node) for node in (1, 12, 13, 19, 24)] == [
        (0, 0, 0), (0, 2, 3), (1, 0, 0), (1, 1, 2), (1, 2, 3)]
    assert all(grid.node_id(*grid.node_lrc(node)) == node for node in range(1, 25))


def test_positions_are_east_north_up_in_metres() -> None:
    grid = SpaceGrid.random(3, 2, 2, cell_size_m=10.0, layer_height_m=4.0)
    # node 1 (0,0,0); node 2 one col west; node 3 one row north; node 12 (2, 1, 1).
    assert grid.positions([1, 2, 3, 12]).tolist() == [
        [0.0, 0.0, 0.0], [-10.0, 0.0, 0.0], [0.0, 10.0, 0.0], [-10.0, 10.0, 8.0]]
    assert grid.positions([]).shape == (0, 3)
    with pytest.raises(GridError, match=r"^nodes: node 13 is not on the 3 x 2 x 2 lattice"):
        grid.positions([1, 13])


def test_off_lattice_node_numbers_are_refused() -> None:
    grid = SpaceGrid.random(2, 2, 2)
    with pytest.raises(GridError, match=r"^node: node 9 is not on the 2 x 2 x 2 lattice "
                                        r"\(ids 1\.\.8\)$"):
        grid.node_lrc(9)
    with pytest.raises(GridError, match=r"^node: \(layer 2, row 0, col 0\) is not on the "
                                        r"2 x 2 x 2 lattice$"):
        grid.node_id(2, 0, 0)


# ----------------------------------------------------------------- the weight forms

def test_edges_on_a_2x2x2_lattice_land_where_they_leave() -> None:
    # 1 -> 5 is up from (0,0,0); 1 -> 8 climbs the NW diagonal; 8 -> 7 goes east on layer 1.
    edges = [(1, 5, {"time": 2}), (1, 8, {"time": 3.5}), (8, 7, {"time": 0})]
    grid = SpaceGrid.from_edges(2, 2, 2, edges)
    assert grid.objectives == ("time",)
    assert tuple(grid.edge_costs) == ("E", "U", "NWU")  # canonical order
    assert grid.edge_cost(1, 5) == {"time": 2.0}
    assert grid.edge_cost(1, 8) == {"time": 3.5}
    assert grid.edge_cost(8, 7) == {"time": 0.0}
    up = grid.edge_costs["U"][0]
    assert up[0, 0, 0] == 2.0
    assert np.isnan(up).sum() == 7  # only the edge given exists
    with pytest.raises(GridError, match=r"^edge: there is no edge 5 -> 1 on this lattice$"):
        grid.edge_cost(5, 1)


def test_arrays_on_a_2x2x2_lattice_ignore_entries_that_leave_it() -> None:
    # Entry [l][r][c] = 100 l + 10 r + c; the top layer's U entries leave the lattice and are
    # garbage (NaN, None, negative): ignored.
    up = costs_2x2x2(lambda layer, row, col: 100 * layer + 10 * row + col)
    up[1] = [[NAN, None], [-1, "x"]]
    north = costs_2x2x2(lambda layer, row, col: 1 + layer + col if row == 0 else NAN)
    grid = SpaceGrid.from_arrays(2, 2, 2, {"time": {"U": up, "N": north}})
    assert grid.edge_cost(1, 5) == {"time": 0.0}
    assert grid.edge_cost(4, 8) == {"time": 11.0}  # (0, 1, 1) up
    assert grid.edge_cost(6, 8) == {"time": 3.0}  # (1, 0, 1) north: 1 + 1 + 1
    assert np.isnan(grid.edge_costs["U"][0, 1]).all()
    assert np.isnan(grid.edge_costs["N"][0, :, 1]).all()  # NaN on the lattice: no edge


def test_a_nan_entry_on_the_lattice_is_an_error_only_where_the_edge_stays_on_it() -> None:
    up = costs_2x2x2(lambda layer, row, col: 1.0)
    up[0][1][0] = NAN
    with pytest.raises(GridError, match=r"^weights\.arrays\.time\.U\[0\]\[1\]\[0\]: must be "
                                        r"finite and >= 0, got nan$"):
        SpaceGrid.from_arrays(2, 2, 2, {"time": {"U": up}})


def test_random_is_reproducible_and_covers_the_move_set() -> None:
    first = SpaceGrid.random(3, 4, 5, seed=7, moves="NWUD")
    again = SpaceGrid.random(3, 4, 5, seed=7, moves="NWUD")
    other = SpaceGrid.random(3, 4, 5, seed=8, moves="NWUD")
    assert tuple(first.edge_costs) == ("N", "W", "U", "D")
    for direction in first.edge_costs:
        np.testing.assert_array_equal(first.edge_costs[direction], again.edge_costs[direction])
        # Absent exactly where the edge leaves: N off the last row (3 layers x 5 cols), W off
        # the last col (3 x 4), U off the top layer and D off the bottom one (4 x 5 each).
        absent = int(np.isnan(first.edge_costs[direction][0]).sum())
        assert absent == {"N": 15, "W": 12, "U": 20, "D": 20}[direction]
        values = first.edge_costs[direction][~np.isnan(first.edge_costs[direction])]
        assert set(values.tolist()) <= set(range(1, 10))
    assert any((first.edge_costs[d] != other.edge_costs[d]).any() for d in first.edge_costs)


# ----------------------------------------------------------------- what solvers read

def test_travel_and_scalar_costs_close_blocked_voxels_and_read_a_window() -> None:
    grid = SpaceGrid.random(2, 2, 2, objectives=("distance", "time"), blocked=[8], seed=2)
    costs = grid.edge_costs["U"]
    travel = grid.travel_costs("U")
    assert travel.shape == (2, 2, 2, 2)
    assert np.isinf(travel[:, 1]).all()  # the top layer's U edges leave the lattice
    assert np.isinf(travel[:, 0, 1, 1]).all()  # (0,1,1) -> node 8, blocked
    np.testing.assert_array_equal(travel[:, 0, 0], costs[:, 0, 0])
    combined = grid.scalar_costs("U", np.array([1.0, 1.0]))
    np.testing.assert_array_equal(combined[0, 0], costs[0, 0, 0] + costs[1, 0, 0])
    window = (slice(0, 1), slice(0, 2), slice(1, 2))
    np.testing.assert_array_equal(grid.scalar_costs("U", np.array([0.0, 1.0]), window),
                                  [[[costs[1, 0, 0, 1]], [np.inf]]])
    assert grid.travel_costs("SED", window).shape == (2, 1, 2, 1)  # absent: all inf
    assert np.isinf(grid.scalar_costs("SED", np.array([1.0, 0.0]))).all()
    flat = grid._flat_costs
    assert len(flat) == len(DIRECTION_ORDER_3D)
    assert flat[DIRECTION_ORDER_3D.index("D")] is None
    u = grid.node_id(0, 1, 0) - 1
    assert flat[DIRECTION_ORDER_3D.index("U")][1 * grid.n_nodes + u] == costs[1, 0, 1, 0]


def test_with_blocked_adds_to_the_blocked_voxels() -> None:
    grid = SpaceGrid.random(2, 2, 2, blocked=[1])
    mask = np.zeros((2, 2, 2), dtype=bool)
    mask[1, 1, 1] = True
    more = grid.with_blocked(mask)
    assert [node for node in range(1, 9) if more.is_blocked(node)] == [1, 8]
    assert not grid.is_blocked(8)  # the original is unchanged
    with pytest.raises(GridError, match=r"^blocked: a mask must be bool \(2, 2, 2\)"):
        grid.with_blocked(np.zeros((2, 2)))


# ----------------------------------------------------------------- bad input

@pytest.mark.parametrize(("call", "field", "reason"), [
    (lambda: SpaceGrid.random(0, 2, 2), "grid.layers", "must be an integer >= 1, got 0"),
    (lambda: SpaceGrid.random(1.5, 2, 2), "grid.layers", "must be an integer >= 1, got 1.5"),
    (lambda: SpaceGrid.random(True, 2, 2), "grid.layers", "must be an integer >= 1, got True"),
    (lambda: SpaceGrid.random(2, 2, 2, layer_height_m=0), "grid.layer_height_m",
     "must be a positive finite number, got 0.0"),
    (lambda: SpaceGrid.random(2, 2, 2, layer_height_m=float("inf")), "grid.layer_height_m",
     "must be a positive finite number, got inf"),
    (lambda: SpaceGrid.random(2, 2, 2, layer_height_m=20_000), "grid.layer_height_m",
     "must lie in [0.01, 10000.0] m, got 20000.0"),
    (lambda: SpaceGrid.random(2, 2, 2, blocked=[9]), "blocked[0]",
     "node 9 is not on the 2 x 2 x 2 lattice (ids 1..8)"),
    (lambda: SpaceGrid.random(2, 2, 2, blocked=[1, 0]), "blocked[1]",
     "node 0 is not on the 2 x 2 x 2 lattice (ids 1..8)"),
    (lambda: SpaceGrid.from_edges(2, 3, 3, [(1, 14, {"t": 1}), (1, 3, {"t": 1})]),
     "weights.edges[1].to", "node 3 is not a neighbour of node 1 (an edge joins a node to one "
     "of its 26 neighbours)"),
    (lambda: SpaceGrid.from_edges(2, 2, 2, [(1, 9, {"t": 1})]), "weights.edges[0].to",
     "node 9 is not on the 2 x 2 x 2 lattice (ids 1..8)"),
    (lambda: SpaceGrid.from_edges(2, 2, 2, [(1, 5, {"t": 1}), (1, 5, {"t": 2})]),
     "weights.edges[1]", "duplicates weights.edges[0] (edge 1 -> 5)"),
    (lambda: SpaceGrid.from_arrays(2, 2, 2, {"t": {"U": [[1, 1], [1, 1]]}}),
     "weights.arrays.t.U", "shape (2, 2) does not match the lattice's (layers, rows, cols) = "
     "(2, 2, 2)"),
    (lambda: SpaceGrid.from_arrays(2, 2, 2, {"t": {"UP": costs_2x2x2(lambda *_: 1)}}),
     "weights.arrays.t.UP", "unknown direction; expected one of " + ", ".join(DIRECTION_ORDER_3D)),
    (lambda: SpaceGrid.from_arrays(2, 2, 2, {"t": {"D": costs_2x2x2(
        lambda layer, row, col: -2 if (layer, row, col) == (1, 0, 1) else 1)}}),
     "weights.arrays.t.D[1][0][1]", "must be finite and >= 0, got -2"),
    (lambda: SpaceGrid.random(2, 2, 2, moves="NW"), "moves", "unknown move set 'NW' for a "
     "lattice with layers; expected one of 'NWU', 'NWUD', '6', '26'"),
])
def test_bad_input_names_its_field(call, field: str, reason: str) -> None:
    with pytest.raises(PlannerError) as caught:
        call()
    assert (caught.value.field, caught.value.reason) == (field, reason)


def test_an_edge_may_cross_one_layer_only() -> None:
    # On a 3 x 2 x 2 lattice node 9 is node 1 two layers up: no neighbour; node 5 is one up.
    assert SpaceGrid.from_edges(3, 2, 2, [(1, 5, {"t": 1})]).edge_cost(1, 5) == {"t": 1.0}
    with pytest.raises(GridError) as caught:
        SpaceGrid.from_edges(3, 2, 2, [(1, 9, {"t": 1})])
    assert caught.value.field == "weights.edges[0].to"
    assert caught.value.reason.startswith("node 9 is not a neighbour of node 1")


# ----------------------------------------------------------------- terrain

def test_a_voxel_exactly_at_terrain_plus_clearance_is_free_and_below_it_blocked() -> None:
    # Layers at base 2 m + l * 2.5 m = 2, 4.5, 7, 9.5; ground + clearance 3 m: 4.5 (col 0),
    # 7.25 (col 1); exact in binary, so "exactly at" is exact.
    blocked = terrain_blocked([[1.5, 4.25]], layers=4, layer_height_m=2.5, base_alt_m=2.0,
                              clearance_m=3.0, shape=(1, 2))
    assert blocked.shape == (4, 1, 2)
    assert blocked[:, 0, 0].tolist() == [True, False, False, False]  # 4.5 is at 4.5: free
    assert blocked[:, 0, 1].tolist() == [True, True, True, False]  # 7 < 7.25: blocked


def test_terrain_blocking_applies_to_a_lattice() -> None:
    # Layers at 0 m and 1 m; ground + clearance 0.5 m (col 0) and 1.5 m (col 1): of the top
    # layer (nodes 3, 4) only col 0 is flown.
    grid = SpaceGrid.random(2, 1, 2)
    flown = grid.with_blocked(terrain_blocked([[0, 1]], 2, 1.0, clearance_m=0.5))
    assert [node for node in range(1, 5) if flown.is_blocked(node)] == [1, 2, 4]
    assert np.isinf(flown.travel_costs("U")[:, 0, 0, 0]).all()  # 1 -> 3 starts blocked


@pytest.mark.parametrize(("terrain", "reason"), [
    ([[0, 0, 0]], "must be 2 lists (rows) of 2 numbers (cols), got shape (1, 3)"),
    ([0, 0], "must be 2 lists (rows) of 2 numbers (cols), got shape (2,)"),
    ([[0, 0], [0]], "must be 2 lists (rows) of 2 numbers (cols): its rows differ in length"),
    ([[0, 0], [0, float("nan")]], "height [1][1] must be finite, got nan"),
    ([[0, float("inf")], [0, 0]], "height [0][1] must be finite, got inf"),
    ([[0, "high"], [0, 0]], "height [0][1] must be a number, got 'high'"),
])
def test_bad_terrain_names_grid_terrain_m(terrain, reason: str) -> None:
    with pytest.raises(GridError) as caught:
        terrain_blocked(terrain, 2, 1.0, shape=(2, 2))
    assert (caught.value.field, caught.value.reason) == ("grid.terrain_m", reason)


def test_bad_terrain_scalars_name_their_fields() -> None:
    with pytest.raises(GridError, match=r"^grid\.terrain_clearance_m: must be >= 0, got -1\.0$"):
        terrain_blocked([[0]], 1, 1.0, clearance_m=-1)
    with pytest.raises(GridError, match=r"^grid\.base_alt_m: must be a finite number"):
        terrain_blocked([[0]], 1, 1.0, base_alt_m=float("nan"))
    with pytest.raises(GridError, match=r"^grid\.layers: "):
        terrain_blocked([[0]], 0, 1.0)


# ----------------------------------------------------------------- the plane

@st.composite
def planar_lattices(draw):
    rows, cols = draw(st.integers(1, 4)), draw(st.integers(1, 4))
    directions = draw(st.lists(st.sampled_from(DIRECTION_ORDER), min_size=1, max_size=8,
                               unique=True))
    names = draw(st.lists(st.sampled_from(["distance", "time", "risk"]), min_size=1,
                          max_size=3, unique=True))
    weight = st.one_of(st.integers(0, 9), st.floats(0, 100, allow_nan=False))
    arrays = {name: {d: draw(st.lists(st.lists(weight, min_size=cols, max_size=cols),
                                      min_size=rows, max_size=rows)) for d in directions}
              for name in names}
    blocked = draw(st.lists(st.integers(1, rows * cols), max_size=3))
    return rows, cols, arrays, blocked


@settings(max_examples=40, deadline=None)
@given(planar_lattices())
def test_the_plane_of_one_layer_is_the_2d_grid_of_the_same_weights(lattice) -> None:
    rows, cols, arrays, blocked = lattice
    flat = Grid.from_arrays(rows, cols, arrays, blocked=blocked, cell_size_m=2.0)
    layered = {name: {d: [values] for d, values in per.items()} for name, per in arrays.items()}
    plane = SpaceGrid.from_arrays(1, rows, cols, layered, blocked=blocked,
                                  cell_size_m=2.0).plane()
    assert (plane.shape, plane.objectives, plane.cell_size_m) == (
        flat.shape, flat.objectives, flat.cell_size_m)
    assert tuple(plane.edge_costs) == tuple(flat.edge_costs)
    for direction, costs in flat.edge_costs.items():
        np.testing.assert_array_equal(plane.edge_costs[direction], costs)
    np.testing.assert_array_equal(plane.blocked, flat.blocked)


def test_only_one_layer_is_a_plane_and_vertical_moves_drop_out() -> None:
    one = SpaceGrid.random(1, 2, 3, moves="6")
    assert all(np.isnan(one.edge_costs[d]).all() for d in ("U", "D"))
    assert tuple(one.plane().edge_costs) == ("N", "W", "S", "E")
    with pytest.raises(GridError, match=r"^grid\.layers: only a lattice of one layer is a plane"):
        SpaceGrid.random(2, 2, 3).plane()


def test_the_three_forms_agree_on_a_2x2x2_lattice() -> None:
    # random's documented draw: one integers() call of shape (directions, objectives, 2, 2, 2).
    drawn = SpaceGrid.random(2, 2, 2, objectives=("time",), seed=5, moves="NWU")
    draw = np.random.default_rng(5).integers(1, 9, size=(3, 1, 2, 2, 2), endpoint=True)
    arrays = {"time": {d: draw[k, 0].tolist() for k, d in enumerate(("N", "W", "U"))}}
    edges = [(node, node + step, {"time": int(draw[k, 0][drawn.node_lrc(node)])})
             for node in range(1, 9) for k, step in enumerate((2, 1, 4))
             if drawn.node_lrc(node)[(1, 2, 0)[k]] == 0]  # the edge stays on the lattice
    assert len(edges) == 12
    for other in (SpaceGrid.from_arrays(2, 2, 2, arrays), SpaceGrid.from_edges(2, 2, 2, edges)):
        assert tuple(other.edge_costs) == tuple(drawn.edge_costs)
        for direction, costs in drawn.edge_costs.items():
            np.testing.assert_array_equal(other.edge_costs[direction], costs)
