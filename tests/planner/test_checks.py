"""The planner's input checks (planner.checks): one message per check, whoever meets it first."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from planner import CurveError, Grid, GridError, PlannerError, make_curve, rank_by_curvature
from planner.checks import (
    as_parameters,
    as_points,
    check_cell_size,
    check_integer,
    check_positive,
    check_weight,
    is_integer,
    is_number,
)

PATH = [[0.0, 0.0], [0.0, 1.0], [-1.0, 1.0]]


@pytest.mark.parametrize(("value", "integer", "number"), [
    (3, True, True), (np.int64(3), True, True), (np.uint8(0), True, True),
    (2.5, False, True), (np.float32(2.5), False, True), (Fraction(1, 3), False, True),
    (True, False, False), (np.bool_(True), False, False), ("3", False, False),
    (None, False, False), (1j, False, False), (np.complex128(1), False, False),
])
def test_integers_and_numbers_are_recognised_whatever_their_type_bools_never(
        value: object, integer: bool, number: bool) -> None:
    assert is_integer(value) is integer
    assert is_number(value) is number


@pytest.mark.parametrize(("value", "message"), [
    (0, "must be an integer >= 1, got 0"),
    (1.0, "must be an integer >= 1, got 1.0"),
    (False, "must be an integer >= 1, got False"),
    ("2", "must be an integer >= 1, got '2'"),
])
def test_check_integer_names_the_field_and_the_bound(value: object, message: str) -> None:
    with pytest.raises(PlannerError) as info:
        check_integer("tie_cap", value, 1)
    assert (info.value.field, info.value.reason) == ("tie_cap", message)
    assert check_integer("tie_cap", np.int32(7), 1) == 7


@pytest.mark.parametrize(("value", "message"), [
    (0, "must be a positive finite number, got 0.0"),
    (-1.5, "must be a positive finite number, got -1.5"),
    (math.nan, "must be a positive finite number, got nan"),
    (math.inf, "must be a positive finite number, got inf"),
    ("1", "expected a number, got '1'"),
    (True, "expected a number, got True"),
    (None, "expected a number, got None"),
    (1j, "expected a number, got 1j"),
])
def test_check_positive_says_why_a_value_is_refused(value: object, message: str) -> None:
    with pytest.raises(CurveError) as info:
        check_positive("waypoints.spacing_m", value)
    assert info.value.reason == message
    assert check_positive("waypoints.spacing_m", np.float32(0.5)) == 0.5


@pytest.mark.parametrize("cell", [0, -1, math.nan, "10", True, None])
def test_grid_and_curves_refuse_a_cell_size_with_one_message_each_in_its_own_type(
        cell: object) -> None:
    with pytest.raises(CurveError) as expected:
        check_cell_size(cell)
    calls = {
        GridError: [lambda: Grid.random(2, 2, cell_size_m=cell),
                    lambda: Grid.from_edges(2, 2, [(1, 2, {"d": 1})], cell_size_m=cell),
                    lambda: Grid.from_arrays(2, 2, {"d": {"W": np.ones((2, 2))}}, cell_size_m=cell),
                    lambda: Grid(2, 2, ("d",), {}, np.zeros((2, 2), dtype=bool), cell)],
        CurveError: [lambda: make_curve(PATH, "piecewise", cell_size_m=cell),
                     lambda: make_curve(PATH, "bezier", cell_size_m=cell),
                     lambda: rank_by_curvature([PATH], cell_size_m=cell)],
    }
    for error, refusals in calls.items():
        for refuse in refusals:
            with pytest.raises(error) as info:
                refuse()
            assert type(info.value) is error
            assert str(info.value) == str(expected.value)


@pytest.mark.parametrize(("value", "message"), [
    (-1, "must be finite and >= 0, got -1"),
    (math.nan, "must be finite and >= 0, got nan"),
    (-math.inf, "must be finite and >= 0, got -inf"),
    ("1", "must be a number, got '1'"),
    (False, "must be a number, got False"),
])
def test_check_weight_refuses_what_no_edge_may_weigh(value: object, message: str) -> None:
    with pytest.raises(GridError, match=f"^weights.edges\\[0\\].cost.time: {message}$"):
        check_weight("weights.edges[0].cost.time", value, GridError)
    assert check_weight("w", np.float32(0.25)) == 0.25
    assert type(check_weight("w", 3)) is float


def test_points_are_copied_read_only_and_checked() -> None:
    given = np.array([[0, 0], [1, 2]])
    points = as_points(given)
    given[0, 0] = 7
    assert points.dtype == np.float64
    assert not points.flags.writeable
    assert points.tolist() == [[0.0, 0.0], [1.0, 2.0]]  # exact: copied integers
    with pytest.raises(CurveError, match=r"^path\.nodes: coordinates must be finite, row 1 is "
                                         r"\[1\.0, nan\]$"):
        as_points([[0, 0], [1, math.nan]], "path.nodes")
    with pytest.raises(CurveError, match=r"^curve: needs at least 2 control points, got 1$"):
        as_points([[0, 0]])
    with pytest.raises(CurveError, match=r"^curve\.control_points: expected an array of shape "):
        as_points([[0, 0, 0, 0], [1, 1, 1, 1]])


def test_parameters_lie_in_the_unit_interval() -> None:
    assert as_parameters(0.5).tolist() == [0.5]
    for bad in (-0.1, 1.1, math.nan):
        with pytest.raises(CurveError, match=r"^t: curve parameters must lie in \[0, 1\]$"):
            as_parameters([0.5, bad])
    with pytest.raises(CurveError, match=r"^t: expected a scalar or a 1-D array"):
        as_parameters([[0.5]])
