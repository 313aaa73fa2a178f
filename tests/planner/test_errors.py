"""Every planner error carries ``field`` and ``reason``, and reads ``"<field>: <reason>"``."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import planner
from planner import (
    CurveError,
    Grid,
    GridError,
    PlannerError,
    TooManyPathsError,
    UnreachableError,
    make_curve,
    solve,
)


def _raised(call) -> PlannerError:
    with pytest.raises(PlannerError) as caught:
        call()
    return caught.value


RAISED = [
    (lambda: Grid.random(0, 3), GridError, "grid.rows"),
    (lambda: solve(Grid.random(3, 3), "fastest"), PlannerError, "objective"),
    (lambda: solve(Grid.random(3, 3, blocked=[2, 4]), start=1, goal=9), UnreachableError, "goal"),
    (
        lambda: solve(Grid.random(16, 16), method="permutation", max_permutation_paths=10),
        TooManyPathsError,
        "method",
    ),
    (
        lambda: make_curve(np.zeros((3, 2)), kind="spline?", cell_size_m=1.0),
        CurveError,
        "curve.kind",
    ),
]


@pytest.mark.parametrize(("call", "cls", "field"), RAISED, ids=[r[1].__name__ for r in RAISED])
def test_every_planner_error_carries_its_field_and_reason(call, cls, field):
    error = _raised(call)
    assert type(error) is cls
    assert isinstance(error, ValueError)
    assert error.field == field
    assert str(error) == f"{error.field}: {error.reason}"
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is cls
    assert (str(copy), copy.field, copy.reason) == (str(error), error.field, error.reason)


def test_too_many_paths_keeps_its_count_and_limit_through_pickling():
    error = TooManyPathsError("method", "too many", count=12, limit=10)
    copy = pickle.loads(pickle.dumps(error))
    assert (copy.field, copy.reason, copy.count, copy.limit) == ("method", "too many", 12, 10)


def test_the_tree_is_as_drawn():
    for cls in (GridError, UnreachableError, TooManyPathsError, CurveError):
        assert cls.__mro__[1] is PlannerError
        assert cls.__name__ in planner.errors.__doc__
    assert issubclass(PlannerError, ValueError)
