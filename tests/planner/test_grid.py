"""The grid: its numbering, its read-only arrays, and the checks it makes of any arrays it is
given; each form of weights builds the grid those arrays make (the forms: test_weights.py)."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import DIRECTIONS, Grid, GridError, PlannerError

from .conftest import EPS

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


def test_grid_arrays_are_read_only_copies() -> None:
    north = np.ones((2, 2))
    grid = Grid.from_arrays(2, 2, {"time": {"N": north}})
    north[0, 0] = 99.0
    assert grid.edge_costs["N"][0, 0, 0] == 1.0  # exact: the user's number, stored
    with pytest.raises(ValueError, match="read-only"):
        grid.edge_costs["N"][0, 0, 0] = 5.0


def test_a_read_only_view_of_writable_memory_is_copied_too() -> None:
    made = Grid.random(2, 2)
    writable = {direction: costs.copy() for direction, costs in made.edge_costs.items()}
    views = {direction: costs.view() for direction, costs in writable.items()}
    for view in views.values():
        view.flags.writeable = False
    grid = Grid(2, 2, made.objectives, views, made.blocked, made.cell_size_m)
    writable["N"][0, 0, 0] = 99.0
    assert grid.edge_costs["N"][0, 0, 0] == made.edge_costs["N"][0, 0, 0]  # exact: untouched



# ----------------------------------------------------------------------------- grid fields

@pytest.mark.parametrize(("kwargs", "message"), [
    ({"rows": 0}, r"^grid\.rows: must be an integer >= 1, got 0$"),
    ({"cols": 2.5}, r"^grid\.cols: must be an integer >= 1, got 2\.5$"),
    ({"cell_size_m": 0}, r"^grid\.cell_size_m: must be a positive finite number, got 0\.0$"),
    ({"cell_size_m": math.nan}, r"^grid\.cell_size_m: must be a positive finite number, got nan$"),
    ({"cell_size_m": "1"}, r"^grid\.cell_size_m: expected a number, got '1'$"),
    ({"blocked": [3, 40]}, r"^blocked\[1\]: node 40 is not on the 4 x 4 grid \(ids 1\.\.16\)$"),
    ({"blocked": [1.0]}, r"^blocked\[0\]: must be an integer node id, got 1\.0$"),
    ({"blocked": 5}, r"^blocked: must be a list of node ids, got 5$"),
])
def test_from_edges_rejects_bad_grid_fields(kwargs: dict, message: str) -> None:
    args = {"rows": 4, "cols": 4, "edges": {(1, 2): {"d": 1}}} | kwargs
    with pytest.raises(GridError, match=message):
        Grid.from_edges(args.pop("rows"), args.pop("cols"), args.pop("edges"), **args)



# ----------------------------------------------------------------------------- the arrays

def test_direct_construction_checks_array_shapes() -> None:
    with pytest.raises(GridError, match=r"^edge_costs\.N: shape \(2, 2\) must be "):
        Grid(2, 2, ("time",), {"N": np.ones((2, 2))}, np.zeros((2, 2), dtype=bool))


def arrays_of(grid: Grid) -> dict[str, np.ndarray]:
    return {direction: np.array(costs) for direction, costs in grid.edge_costs.items()}


@pytest.mark.parametrize(("change", "message"), [
    (lambda a: a["N"].__setitem__((0, 0, 0), np.nan),
     r"^edge_costs\.N: an edge must be absent \(NaN\) in every objective or none$"),
    (lambda a: a["W"].__setitem__((1, 1, 0), -1.0),
     r"^edge_costs\.W: weights must be finite and >= 0 \(NaN = no edge\)$"),
    (lambda a: a["W"].__setitem__((0, 1, 0), math.inf),
     r"^edge_costs\.W: weights must be finite and >= 0 \(NaN = no edge\)$"),
    (lambda a: a["N"].__setitem__((slice(None), 2, 1), 1.0),
     r"^edge_costs\.N: edges leaving the grid must be NaN$"),
    (lambda a: a["W"].__setitem__((slice(None), 0, 3), 1.0),
     r"^edge_costs\.W: edges leaving the grid must be NaN$"),
    (lambda a: a.__setitem__("Q", a["N"]), r"^edge_costs: unknown directions \['Q'\]$"),
])
def test_direct_construction_checks_the_arrays_as_a_whole(change, message: str) -> None:
    grid = Grid.random(3, 4)
    arrays = arrays_of(grid)
    change(arrays)
    with pytest.raises(GridError, match=message):
        Grid(3, 4, grid.objectives, arrays, grid.blocked)


@pytest.mark.parametrize(("objectives", "message"), [
    ((), r"^objectives: must name at least one objective$"),
    (("time", "time"), r"^objectives: names must be unique, got \('time', 'time'\)$"),
    (("combined",), r"^objectives\.combined: 'combined' is reserved"),
])
def test_direct_construction_checks_the_objectives(objectives: tuple, message: str) -> None:
    with pytest.raises(GridError, match=message):
        Grid(2, 2, objectives, {}, np.zeros((2, 2), dtype=bool))


def test_direct_construction_checks_the_blocked_mask() -> None:
    with pytest.raises(GridError, match=r"^blocked: shape \(3,\) does not match the grid "
                                        r"\(2, 2\)$"):
        Grid(2, 2, ("time",), {}, np.zeros(3, dtype=bool))


@settings(derandomize=True, deadline=None, max_examples=30)
@given(rows=st.integers(1, 5), cols=st.integers(1, 5), moves=st.sampled_from(["NW", "4", "8"]),
       seed=st.integers(0, 1000))
def test_a_grid_is_what_the_checking_constructor_makes_of_its_own_arrays(
        rows: int, cols: int, moves: str, seed: int) -> None:
    grid = Grid.random(rows, cols, moves=moves, seed=seed, blocked=[1], cell_size_m=2.0)
    again = Grid(rows, cols, grid.objectives, dict(reversed(arrays_of(grid).items())),
                 grid.blocked, grid.cell_size_m)
    assert list(again.edge_costs) == list(grid.edge_costs)  # canonical order, whatever was given
    for direction, costs in grid.edge_costs.items():
        # Exact: both hold the same float64 numbers, copied without arithmetic.
        np.testing.assert_array_equal(again.edge_costs[direction], costs)
        np.testing.assert_array_equal(again.travel_costs(direction),
                                      grid.travel_costs(direction))
        assert not again.edge_costs[direction].flags.writeable


# ----------------------------------------------------------------------------- what solvers read

def closed_by_definition(grid: Grid, direction: str) -> np.ndarray:
    """Bool (rows, cols): no edge leaves the node that way, or one of its ends is blocked."""
    drow, dcol = DIRECTIONS[direction]
    closed = np.ones((grid.rows, grid.cols), dtype=bool)
    for r, c in np.ndindex(grid.rows, grid.cols):
        if 0 <= r + drow < grid.rows and 0 <= c + dcol < grid.cols:
            exists = not np.isnan(grid.edge_costs[direction][0, r, c])
            closed[r, c] = not exists or grid.blocked[r, c] or grid.blocked[r + drow, c + dcol]
    return closed


@pytest.mark.parametrize("blocked", [[], [5, 7]])
def test_travel_costs_are_the_weights_and_inf_where_an_edge_cannot_be_travelled(
        blocked: list[int]) -> None:
    grid = Grid.random(3, 4, moves="8", seed=2, blocked=blocked)
    for direction, costs in grid.edge_costs.items():
        closed = closed_by_definition(grid, direction)
        travel = grid.travel_costs(direction)
        assert np.isinf(travel[:, closed]).all()
        np.testing.assert_array_equal(travel[:, ~closed], costs[:, ~closed])  # exact: copied
        weights = np.array([0.5, 2.0])
        scalar = grid.scalar_costs(direction, weights)
        assert np.isinf(scalar[closed]).all()
        # Two products and a sum per entry: within a few ulps of the same sum done by numpy.
        np.testing.assert_allclose(scalar[~closed], weights @ costs[:, ~closed], rtol=4 * EPS)


def test_costs_of_a_direction_without_edges_are_inf() -> None:
    grid = Grid.random(2, 2)
    assert isinstance(grid.edge_costs, Mapping)
    assert "S" not in grid.edge_costs
    assert np.isinf(grid.travel_costs("S")).all()
    assert grid.travel_costs("S").shape == (2, 2, 2)
    assert np.isinf(grid.scalar_costs("S", np.ones(2), slice(0, 1))).all()
