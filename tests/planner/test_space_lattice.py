"""The exact 3-D DP on the monotone voxel lattice (moves N, W, U): known answers, exact tie
counts past 2**64, the band against the whole lattice, Dijkstra as an oracle, and the plane."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import csgraph

from planner import lattice
from planner.space import lattice as space_lattice
from planner.space import permutation as space_permutation
from planner.space.permutation import arrangements, path_count

from .conftest import assert_bit_for_bit, one_layer_window

INF = math.inf
CODE = {"N": 0, "W": 1, "U": 8}  # DIRECTION_ORDER_3D codes
SOLVERS = {
    "dp": space_lattice.optimum,
    "permutation": lambda north, west, up, tie_cap: space_permutation.optimum(
        north, west, up, tie_cap, 10**7),
}
# Totals compare exactly where the weights are whole numbers: their float sums are exact in any
# order (every partial sum a whole number far below 2**53).


def codes(moves: str) -> list[int]:
    return [CODE[move] for move in moves]


def uniform(layers: int, rows: int, cols: int, value: float = 1.0) -> list[np.ndarray]:
    return [np.full((layers, rows, cols), value) for _ in range(3)]


def close(north: np.ndarray, west: np.ndarray, up: np.ndarray,
          voxels: list[tuple[int, int, int]], cost: float = INF) -> None:
    """Give every edge into or out of ``voxels`` the cost ``cost`` (inf: the voxels are closed),
    in place."""
    for layer, row, col in voxels:
        for edges, (dl, dr, dc) in ((north, (0, 1, 0)), (west, (0, 0, 1)), (up, (1, 0, 0))):
            edges[layer, row, col] = cost  # leaving it
            if layer >= dl and row >= dr and col >= dc:
                edges[layer - dl, row - dr, col - dc] = cost  # entering it


@pytest.fixture(params=sorted(SOLVERS))
def solver(request: pytest.FixtureRequest) -> object:
    return SOLVERS[request.param]


# ----------------------------------------------------------------------------- known answers

def test_a_cheap_climb_on_2x2x2_is_the_unique_optimum(solver: object) -> None:
    north, west, up = uniform(2, 2, 2, 5.0)
    up[0, 0, 0] = 1.0     # climb first,
    north[1, 0, 0] = 1.0  # then north in the upper layer,
    west[1, 1, 0] = 1.0   # then west to the goal: U N W for 3, every other path at least 7
    found = solver(north, west, up, 16)
    assert (found.value, found.count, found.first) == (3.0, 1, [codes("UNW")])


def test_uniform_2x2x2_ties_all_six_paths_in_listing_order(solver: object) -> None:
    found = solver(*uniform(2, 2, 2), 16)
    assert (found.value, found.count) == (3.0, 6)
    assert found.first == [codes(m) for m in ("NWU", "NUW", "WNU", "WUN", "UNW", "UWN")]


@pytest.mark.parametrize("wall", [INF, 50.0])
def test_a_ridge_in_the_lower_layers_makes_the_path_climb_before_it(solver: object,
                                                                     wall: float) -> None:
    """Row 2 of a 3 x 5 x 5 window is a wall in layers 0 and 1 (closed, or dear to enter and
    leave): every optimal path climbs both layers before the N move from row 1 to row 2."""
    north, west, up = uniform(3, 5, 5)
    close(north, west, up, [(layer, 2, c) for layer in (0, 1) for c in range(5)], wall)
    found = solver(north, west, up, 4)
    # Of the N/U orders, UUNNNN, UNUNNN and NUUNNN climb in time; the 4 W moves go anywhere.
    assert found.value == 10.0
    assert found.count == 3 * math.comb(10, 4) == 630
    assert found.first[0] == codes("NWWWWUUNNN")  # N first, W before U wherever it can
    for path in found.first:
        norths = [i for i, code in enumerate(path) if code == CODE["N"]]
        assert [i for i, code in enumerate(path) if code == CODE["U"]][-1] < norths[1]


@pytest.mark.parametrize("ceiling", [INF, 3.0])
def test_a_ceiling_keeps_the_path_low_until_the_goal(solver: object, ceiling: float) -> None:
    """The upper layer of a 2 x 4 x 4 window is closed (or dear) but for the goal's voxel: every
    optimal path flies its 6 plane moves in layer 0 and climbs last."""
    north, west, up = uniform(2, 4, 4)
    close(north, west, up, [(1, r, c) for r in range(4) for c in range(4) if (r, c) != (3, 3)],
          ceiling)
    up[0, 3, 3] = 1.0  # the goal's own climb stays open
    found = solver(north, west, up, 30)
    assert (found.value, found.count) == (7.0, math.comb(6, 3))
    plane = [moves + "U" for moves in ("".join(m) for m in _plane_arrangements(3, 3))]
    assert found.first == [codes(m) for m in plane]


def _plane_arrangements(n_north: int, n_west: int) -> list[str]:
    return list(arrangements(n_north, n_west, 0))


def test_a_closed_start_is_unreachable(solver: object) -> None:
    north, west, up = uniform(2, 3, 3)
    close(north, west, up, [(0, 0, 0)])
    found = solver(north, west, up, 16)
    assert (found.value, found.count, found.first) == (INF, 0, [])


def test_a_one_voxel_window_has_the_empty_path(solver: object) -> None:
    found = solver(*uniform(1, 1, 1), 16)
    assert (found.value, found.count, found.first) == (0.0, 1, [[]])


# ----------------------------------------------------------------------------- exact tie counts

@pytest.mark.parametrize("shape", [(1, 1, 9), (2, 3, 4), (5, 4, 3), (7, 1, 6)])
def test_uniform_weights_tie_every_path_in_listing_order(shape: tuple[int, int, int]) -> None:
    layers, rows, cols = shape
    found = space_lattice.optimum(*uniform(*shape), tie_cap=40)
    assert found.value == layers + rows + cols - 3
    assert found.count == path_count(rows - 1, cols - 1, layers - 1)
    listed = list(arrangements(rows - 1, cols - 1, layers - 1))[:40]
    assert found.first == [codes(m) for m in listed]


@pytest.mark.parametrize(("shape", "dtypes"), [
    ((4, 20, 20), [np.float64]),             # 3.8e14 paths: exact in float64
    ((6, 20, 20), [np.float64, np.uint64]),  # 3.4e16: past 2**53, within 2**64
    ((16, 16, 16), [np.float64, object]),    # 5.3e19: past 2**64
    ((20, 20, 20), [np.float64, object]),    # 2.3e25
])
def test_the_whole_lattice_count_is_exact_at_every_size(
        shape: tuple[int, int, int], dtypes: list[object],
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Uniform weights put every voxel on the band, too wide a band to walk: the count comes from
    the sweeps of the whole lattice, in the narrowest exact type (float64, uint64, Python ints),
    and is the multinomial exactly."""
    layers, rows, cols = shape
    used = []

    def count_to_goal(*args: object) -> tuple[np.ndarray, object]:
        used.append(args[-1])
        return real(*args)

    real = space_lattice.count_to_goal
    monkeypatch.setattr(space_lattice, "count_to_goal", count_to_goal)
    found = space_lattice.optimum(*uniform(*shape), tie_cap=1)
    assert type(found.count) is int
    assert found.count == path_count(rows - 1, cols - 1, layers - 1)
    assert used == dtypes


def test_the_band_count_is_exact_past_2_to_the_64() -> None:
    north, west, up = uniform(20, 20, 20)
    cost = space_lattice.monotone_costs(north, west, up)
    count, moves = lattice.count_on_band(cost, north, west, max_nodes=20**3, up=up)
    assert type(count) is int
    assert count == path_count(19, 19, 19) > 2**64
    assert len(moves) == 20**3 - 1  # every voxel but the goal lies on an optimal path


# ----------------------------------------------------------------------------- random lattices

@st.composite
def lattices(draw: st.DrawFn, max_side: int = 6, weights: tuple[float, ...] = (1.0, 2.0, 3.0),
             closed: float = 0.1) -> list[np.ndarray]:
    """Three ``(L, R, C)`` edge arrays of whole-number weights (many ties), some edges inf."""
    shape = tuple(draw(st.integers(1, max_side)) for _ in range(3))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    arrays = [rng.choice(weights, size=shape) for _ in range(3)]
    for edges in arrays:
        edges[rng.random(shape) < closed] = INF
    return arrays


@settings(derandomize=True, deadline=None, max_examples=60)
@given(edges=lattices(weights=(1.0, 2.0)))
def test_band_count_equals_the_whole_lattice_count(edges: list[np.ndarray]) -> None:
    """Walking only the voxels on an optimal path gives the count, the tight moves and the tied
    paths that the sweeps of the whole lattice give, and gives up just past its node budget."""
    north, west, up = edges
    cost = space_lattice.monotone_costs(north, west, up)
    if not np.isfinite(cost[-1, -1, -1]):
        return
    count, moves = space_lattice.count_on_lattice(cost, north, west, up)
    band = lattice.count_on_band(cost, north, west, cost.size, up)
    assert band is not None
    assert band[0] == count
    assert [band[1].get(node, 0) for node in range(cost.size)] == list(moves)
    assert (space_lattice.lexicographic_paths(band[1], cost.shape, 9)
            == space_lattice.lexicographic_paths(moves, cost.shape, 9))
    band_nodes = len(band[1]) + 1  # the goal has no moves
    assert lattice.count_on_band(cost, north, west, band_nodes, up) == band
    if cost.size > 1:  # a one-voxel window is its own band, with nothing to walk
        assert lattice.count_on_band(cost, north, west, band_nodes - 1, up) is None


def dijkstra_costs(north: np.ndarray, west: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Costs from the start by scipy's Dijkstra on the same lattice, an independent oracle."""
    shape = north.shape
    index = np.arange(north.size).reshape(shape)
    tails, heads, weights = [], [], []
    for edges, axis in ((north, 1), (west, 2), (up, 0)):
        leaving = [slice(None)] * 3
        leaving[axis] = slice(None, -1)
        entering = [slice(None)] * 3
        entering[axis] = slice(1, None)
        weight = edges[tuple(leaving)].reshape(-1)
        keep = np.isfinite(weight)
        tails.append(index[tuple(leaving)].reshape(-1)[keep])
        heads.append(index[tuple(entering)].reshape(-1)[keep])
        weights.append(weight[keep])
    matrix = sp.csr_array((np.concatenate(weights), (np.concatenate(tails),
                                                     np.concatenate(heads))),
                          shape=(north.size, north.size))
    return csgraph.dijkstra(matrix, directed=True, indices=0).reshape(shape)


@pytest.mark.parametrize("seed", [0, 1])
def test_costs_match_dijkstra_on_a_random_lattice(seed: int) -> None:
    rng = np.random.default_rng(seed)
    north, west, up = (rng.uniform(1.0, 9.0, (8, 30, 25)) for _ in range(3))
    for edges in (north, west, up):
        edges[rng.random(edges.shape) < 0.2] = INF
    cost = space_lattice.monotone_costs(north, west, up)
    expected = dijkstra_costs(north, west, up)
    assert np.array_equal(np.isinf(cost), np.isinf(expected))
    reached = np.isfinite(expected)
    # Sums of some 60 edges, added in other orders: a few ulps of the total apart.
    np.testing.assert_allclose(cost[reached], expected[reached], rtol=1e-13)


# ----------------------------------------------------------------------------- the plane

@settings(derandomize=True, deadline=None, max_examples=60)
@given(rows=st.integers(1, 12), cols=st.integers(1, 12), tie_cap=st.integers(1, 20),
       data=st.data())
def test_one_layer_is_the_planes_dp(rows: int, cols: int, tie_cap: int,
                                    data: st.DataObject) -> None:
    """A window of one layer gives planner.lattice's Optimum, bit for bit (the layer is solved
    by the plane's code itself), whatever the up arrays hold."""
    north, west, up = one_layer_window(data, rows, cols)
    found = space_lattice.optimum(north, west, up, tie_cap)
    assert_bit_for_bit(found, lattice.optimum(north[0, :-1], west[0, :, :-1], tie_cap))
