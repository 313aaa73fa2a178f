"""The grid model: numbering, constructors, and an exact message for every bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner import Grid, GridError, PlannerError

from .conftest import EPS


def paper_edges() -> dict[tuple[int, int], dict[str, float]]:
    """A 2 x 2 grid in the paper's matrix form: node 1 south-east, node 4 north-west."""
    return {
        (1, 2): {"distance": 2, "time": 3},   # W
        (1, 3): {"distance": 4, "time": 1},   # N
        (2, 4): {"distance": 1, "time": 1},   # N
        (3, 4): {"distance": 5, "time": 2},   # W
    }


# ----------------------------------------------------------------------------- numbering

def test_node_ids_follow_the_paper_numbering_from_the_south_east_corner() -> None:
    grid = Grid.random(4, 4)
    assert grid.node_id(0, 0) == 1
    assert grid.node_id(0, 1) == 2          # one step west
    assert grid.node_id(1, 0) == 5          # one step north
    assert grid.node_id(3, 3) == 16
    assert [grid.node_rc(i) for i in (1, 2, 5, 16)] == [(0, 0), (0, 1), (1, 0), (3, 3)]


def test_positions_are_metres_east_and_north_of_node_1() -> None:
    grid = Grid.random(3, 4, cell_size_m=2.5)
    xy = grid.positions([1, 2, 5, 12])
    assert xy.dtype == np.float64
    # Metres from one product each (col * cell, row * cell): within an ulp or two of them.
    np.testing.assert_allclose(xy, [[0, 0], [-2.5, 0], [0, 2.5], [-7.5, 5.0]], rtol=4 * EPS,
                               atol=0)


def test_directions_of_each_move_set() -> None:
    assert Grid.directions("NW") == ("N", "W")
    assert Grid.directions("4") == ("N", "W", "S", "E")
    assert Grid.directions("8") == ("N", "W", "S", "E", "NW", "NE", "SW", "SE")
    with pytest.raises(PlannerError, match=r"^moves: unknown move set 'diagonal'; expected one "
                                           r"of 'NW', '4', '8'$"):
        Grid.directions("diagonal")


# ----------------------------------------------------------------------------- from_edges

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


def test_grid_arrays_are_read_only_copies() -> None:
    north = np.ones((2, 2))
    grid = Grid.from_arrays(2, 2, {"time": {"N": north}})
    north[0, 0] = 99.0
    assert grid.edge_costs["N"][0, 0, 0] == 1.0  # exact: the user's number, stored
    with pytest.raises(ValueError, match="read-only"):
        grid.edge_costs["N"][0, 0, 0] = 5.0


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


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"rows": 0}, r"^grid\.rows: must be an integer >= 1, got 0$"),
    ({"cols": 2.5}, r"^grid\.cols: must be an integer >= 1, got 2\.5$"),
    ({"cell_size_m": 0}, r"^grid\.cell_size_m: must be finite and > 0, got 0$"),
    ({"cell_size_m": math.nan}, r"^grid\.cell_size_m: must be finite and > 0, got nan$"),
    ({"blocked": [3, 40]}, r"^blocked\[1\]: node 40 is not on the 4 x 4 grid \(ids 1\.\.16\)$"),
    ({"blocked": [1.0]}, r"^blocked\[0\]: must be an integer node id, got 1\.0$"),
    ({"blocked": 5}, r"^blocked: must be a list of node ids, got 5$"),
])
def test_from_edges_rejects_bad_grid_fields(kwargs: dict, message: str) -> None:
    args = {"rows": 4, "cols": 4, "edges": {(1, 2): {"d": 1}}} | kwargs
    with pytest.raises(GridError, match=message):
        Grid.from_edges(args.pop("rows"), args.pop("cols"), args.pop("edges"), **args)


# ----------------------------------------------------------------------------- from_arrays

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


# ----------------------------------------------------------------------------- random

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


def test_direct_construction_checks_array_shapes() -> None:
    with pytest.raises(GridError, match=r"^edge_costs\.N: shape \(2, 2\) must be "):
        Grid(2, 2, ("time",), {"N": np.ones((2, 2))}, np.zeros((2, 2), dtype=bool))
