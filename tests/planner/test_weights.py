"""The forms a request gives weights in (planner.weights), read through the grid's
constructors: what each reads, and an exact message for every bad input."""

from __future__ import annotations

import itertools
import math
from collections import OrderedDict

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import DIRECTIONS, Grid, GridError, PlannerError


def paper_edges() -> dict[tuple[int, int], dict[str, float]]:
    """A 2 x 2 grid in the paper's matrix form: node 1 south-east, node 4 north-west."""
    return {
        (1, 2): {"distance": 2, "time": 3},   # W
        (1, 3): {"distance": 4, "time": 1},   # N
        (2, 4): {"distance": 1, "time": 1},   # N
        (3, 4): {"distance": 5, "time": 2},   # W
    }


# ----------------------------------------------------------------------------- weights.edges

def test_from_edges_reads_the_paper_matrix_form() -> None:
    grid = Grid.from_edges(2, 2, paper_edges())
    # Exact, here and below: edge_cost and edge_costs hand back the user's numbers as stored
    # float64, with no arithmetic on them.
    assert grid.objectives == ("distance", "time")
    assert set(grid.edge_costs) == {"N", "W"}
    assert grid.edge_cost(1, 2) == {"distance": 2.0, "time": 3.0}
    assert grid.edge_cost(3, 4) == {"distance": 5.0, "time": 2.0}
    # [k, r, c] is objective k of the edge leaving (r, c); edges never given are NaN.
    west = grid.edge_costs["W"]
    assert west.shape == (2, 2, 2)
    assert west[1, 0, 0] == 3.0
    assert np.isnan(west[0, 0, 1])  # would leave the grid
    with pytest.raises(GridError, match=r"^edge: there is no edge 2 -> 1 on this grid$"):
        grid.edge_cost(2, 1)


def test_from_edges_accepts_a_list_of_triples_and_diagonals() -> None:
    grid = Grid.from_edges(2, 2, [(1, 4, {"risk": 0.5}), (4, 1, {"risk": 0})])
    assert grid.objectives == ("risk",)
    assert set(grid.edge_costs) == {"NW", "SE"}
    assert grid.edge_cost(1, 4) == {"risk": 0.5}  # exact: the user's number, stored


@pytest.mark.parametrize(("edges", "message"), [
    ({(1, 17): {"d": 1}},
     r"^weights\.edges\[0\]\.to: node 17 is not on the 4 x 4 grid \(ids 1\.\.16\)$"),
    ({(0, 2): {"d": 1}},
     r"^weights\.edges\[0\]\.from: node 0 is not on the 4 x 4 grid \(ids 1\.\.16\)$"),
    ([(1, 2, {"d": 1}), ("3", 4, {"d": 1})],
     r"^weights\.edges\[1\]\.from: must be an integer node id, got '3'$"),
    ({(1, 2): {"d": 1}, (1, 9): {"d": 1}},
     r"^weights\.edges\[1\]\.to: node 9 is not a neighbour of node 1 \(an edge joins a node to "
     r"one of its 8 neighbours\)$"),
    ({(1, 1): {"d": 1}}, r"^weights\.edges\[0\]\.to: node 1 is not a neighbour of node 1"),
    ([(1, 2, {"d": 1}), (5, 6, {"d": 1}), (1, 2, {"d": 2})],
     r"^weights\.edges\[2\]: duplicates weights\.edges\[0\] \(edge 1 -> 2\)$"),
    ({(1, 2): {"distance": 1, "time": 2}, (2, 3): {"distance": 1}},
     r"^weights\.edges\[1\]\.cost: missing objective 'time' \(every edge must carry every "
     r"objective that any edge carries: 'distance', 'time'\)$"),
    ({(1, 2): {"distance": 1}, (2, 3): {"distance": 1, "time": 2}},
     r"^weights\.edges\[0\]\.cost: missing objective 'time'"),
    ({(1, 2): {"time": -1}}, r"^weights\.edges\[0\]\.cost\.time: must be finite and >= 0, got -1$"),
    ({(1, 2): {"time": math.nan}},
     r"^weights\.edges\[0\]\.cost\.time: must be finite and >= 0, got nan$"),
    ({(1, 2): {"time": 1}, (2, 3): {"time": math.inf}},
     r"^weights\.edges\[1\]\.cost\.time: must be finite and >= 0, got inf$"),
    ({(1, 2): {"time": "fast"}},
     r"^weights\.edges\[0\]\.cost\.time: must be a number, got 'fast'$"),
    ({(1, 2): {"time": True}}, r"^weights\.edges\[0\]\.cost\.time: must be a number, got True$"),
    ({(1, 2): [1, 2]},
     r"^weights\.edges\[0\]\.cost: must map objective names to numbers, got \[1, 2\]$"),
    ({(1, 2): {"combined": 1}},
     r"^weights\.edges\[0\]\.cost\.combined: 'combined' is reserved"),
    ({(1, 2): {"": 1}}, r"^weights\.edges\[0\]\.cost: objective names must be non-empty strings"),
    ({1: {"d": 1}}, r"^weights\.edges\[0\]: key must be \(from, to\), got 1$"),
    ([(1, 2)], r"^weights\.edges\[0\]: must be \(from, to, cost\), got \(1, 2\)$"),
    ({}, r"^weights\.edges: must hold at least one edge$"),
    ("1-2", r"^weights\.edges: must be a list or mapping of edges, got '1-2'$"),
])
def test_from_edges_rejects_bad_edges_naming_the_field(edges: object, message: str) -> None:
    with pytest.raises(GridError, match=message):
        Grid.from_edges(4, 4, edges)


# ----------------------------------------------------------------------------- weights.arrays

def test_from_arrays_ignores_entries_that_would_leave_the_grid() -> None:
    north = [[1, 2], [None, "x"]]  # the top row's N edges leave the grid: anything goes
    west = [[3, math.nan], [4, None]]
    grid = Grid.from_arrays(2, 2, {"time": {"N": north, "W": west}})
    # Exact: edge_cost hands back the user's numbers as stored float64.
    assert grid.edge_cost(1, 3) == {"time": 1.0}
    assert grid.edge_cost(2, 4) == {"time": 2.0}
    assert grid.edge_cost(3, 4) == {"time": 4.0}
    assert np.isnan(grid.edge_costs["N"][0, 1]).all()


def test_from_arrays_keeps_the_users_objective_order() -> None:
    ones = np.ones((3, 3))
    grid = Grid.from_arrays(3, 3, {"time": {"N": ones, "W": 2 * ones},
                                   "distance": {"W": ones, "N": ones}})
    assert grid.objectives == ("time", "distance")
    assert grid.edge_cost(1, 2) == {"time": 2.0, "distance": 1.0}  # exact: the user's numbers


@pytest.mark.parametrize(("arrays", "message"), [
    ({}, r"^weights\.arrays: must map at least one objective name to its directions$"),
    ({"time": {}}, r"^weights\.arrays\.time: must map direction names to \(rows, cols\) arrays$"),
    ({"time": {"Q": np.ones((3, 3))}},
     r"^weights\.arrays\.time\.Q: unknown direction; expected one of N, W, S, E, NW, NE, SW, SE$"),
    ({"time": {"N": np.ones((2, 3))}},
     r"^weights\.arrays\.time\.N: shape \(2, 3\) does not match the grid's \(rows, cols\) = "
     r"\(3, 3\)$"),
    ({"time": {"N": [[1, 2, 3], [4, 5]]}},
     r"^weights\.arrays\.time\.N: must be a \(rows, cols\) array of numbers$"),
    ({"time": {"N": np.ones((3, 3)), "W": np.ones((3, 3))}, "distance": {"N": np.ones((3, 3))}},
     r"^weights\.arrays\.distance: gives directions N but weights\.arrays\.time gives N, W "
     r"\(every objective must give the same directions\)$"),
    ({"time": {"N": np.where(np.eye(3, k=1, dtype=bool), np.nan, 1.0)}},
     r"^weights\.arrays\.time\.N\[0\]\[1\]: must be finite and >= 0, got nan$"),
    ({"time": {"W": np.full((3, 3), -2.0)}},
     r"^weights\.arrays\.time\.W\[0\]\[0\]: must be finite and >= 0, got -2\.0$"),
    ({"time": {"W": [[1, 1, 1], [1, "x", 1], [1, 1, 1]]}},
     r"^weights\.arrays\.time\.W\[1\]\[1\]: must be a number, got 'x'$"),
    ({"time": {"W": [[1, None, 1], [1, 1, 1], [1, 1, 1]]}},
     r"^weights\.arrays\.time\.W\[0\]\[1\]: must be a number, got None$"),
    ({"time": {"W": np.ones((3, 3), dtype=bool)}},
     r"^weights\.arrays\.time\.W\[0\]\[0\]: must be a number, got True$"),
    ({"pareto": {"W": np.ones((3, 3))}}, r"^weights\.arrays\.pareto: 'pareto' is reserved"),
])
def test_from_arrays_rejects_bad_arrays_naming_the_entry(arrays: dict, message: str) -> None:
    with pytest.raises(GridError, match=message):
        Grid.from_arrays(3, 3, arrays)


# ----------------------------------------------------------------------------- weights.random

def test_random_draws_seeded_integers_within_bounds_for_the_move_set() -> None:
    grid = Grid.random(5, 6, ("distance", "time", "fuel"), low=2, high=4, seed=7, moves="8")
    assert grid.objectives == ("distance", "time", "fuel")
    assert set(grid.edge_costs) == set(Grid.directions("8"))
    for direction, costs in grid.edge_costs.items():
        present = costs[~np.isnan(costs)]
        # Exact: Grid.random stores seeded integer draws, whole numbers exactly in float64.
        assert set(np.unique(present)) <= {2.0, 3.0, 4.0}, direction
    again = Grid.random(5, 6, ("distance", "time", "fuel"), low=2, high=4, seed=7, moves="8")
    other = Grid.random(5, 6, ("distance", "time", "fuel"), low=2, high=4, seed=8, moves="8")
    for direction in grid.edge_costs:  # exact: the same seeded draws, whole numbers
        np.testing.assert_array_equal(grid.edge_costs[direction], again.edge_costs[direction])
    assert any(not np.array_equal(grid.edge_costs[d], other.edge_costs[d], equal_nan=True)
               for d in grid.edge_costs)  # exact: whole-number draws of another seed


def test_random_gives_every_monotone_edge_of_the_paper_grid() -> None:
    grid = Grid.random(4, 4)
    north, west = grid.edge_costs["N"], grid.edge_costs["W"]
    assert np.isfinite(north[:, :3, :]).all()
    assert np.isnan(north[:, 3, :]).all()
    assert np.isfinite(west[:, :, :3]).all()
    assert np.isnan(west[:, :, 3]).all()


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"low": -1}, r"^weights\.random\.low: must be an integer >= 0, got -1$"),
    ({"low": 5, "high": 3},
     r"^weights\.random\.high: must be an integer >= weights\.random\.low \(5\), got 3$"),
    ({"objectives": ()}, r"^weights\.random\.objectives: must be a non-empty list of names"),
    ({"objectives": "time"}, r"^weights\.random\.objectives: must be a non-empty list of names"),
    ({"objectives": ("time", "time")},
     r"^weights\.random\.objectives\[1\]: duplicate objective 'time'$"),
    ({"objectives": ("time", 3)},
     r"^weights\.random\.objectives\[1\]: objective names must be non-empty strings, got 3$"),
    ({"seed": "x"}, r"^weights\.random\.seed: must be an integer, got 'x'$"),
    ({"moves": "6"}, r"^moves: unknown move set '6'"),
])
def test_random_rejects_bad_parameters(kwargs: dict, message: str) -> None:
    with pytest.raises(PlannerError, match=message):
        Grid.random(3, 3, **kwargs)


# ----------------------------------------------------------------------------- any form

# Weights that stress the float64 storage: whole numbers, tenths, signed zeros, tiny values.
WEIGHTS = st.sampled_from([0.0, -0.0, 1.0, 2.0, 3.0, 0.1, 0.2, 0.3, 1e-9, 0.7])


def assert_same_grid(a: Grid, b: Grid) -> None:
    # Exact: both grids store the user's numbers as float64, with no arithmetic on them.
    assert (a.rows, a.cols, a.objectives, a.cell_size_m) == (b.rows, b.cols, b.objectives,
                                                             b.cell_size_m)
    assert list(a.edge_costs) == list(b.edge_costs)
    for direction in a.edge_costs:
        x, y = a.edge_costs[direction], b.edge_costs[direction]
        assert np.array_equal(x, y, equal_nan=True)
        assert np.array_equal(np.signbit(x), np.signbit(y))
        assert np.array_equal(a.travel_costs(direction), b.travel_costs(direction))
    assert np.array_equal(a.blocked, b.blocked)


@settings(derandomize=True, deadline=None, max_examples=40)
@given(rows=st.integers(1, 5), cols=st.integers(1, 5), moves=st.sampled_from(["NW", "4", "8"]),
       data=st.data())
def test_a_grid_from_edges_holds_exactly_the_edges_given(
        rows: int, cols: int, moves: str, data: st.DataObject) -> None:
    n = rows * cols
    every = [(r * cols + c + 1, (r + dr) * cols + c + dc + 1)
             for r, c in itertools.product(range(rows), range(cols))
             for dr, dc in (DIRECTIONS[d] for d in Grid.directions(moves))
             if 0 <= r + dr < rows and 0 <= c + dc < cols]
    if not every:
        return
    chosen = data.draw(st.lists(st.sampled_from(every), min_size=1, unique=True))
    edges = [(u, v, {"distance": data.draw(WEIGHTS), "time": data.draw(st.integers(0, 2**60))})
             for u, v in chosen]
    blocked = data.draw(st.lists(st.integers(1, n), unique=True, max_size=2))
    grid = Grid.from_edges(rows, cols, edges, blocked=blocked)
    given_edges = {(u, v): cost for u, v, cost in edges}
    by_delta = {delta: name for name, delta in DIRECTIONS.items()}
    for u, v in every:  # closed: no such edge, or an end blocked
        (r, c), (r2, c2) = grid.node_rc(u), grid.node_rc(v)
        direction = by_delta[r2 - r, c2 - c]
        closed = (u, v) not in given_edges or u in blocked or v in blocked
        assert np.isinf(grid.travel_costs(direction)[:, r, c]).all() == closed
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


def test_every_form_builds_the_same_grid_of_the_same_weights() -> None:
    drawn = Grid.random(3, 4, ("distance", "time"), seed=5, blocked=[6], cell_size_m=2.0)
    arrays = {name: {d: drawn.edge_costs[d][k] for d in drawn.edge_costs}
              for k, name in enumerate(drawn.objectives)}
    edges = [(u, v, drawn.edge_cost(u, v)) for u in range(1, 13) for v in (u + 1, u + 4)
             if v <= 12 and (v != u + 1 or u % 4)]
    common = {"blocked": [6], "cell_size_m": 2.0}
    assert_same_grid(drawn, Grid.from_arrays(3, 4, arrays, **common))
    assert_same_grid(drawn, Grid.from_edges(3, 4, edges, **common))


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
    ((1, 2, {"distance": 1, "pareto": 1}), r"weights\.edges\[0\]\.cost: missing objective "
                                           r"'pareto'"),
    ((1, 2, {"distance": 1, 7: 1}), r"weights\.edges\[0\]\.cost: missing objective 7"),
])
def test_a_bad_edge_after_a_plain_one_is_named(edge: tuple, message: str) -> None:
    with pytest.raises((GridError, OverflowError), match=message):
        Grid.from_edges(2, 2, [(3, 4, {"distance": 1, "time": 1}), edge])


def test_costs_without_objectives_are_refused_after_the_edges_and_blocked_nodes() -> None:
    with pytest.raises(GridError, match=r"^blocked\[0\]: node 9 is not on the 2 x 2 grid"):
        Grid.from_edges(2, 2, [(1, 2, {}), (1, 3, {})], blocked=[9])
    with pytest.raises(GridError, match=r"^objectives: must name at least one objective$"):
        Grid.from_edges(2, 2, [(1, 2, {}), (1, 3, {})])
