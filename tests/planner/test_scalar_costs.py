"""Scalar costs made as they are read (:class:`planner.lattice_weights.ScalarCosts`): a block of
rows, one edge and the whole window give the same bits, and the DP that reads them so finds what
it finds from whole arrays."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import Grid, lattice, solve
from planner.solve import WHOLE_WINDOW_NODES
from planner.space.grid import SpaceGrid

#: Weights that stress the sum: zeros of both signs, whole numbers, fractions whose sums round,
#: and a weight whose products overflow to inf.
WEIGHTS = [-0.0, 0.0, 0.1, 1.0, 2.5, 7.0, 1e300]
OBJECTIVE_WEIGHTS = st.sampled_from([0.0, -0.0, 1.0, 0.5, 0.1, 3.0, 1e10])


def bits(array: np.ndarray) -> np.ndarray:
    return np.asarray(array, dtype=np.float64).view(np.int64)


def random_arrays(rng: np.random.Generator, objectives: int, shape: tuple[int, ...],
                  directions: tuple[str, ...]) -> dict[str, dict[str, np.ndarray]]:
    return {f"o{k}": {d: rng.choice(WEIGHTS, size=shape) for d in directions}
            for k in range(objectives)}


def a_window(draw: st.DrawFn, shape: tuple[int, ...]) -> tuple[slice, ...]:
    window = []
    for size in shape:
        lo = draw(st.integers(0, size - 1))
        window.append(slice(lo, draw(st.integers(lo + 1, size))))
    return tuple(window)


@st.composite
def plane_cases(draw: st.DrawFn) -> tuple[Grid, str, np.ndarray, tuple[slice, ...]]:
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    rows, cols, objectives = draw(st.integers(1, 7)), draw(st.integers(1, 7)), draw(
        st.integers(1, 4))
    blocked = draw(st.lists(st.integers(1, rows * cols), max_size=3))
    grid = Grid.from_arrays(rows, cols, random_arrays(rng, objectives, (rows, cols),
                                                      ("N", "W", "NW", "SE")), blocked=blocked)
    weights = np.array(draw(st.lists(OBJECTIVE_WEIGHTS, min_size=objectives,
                                     max_size=objectives)))
    return grid, draw(st.sampled_from(["N", "W", "NW", "SE", "S"])), weights, a_window(
        draw, grid.shape)


@settings(derandomize=True, deadline=None, max_examples=150)
@given(plane_cases(), st.integers(1, 4))
def test_blocks_edges_and_the_whole_window_give_the_same_bits(
        case: tuple[Grid, str, np.ndarray, tuple[slice, ...]], block: int) -> None:
    """Every read of the same costs, in any block of rows, with windows narrower than the grid
    (the edge index then skips the columns outside), blocked nodes and absent directions."""
    grid, direction, weights, window = case
    # Products beyond the largest float are inf, and so are their sums (and 0 * inf, NaN, in
    # the closed entries of the reference below, which are not compared).
    with np.errstate(over="ignore", invalid="ignore"):
        costs = grid.lazy_scalar_costs(direction, weights, *window)
        whole = costs.whole()
        blocks = [costs[lo:lo + block].copy() for lo in range(0, costs.shape[0], block)]
        each = [costs.cost_at(j) for j in range(whole.size)]
        as_array = grid.scalar_costs(direction, weights, *window)
        expected = np.tensordot(weights, grid.travel_costs(direction)[(slice(None), *window)], 1)
    assert whole.shape == costs.shape == as_array.shape
    np.testing.assert_array_equal(bits(np.concatenate(blocks)), bits(whole))
    np.testing.assert_array_equal(bits(np.array(each).reshape(whole.shape)), bits(whole))
    np.testing.assert_array_equal(bits(as_array), bits(whole))
    closed = grid._closed.get(direction, np.ones(grid.shape, dtype=bool))[window]
    assert np.isinf(whole[closed]).all()
    np.testing.assert_allclose(whole[~closed], expected[~closed], rtol=8 * np.finfo(float).eps)


@pytest.mark.parametrize("weights", [(1.0, 1.0), (1.0, 0.0, 1.0)])
@pytest.mark.parametrize("rows", [slice(None), slice(2, 7)])
def test_the_combined_objective_over_whole_rows_reads_its_edges_as_the_sweep_does(
        weights: tuple[float, ...], rows: slice) -> None:
    """Two weights of 1 over windows as wide as the grid (the band walk's usual case, read
    without the general case's loops): every edge's bits are the whole window's, the +0.0 of
    an edge of -0.0 weights and the inf of a blocked node's edges included."""
    rng = np.random.default_rng(len(weights))
    arrays = random_arrays(rng, len(weights), (8, 6), ("N", "W"))
    for name in arrays:
        arrays[name]["W"][3, 2] = -0.0
    grid = Grid.from_arrays(8, 6, arrays, blocked=[20, 33])
    for direction in ("N", "W"):
        costs = grid.lazy_scalar_costs(direction, np.array(weights), rows)
        whole = costs.whole()
        each = np.array([costs.cost_at(j) for j in range(whole.size)]).reshape(whole.shape)
        np.testing.assert_array_equal(bits(each), bits(whole))
        assert np.isinf(whole).any()


def test_an_edge_of_a_stack_is_found_through_every_narrowed_axis() -> None:
    """The voxel lattice's window narrows all three axes: the flat index skips rows and layers."""
    rng = np.random.default_rng(5)
    shape = (4, 5, 6)
    grid = SpaceGrid.from_arrays(*shape, random_arrays(rng, 2, shape, ("N", "W", "U")),
                                 blocked=[17, 40])
    weights = np.array([0.5, 3.0])
    for window in ((slice(1, 3), slice(0, 4), slice(2, 5)), (slice(None),) * 3,
                   (slice(0, 4), slice(1, 5), slice(0, 6))):
        costs = grid._lazy_scalar_costs("W", weights, window)
        whole = costs.whole()
        each = [costs.cost_at(j) for j in range(whole.size)]
        np.testing.assert_array_equal(bits(np.array(each).reshape(whole.shape)), bits(whole))
        np.testing.assert_array_equal(bits(whole), bits(grid.scalar_costs("W", weights, window)))


@settings(derandomize=True, deadline=None, max_examples=60)
@given(st.integers(0, 2**32 - 1), st.integers(2, 30), st.integers(2, 30),
       st.sampled_from([(1.0, 1.0), (1.0, 0.0), (0.3, 0.7)]), st.booleans())
def test_the_dp_finds_from_costs_made_as_read_what_it_finds_from_arrays(
        seed: int, rows: int, cols: int, weights: tuple[float, float], uniform: bool) -> None:
    """The same optimum, count and tied paths, on the thin band of random weights and on the
    whole-lattice sweep that uniform weights (every node on the band) fall back to."""
    low, high = (1, 1) if uniform else (1, 3)
    grid = Grid.random(rows, cols, seed=seed, low=low, high=high,
                       blocked=[] if uniform else [rows * cols // 2])
    w = np.array(weights)
    lazy = (grid.lazy_scalar_costs("N", w, slice(0, rows - 1)),
            grid.lazy_scalar_costs("W", w, slice(None), slice(0, cols - 1)))
    arrays = (grid.scalar_costs("N", w, slice(0, rows - 1)),
              grid.scalar_costs("W", w, slice(None), slice(0, cols - 1)))
    assert lattice.optimum(*lazy, 8) == lattice.optimum(*arrays, 8)


def test_a_window_too_large_to_make_whole_solves_as_dijkstra_does() -> None:
    """Above solve's WHOLE_WINDOW_NODES the dp method reads costs made as swept: between inner
    nodes of a 230 x 230 grid with blocked nodes and a weighted objective, the optimum, its
    ties and the first of them are Dijkstra's."""
    side = 230
    blocked = np.random.default_rng(3).choice(side * side, 400, replace=False) + 1
    grid = Grid.random(side, side, seed=4, low=1, high=3, blocked=[
        node for node in blocked.tolist() if node not in (side + 2, side * (side - 2) - 1)])
    start, goal = side + 2, side * (side - 2) - 1  # (1, 1) and (227, 228): a window inside
    assert WHOLE_WINDOW_NODES < 227 * 228
    objective = {"distance": 0.25, "time": 1.5}
    by_dp = solve(grid, objective, start=start, goal=goal, method="dp")
    by_dijkstra = solve(grid, objective, start=start, goal=goal, method="dijkstra")
    assert by_dp.path.scalar == by_dijkstra.path.scalar
    assert by_dp.tie_count == by_dijkstra.tie_count > 1
    assert [p.nodes for p in by_dp.ties] == [p.nodes for p in by_dijkstra.ties]
