"""The short cuts for small grids give exactly what the general code gives.

Small windows are costed from a table of every path instead of growing prefix trees, short paths
are summed in plain Python instead of numpy, and a grid built from edges skips the re-validation
of arrays it built itself. Each is checked against the general code it stands in for, bit for
bit, and against brute force where there is one.
"""

from __future__ import annotations

import itertools
import math
from collections import OrderedDict

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import DIRECTION_ORDER, DIRECTIONS, Grid, GridError, arrangements, paths, permutation

# Weights that stress the float sums: ties among whole numbers, sums that round, signed zeros,
# and inf (an edge that cannot be travelled).
WEIGHTS = st.sampled_from([0.0, -0.0, 1.0, 2.0, 3.0, 0.1, 0.2, 0.3, 1e-9, 0.7, math.inf])


def tree_optimum(north: np.ndarray, west: np.ndarray, tie_cap: int) -> permutation.Optimum:
    """The permutation method by its prefix trees, whatever the window's size."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(permutation, "SMALL_TABLE_ENTRIES", 0)
        return permutation.optimum(north, west, tie_cap, 10**9)


@settings(derandomize=True, deadline=None, max_examples=60)
@given(rows=st.integers(1, 9), cols=st.integers(1, 9), tie_cap=st.integers(1, 40),
       data=st.data())
def test_small_windows_table_gives_what_the_trees_give(rows: int, cols: int, tie_cap: int,
                                                       data: st.DataObject) -> None:
    values = data.draw(st.lists(WEIGHTS, min_size=2 * rows * cols, max_size=2 * rows * cols))
    north, west = np.array(values).reshape(2, rows, cols)
    length = rows + cols - 2
    assert permutation.path_count(rows - 1, cols - 1) * length <= permutation.SMALL_TABLE_ENTRIES
    fast = permutation.optimum(north, west, tie_cap, 10**9)
    slow = tree_optimum(north, west, tie_cap)
    # Exact: planner.permutation promises the table adds "in the same order the trees add", so
    # every sum "is bit for bit what the trees give".
    assert fast == slow
    assert math.copysign(1.0, fast.value) == math.copysign(1.0, slow.value)


@pytest.mark.parametrize(("rows", "cols"), [(4, 4), (2, 7), (6, 3), (1, 5), (5, 1)])
def test_small_windows_cost_every_arrangement_like_brute_force(rows: int, cols: int) -> None:
    rng = np.random.default_rng(rows * 10 + cols)
    north, west = rng.integers(1, 4, size=(2, rows, cols)).astype(float)
    totals = {}
    for moves in arrangements(rows - 1, cols - 1):
        r = c = 0
        total = 0.0
        for move in moves:
            total += north[r, c] if move == "N" else west[r, c]
            r, c = (r + 1, c) if move == "N" else (r, c + 1)
        totals[moves] = total
    best = min(totals.values())
    # Exact here and below: whole-number weights sum exactly in any order (see exact_sums).
    tied = [m for m, t in totals.items() if t == best]  # arrangements come in listing order
    found = permutation.optimum(north, west, 1000, 10**9)
    assert found.value == best
    assert found.count == len(tied)
    assert ["".join("NW"[code] for code in codes) for codes in found.first] == tied
    assert found.paths_examined == len(totals)


def test_a_window_past_the_table_size_still_takes_the_trees(
        monkeypatch: pytest.MonkeyPatch) -> None:
    grid = Grid.random(10, 10, seed=3)
    north, west = grid.scalar_costs("N", np.ones(2)), grid.scalar_costs("W", np.ones(2))
    assert permutation.path_count(9, 9) * 18 > permutation.SMALL_TABLE_ENTRIES
    called = []
    monkeypatch.setattr(permutation, "_small_optimum", lambda *args: called.append(args))
    found = permutation.optimum(north, west, 16, 10**9)
    assert not called
    assert found.paths_examined == math.comb(18, 9)


# ----------------------------------------------------------------------------- short paths

@settings(derandomize=True, deadline=None, max_examples=60)
@given(seed=st.integers(0, 10**6), length=st.integers(1, paths.SHORT_PATH),
       fractional=st.booleans(), objectives=st.integers(1, 3))
def test_short_paths_are_summed_like_long_ones(seed: int, length: int, fractional: bool,
                                               objectives: int) -> None:
    """A random walk over the 8 directions, on a grid with every edge: the Python walk and the
    numpy walk give the same nodes, moves and totals (math.fsum of the same weights)."""
    rng = np.random.default_rng(seed)
    side = 2 * length + 1
    names = tuple(f"o{k}" for k in range(objectives))
    grid = Grid.random(side, side, names, moves="8", seed=seed)
    if fractional:  # totals that round: exact_sums takes math.fsum
        arrays = {name: {d: grid.edge_costs[d][k] * 0.1 for d in DIRECTION_ORDER}
                  for k, name in enumerate(names)}
        grid = Grid.from_arrays(side, side, arrays)
    codes = rng.integers(0, len(DIRECTION_ORDER), size=length).tolist()
    start = (length, length)  # the centre: no walk of `length` moves leaves the grid
    weights = rng.uniform(0, 2, size=objectives)
    short = paths.make_path(grid, start, codes, weights)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(paths, "SHORT_PATH", -1)
        long = paths.make_path(grid, start, codes, weights)
    # Exact: both walks' totals are math.fsum of the same weights (planner.paths docstrings).
    assert short == long
    assert all(type(node) is int for node in short.nodes)
    r, c = start
    expected = [grid.node_id(r, c)]
    for code in codes:
        dr, dc = DIRECTIONS[DIRECTION_ORDER[code]]
        r, c = r + dr, c + dc
        expected.append(grid.node_id(r, c))
    assert list(short.nodes) == expected


def test_short_path_accepts_codes_as_an_array() -> None:
    grid = Grid.random(4, 4, seed=1)
    codes = [0, 1, 1, 0, 0, 1]
    as_list = paths.make_path(grid, (0, 0), codes, np.ones(2))
    as_array = paths.make_path(grid, (0, 0), np.array(codes), np.ones(2))
    assert as_list == as_array  # exact: the array is made a list, then walked the same way
    assert as_list.moves == "NWWNNW"


# ----------------------------------------------------------------------------- building grids

def validated(grid: Grid) -> Grid:
    """The same arrays through the checking constructor."""
    return Grid(grid.rows, grid.cols, grid.objectives, dict(grid.edge_costs), grid.blocked,
                grid.cell_size_m)


def assert_same_grid(a: Grid, b: Grid) -> None:
    # Exact: both grids store the user's numbers as float64, with no arithmetic on them.
    assert (a.rows, a.cols, a.objectives, a.cell_size_m) == (b.rows, b.cols, b.objectives,
                                                             b.cell_size_m)
    assert list(a.edge_costs) == list(b.edge_costs)
    for direction in a.edge_costs:
        x, y = a.edge_costs[direction], b.edge_costs[direction]
        assert np.array_equal(x, y, equal_nan=True)
        assert np.array_equal(np.signbit(x), np.signbit(y))
        assert not x.flags.writeable
        assert np.array_equal(a._closed[direction], b._closed[direction])
    assert np.array_equal(a.blocked, b.blocked)
    assert not a.blocked.flags.writeable


@settings(derandomize=True, deadline=None, max_examples=40)
@given(rows=st.integers(1, 5), cols=st.integers(1, 5), moves=st.sampled_from(["NW", "4", "8"]),
       data=st.data())
def test_grids_from_edges_match_the_checking_constructor_and_the_definition(
        rows: int, cols: int, moves: str, data: st.DataObject) -> None:
    n = rows * cols
    every = [(r * cols + c + 1, (r + dr) * cols + c + dc + 1)
             for r, c in itertools.product(range(rows), range(cols))
             for dr, dc in (DIRECTIONS[d] for d in Grid.directions(moves))
             if 0 <= r + dr < rows and 0 <= c + dc < cols]
    if not every:
        return
    chosen = data.draw(st.lists(st.sampled_from(every), min_size=1, unique=True))
    edges = [(u, v, {"distance": data.draw(WEIGHTS.filter(math.isfinite)),
                     "time": data.draw(st.integers(0, 2**60))}) for u, v in chosen]
    blocked = data.draw(st.lists(st.integers(1, n), unique=True, max_size=2))
    grid = Grid.from_edges(rows, cols, edges, blocked=blocked)
    assert_same_grid(grid, validated(grid))
    given_edges = {(u, v): cost for u, v, cost in edges}
    by_delta = {delta: name for name, delta in DIRECTIONS.items()}
    for u, v in every:  # closed: no such edge, or an end blocked
        (r, c), (r2, c2) = grid.node_rc(u), grid.node_rc(v)
        direction = by_delta[r2 - r, c2 - c]
        closed = (u, v) not in given_edges or u in blocked or v in blocked
        assert direction not in grid.edge_costs or grid._closed[direction][r, c] == closed
        if (u, v) in given_edges:
            cost = grid.edge_cost(u, v)
            # Exact: the user's numbers, rounded to float64 once as float() does.
            assert cost == {k: float(x) for k, x in given_edges[u, v].items()}


def test_edges_of_other_types_build_the_same_grid_as_plain_ones() -> None:
    plain = [(1, 2, {"distance": 2, "time": 1.5}), (2, 4, {"distance": 0, "time": -0.0}),
             (1, 3, {"distance": 2**60, "time": 3})]
    other = [[np.int64(1), np.int32(2), OrderedDict(distance=2, time=np.float64(1.5))],
             (2, 4, {"time": np.float32(-0.0), "distance": np.uint8(0)}),
             (1, np.int16(3), {"distance": 2**60, "time": 3.0})]
    assert_same_grid(Grid.from_edges(2, 2, plain), Grid.from_edges(2, 2, other))
    assert_same_grid(Grid.from_edges(2, 2, other), validated(Grid.from_edges(2, 2, other)))


@pytest.mark.parametrize(("edge", "message"), [
    ((1, 2, {"distance": True, "time": 1}), r"weights\.edges\[1\]\.cost\.distance: must be a "
                                            r"number, got True"),
    ((True, 2, {"distance": 1, "time": 1}), r"weights\.edges\[1\]\.from: must be an integer node "
                                            r"id, got True"),
    ((1, 2, {"distance": 10**400, "time": 1}), r"int too large to convert to float"),
    ((1, 2, {"distance": -1e-300, "time": 1}), r"weights\.edges\[1\]\.cost\.distance: must be "
                                               r"finite and >= 0, got -1e-300"),
    ((np.int64(3), 4, {"distance": 1, "time": 1}), r"weights\.edges\[1\]: duplicates "
                                                   r"weights\.edges\[0\] \(edge 3 -> 4\)"),
    ((1, 2, {"distance": 1, "time": 1, "": 2}), r"weights\.edges\[0\]\.cost: missing objective "
                                                r"''"),
])
def test_a_bad_edge_after_a_plain_one_is_named(edge: tuple, message: str) -> None:
    with pytest.raises((GridError, OverflowError), match=message):
        Grid.from_edges(2, 2, [(3, 4, {"distance": 1, "time": 1}), edge])


def test_costs_without_objectives_are_refused_after_the_edges_and_blocked_nodes() -> None:
    with pytest.raises(GridError, match=r"^blocked\[0\]: node 9 is not on the 2 x 2 grid"):
        Grid.from_edges(2, 2, [(1, 2, {})], blocked=[9])
    with pytest.raises(GridError, match=r"^objectives: must name at least one objective$"):
        Grid.from_edges(2, 2, [(1, 2, {}), (1, 3, {})])
