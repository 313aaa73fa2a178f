"""A piecewise curve of a grid path is a few corner shapes repeated thousands of times: each
shape is analysed once and laid along its copies. The oracle is the same segments analysed one
by one (a curve built from the control points alone knows no copies): every figure a plan
reports must come out the same, wherever on the map the path lies."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.chebyshev import approximate
from planner.curvature import summarize_curvature
from planner.smoothing import PiecewiseCurve

from .conftest import STEPS_4, STEPS_8, monotone_moves, nodes_of
from .test_smoothing import staircases_3d, walk_moves

#: Figures of one curve against those of the same segments analysed one by one: both are
#: accurate to ~1e-13 relative; they differ by the rounding of where each copy lies.
RTOL = 1e-9


def analysed_one_by_one(nodes: np.ndarray, cell: float) -> PiecewiseCurve:
    """The oracle: the path's curve at the origin rebuilt from its control points alone, where
    only segments that round alike are one shape."""
    return PiecewiseCurve(PiecewiseCurve.through(nodes, cell_size_m=cell).control_points)


def assert_same_numbers(got: object, expected: object) -> None:
    """Every field of two summaries alike: counts exactly, figures within :data:`RTOL`. Where a
    steepest climb or descent is reached (``*_at_m``) is left out: reached at several places,
    any of them is right."""
    for field in dataclasses.fields(got):
        name = field.name
        value, wanted = getattr(got, name), getattr(expected, name)
        if name == "space" or name.endswith("_at_m"):
            continue
        if isinstance(value, int):
            assert value == wanted, name
        else:
            assert value == pytest.approx(wanted, rel=RTOL, abs=1e-9, nan_ok=True), name


def assert_same_figures(curve: PiecewiseCurve, oracle: PiecewiseCurve) -> None:
    summary, expected = summarize_curvature(curve), summarize_curvature(oracle)
    assert_same_numbers(summary, expected)
    assert (summary.space is None) == (expected.space is None)
    if summary.space is not None:
        assert_same_numbers(summary.space, expected.space)
    assert curve.length == pytest.approx(oracle.length, rel=RTOL)
    t = np.random.default_rng(0).random(200)
    assert np.allclose(curve.arc_length_table.arc_length(t),
                       oracle.arc_length_table.arc_length(t), rtol=0, atol=RTOL * oracle.length)
    s = np.linspace(0.0, oracle.length, 97)
    assert np.allclose(curve.arc_length_table.parameters(s),
                       oracle.arc_length_table.parameters(s), rtol=0, atol=RTOL)


@settings(derandomize=True, deadline=None, max_examples=40)
@given(
    edges=st.integers(2, 400),
    seed=st.integers(0, 10_000),
    moves=st.sampled_from(["monotone", "4", "8"]),
    cell=st.sampled_from([1.0, 5.0, 7.3]),
    far=st.sampled_from([0.0, 3_000.0, 1e6]),
)
def test_a_grid_path_analysed_by_shape_reports_what_its_segments_report_one_by_one(
    edges: int, seed: int, moves: str, cell: float, far: float
) -> None:
    if moves == "monotone":
        nodes = nodes_of(monotone_moves(edges, seed), cell, STEPS_4)
    else:
        steps = STEPS_4 if moves == "4" else STEPS_8
        nodes = nodes_of(walk_moves(edges, seed, tuple(steps)), cell, steps)
    # Far from the origin the copies' coordinates round differently: still one shape, and
    # the figures of the path at the origin.
    curve = PiecewiseCurve.through(nodes + far, cell_size_m=cell)
    assert_same_figures(curve, analysed_one_by_one(nodes, cell))


@settings(derandomize=True, deadline=None, max_examples=30)
@given(staircases_3d())
def test_in_space_too(case) -> None:
    nodes, cell = case
    curve = PiecewiseCurve.through(nodes, cell_size_m=cell)
    assert_same_figures(curve, analysed_one_by_one(nodes, cell))


def test_a_long_grid_path_has_few_shapes_and_copies_are_translations() -> None:
    nodes = nodes_of(monotone_moves(4000, seed=5), 5.0, STEPS_4) + np.array([2_500.0, -7_000.0])
    curve = PiecewiseCurve.through(nodes, cell_size_m=5.0)
    segments = curve.control_points
    assert len(segments) > 5_000
    # Right-angle corners of two sizes, both halves, both turns, and runs of a few lengths.
    assert len(np.unique(curve.shapes)) < 60
    local = segments - segments[:, :1]
    for label in np.unique(curve.shapes):
        copies = local[curve.shapes == label]
        assert np.abs(copies - copies[0]).max() <= 1e-9


def test_segments_of_different_shapes_are_never_one() -> None:
    # An L turn of legs 3 and 1 cells against 1 and 3: mirror-like, not translated copies.
    nodes = nodes_of("NNNWNWWW", 1.0, STEPS_4)
    curve = PiecewiseCurve.through(nodes, cell_size_m=1.0)
    local = curve.control_points - curve.control_points[:, :1]
    for a in range(len(local)):
        for b in range(len(local)):
            same = np.abs(local[a] - local[b]).max() <= 1e-12
            assert (curve.shapes[a] == curve.shapes[b]) == same


def test_pieces_laid_along_copies_are_the_function_on_each_copy() -> None:
    # A function of period 1/4: the intervals [0, 1/4), [1/4, 1/2), ... are copies of one.
    def function(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        values = np.stack([np.sin(8 * np.pi * t) + 2.0, 1.0 / (1.2 - np.cos(8 * np.pi * t))], 1)
        return values, np.full_like(values, 1e-15)

    breaks = np.linspace(0.0, 1.0, 5)
    shared = approximate(function, breaks, np.zeros(4, dtype=int))
    alone = approximate(function, breaks)
    assert len(shared.coefficients) < len(alone.coefficients)  # resolved once, not four times
    t = np.random.default_rng(1).random(500)
    for component in (0, 1):
        exact = function(t)[0][:, component]
        assert np.allclose(shared.evaluate(t, component), exact, rtol=0, atol=1e-12)
        assert np.allclose(alone.evaluate(t, component), exact, rtol=0, atol=1e-12)
    assert np.allclose(shared.integrals().sum(axis=0), alone.integrals().sum(axis=0),
                       rtol=1e-13, atol=0)


@pytest.mark.parametrize("intervals", [2, 3, 8])
def test_a_shape_split_into_pieces_is_laid_along_every_copy(intervals: int) -> None:
    # Sharp once a period, where the Chebyshev pieces must split to resolve it.
    def function(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        values = (1.0 / (1.02 - np.cos(2 * np.pi * intervals * t)))[:, None]
        return values, np.full_like(values, 1e-13)

    breaks = np.linspace(0.0, 1.0, intervals + 1)
    shared = approximate(function, breaks, np.zeros(intervals, dtype=int))
    pieces_of_one = len(shared.coefficients)
    assert pieces_of_one > 2
    assert len(shared.rows) == intervals * pieces_of_one
    t = np.random.default_rng(2).random(2000)
    exact = function(t)[0][:, 0]
    assert np.allclose(shared.evaluate(t, 0), exact, rtol=1e-11, atol=0)
    # What the plan reads of the pieces: their integrals, over the whole of [0, 1].
    integral = 2 * np.pi / np.sqrt(1.02**2 - 1)  # of 1 / (a - cos) over a period, times periods
    assert shared.integrals().sum() * 2 * np.pi == pytest.approx(integral, rel=1e-11)


def test_shapes_name_every_segment() -> None:
    segments = PiecewiseCurve.through(nodes_of("NNW", 1.0, STEPS_4), cell_size_m=1.0)
    with pytest.raises(ValueError, match="expected the shape of the segments"):
        PiecewiseCurve(segments.control_points, shapes=segments.control_points[:1])
