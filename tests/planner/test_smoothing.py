"""The piecewise curve: close to the planned path at any length, smooth, exact at the ends."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar
from scipy.spatial import cKDTree

from planner.bezier import BezierCurve
from planner.curve import CurveError, make_curve
from planner.deviation import PolylineDistance
from planner.smoothing import PiecewiseCurve

from .conftest import EPS, STEPS_4, STEPS_8, monotone_moves, monotone_path, nodes_of

OPPOSITE = {"N": "S", "S": "N", "W": "E", "E": "W", "NW": "SE", "SE": "NW", "NE": "SW", "SW": "NE"}


def walk_moves(edges: int, seed: int, moves: tuple[str, ...]) -> list[str]:
    """A random walk that never steps straight back (a planned path never does), with runs."""
    rng = np.random.default_rng(seed)
    walk = [str(rng.choice(moves))]
    while len(walk) < edges:
        choices = [m for m in moves if m != OPPOSITE[walk[-1]]]
        move = walk[-1] if rng.random() < 0.4 else str(rng.choice(choices))
        walk.append(move)
    return walk


def dense_deviation(curve, nodes: np.ndarray, per_segment: int = 40) -> tuple[float, float]:
    """Oracle: the curve densely sampled, the polyline as points every 1/1000 of a segment;
    returns the largest distance and its resolution (half the point spacing)."""
    breaks = curve.breakpoints
    u = np.linspace(0.0, 1.0, per_segment, endpoint=False)
    t = np.append((breaks[:-1, None] + np.diff(breaks)[:, None] * u).ravel(), 1.0)
    fractions = np.linspace(0.0, 1.0, 1001)
    polyline = (nodes[:-1, None, :] + (nodes[1:] - nodes[:-1])[:, None, :] * fractions[:, None])
    distance, _ = cKDTree(polyline.reshape(-1, nodes.shape[1])).query(curve.evaluate(t))
    step = np.linalg.norm(np.diff(nodes, axis=0), axis=1).max() / 1000
    return float(distance.max()), step / 2


PATHS = {
    "monotone 1200": (lambda: monotone_moves(1200, seed=1), STEPS_4),
    "4 moves 1500": (lambda: walk_moves(1500, seed=2, moves=("N", "S", "W", "E")), STEPS_4),
    "8 moves 1100": (lambda: walk_moves(1100, seed=3, moves=tuple(STEPS_8)), STEPS_8),
}


class TestCloseToThePath:
    @pytest.mark.parametrize("name", list(PATHS))
    @pytest.mark.parametrize("cell", [1.0, 7.5])
    def test_within_a_fifth_of_a_cell_on_long_paths(self, name: str, cell: float) -> None:
        make_moves, steps = PATHS[name]
        nodes = nodes_of(make_moves(), cell, steps)
        curve = make_curve(nodes, "piecewise", cell_size_m=cell)
        deviation = curve.max_deviation(nodes)
        assert deviation <= 0.2 * cell
        oracle, resolution = dense_deviation(curve, nodes)
        assert deviation == pytest.approx(oracle, abs=resolution + 1e-9 * cell)

    def test_a_single_bezier_drifts_away_as_the_path_grows(self) -> None:
        drift = []
        for edges in (10, 100, 1000):
            nodes = monotone_path(edges, seed=edges)
            bezier = make_curve(nodes, "bezier", cell_size_m=1.0)
            deviation = bezier.max_deviation(nodes)
            oracle, resolution = dense_deviation(bezier, nodes, per_segment=4)
            assert deviation >= oracle - resolution - 1e-9
            drift.append(deviation)
            assert make_curve(nodes, "piecewise", cell_size_m=1.0).max_deviation(nodes) <= 0.2
        assert drift[0] < drift[1] < drift[2]
        assert drift[2] > 1.5  # cells: the trade the piecewise kind avoids

    @pytest.mark.parametrize("dimension", [2, 3])
    def test_distance_to_a_long_polyline_is_exact(self, dimension: int) -> None:
        # Against every segment, one point at a time: the k-d tree must never miss the nearest.
        rng = np.random.default_rng(dimension)
        polyline = np.cumsum(rng.normal(size=(3000, dimension)), axis=0)
        points = rng.uniform(polyline.min(axis=0), polyline.max(axis=0), (200, dimension))
        a, b = polyline[:-1], polyline[1:]
        expected = []
        for q in points:
            ab = b - a
            u = np.clip(np.einsum("kd,kd->k", q - a, ab) / np.einsum("kd,kd->k", ab, ab), 0, 1)
            expected.append(np.linalg.norm(a + u[:, None] * ab - q, axis=1).min())
        np.testing.assert_allclose(PolylineDistance(polyline)(points), expected, rtol=1e-12)

    @pytest.mark.parametrize("dimension", [2, 3])
    def test_distance_to_a_short_polyline_is_exact(self, dimension: int) -> None:
        # Few pairs: every (point, segment) pair is measured at once, a repeated node (a
        # segment of zero length) included; against one point at a time with scipy.
        rng = np.random.default_rng(10 + dimension)
        polyline = np.cumsum(rng.normal(size=(8, dimension)), axis=0)
        polyline = np.insert(polyline, 3, polyline[3], axis=0)
        points = np.concatenate([
            rng.uniform(polyline.min(axis=0) - 1, polyline.max(axis=0) + 1, (120, dimension)),
            polyline,  # on the polyline: distance 0
        ])
        assert len(points) * (len(polyline) - 1) <= PolylineDistance.BRUTE_FORCE_PAIRS
        expected = []
        for q in points:
            nearest = np.inf
            for a, b in itertools.pairwise(polyline):
                offset = minimize_scalar(
                    lambda u, a=a, b=b, q=q: float(np.sum((a + u * (b - a) - q) ** 2)),
                    bounds=(0.0, 1.0), method="bounded", options={"xatol": 1e-12},
                )
                ends = min(np.linalg.norm(a - q), np.linalg.norm(b - q))
                nearest = min(nearest, ends, float(np.sqrt(offset.fun)))
            expected.append(nearest)
        np.testing.assert_allclose(
            PolylineDistance(polyline)(points), expected, rtol=1e-9, atol=1e-9
        )

    def test_deviation_of_a_curve_on_its_own_polyline_is_zero(self) -> None:
        nodes = np.array([[0.0, 0.0], [0.0, 3.0], [0.0, 7.0]])
        assert make_curve(nodes, "piecewise", cell_size_m=1.0).max_deviation(nodes) < 1e-15


class TestSmoothness:
    @pytest.mark.parametrize("name", list(PATHS))
    def test_joints_are_continuous_in_position_tangent_and_curvature(self, name: str) -> None:
        make_moves, steps = PATHS[name]
        curve = make_curve(nodes_of(make_moves(), 1.0, steps), "piecewise", cell_size_m=1.0)
        segments = curve.control_points
        # Exact: PiecewiseCurve.through makes each joint one point, "so the curve is exactly
        # continuous".
        np.testing.assert_array_equal(segments[1:, 0], segments[:-1, -1])
        outgoing = segments[1:, 1] - segments[1:, 0]
        incoming = segments[:-1, -1] - segments[:-1, -2]
        unit = lambda v: v / np.linalg.norm(v, axis=1, keepdims=True)  # noqa: E731
        np.testing.assert_allclose(unit(outgoing), unit(incoming), atol=1e-12)  # G1
        # G2: each segment as its own Bézier, curvature at its end and at the next one's start.
        ends = np.array([BezierCurve(s).curvature(1.0)[0] for s in segments[:-1]])
        starts = np.array([BezierCurve(s).curvature(0.0)[0] for s in segments[1:]])
        np.testing.assert_allclose(ends, starts, atol=1e-9)

    def test_straight_runs_have_zero_curvature_and_meet_corners_at_zero(self) -> None:
        curve = make_curve(nodes_of(list("NNNNWWWW"), 2.0, STEPS_4), "piecewise", cell_size_m=2.0)
        kappa = curve.curvature(np.linspace(0.0, 1.0, 2001))
        assert np.count_nonzero(np.abs(kappa) < 1e-12) > 1000
        # The ends lie on straight runs: 0 up to rounding, a few dozen ulps of the corner's
        # scale (its curvature peaks near 2.5 / cell, ~1 / m here).
        assert kappa[0] == pytest.approx(0.0, abs=64 * EPS)
        assert kappa[-1] == pytest.approx(0.0, abs=64 * EPS)
        assert np.all(kappa >= -1e-12)  # N then W: one left turn

    def test_parameter_runs_in_proportion_to_length(self) -> None:
        curve = make_curve(nodes_of(list("NNNW"), 1.0, STEPS_4), "piecewise", cell_size_m=1.0)
        knots = curve.breakpoints
        lengths = [BezierCurve(s).length for s in curve.control_points]
        np.testing.assert_allclose(np.diff(knots), np.array(lengths) / sum(lengths), rtol=1e-12)


class TestShape:
    @pytest.mark.parametrize("name", list(PATHS))
    def test_start_and_goal_are_met_exactly(self, name: str) -> None:
        make_moves, steps = PATHS[name]
        nodes = nodes_of(make_moves(), 3.0, steps)
        ends = make_curve(nodes, "piecewise", cell_size_m=3.0).evaluate([0.0, 1.0])
        # Exact: the piecewise curve "meets the start and goal exactly" (planner.smoothing).
        assert np.array_equal(ends[0], nodes[0])
        assert np.array_equal(ends[1], nodes[-1])

    def test_collinear_nodes_are_no_corners(self) -> None:
        # N N N W: one corner, so a run, the corner's two halves, a run.
        curve = make_curve(nodes_of(list("NNNW"), 1.0, STEPS_4), "piecewise", cell_size_m=1.0)
        assert len(curve.control_points) == 4

    def test_repeated_nodes_are_dropped(self) -> None:
        nodes = np.array([[0.0, 0.0], [0.0, 1.0], [0.0, 1.0], [-1.0, 1.0]])
        curve = make_curve(nodes, "piecewise", cell_size_m=1.0)
        assert len(curve.control_points) == 4
        assert curve.max_deviation(nodes) <= 0.2

    def test_zigzag_corners_share_each_leg(self) -> None:
        nodes = nodes_of(list("NWNWNW"), 1.0, STEPS_4)
        curve = make_curve(nodes, "piecewise", cell_size_m=1.0)
        assert len(curve.control_points) == 2 * 5 + 2  # five corners, runs only at the ends
        assert curve.max_deviation(nodes) <= 0.2

    def test_three_dimensional_paths_are_rounded_in_the_plane_of_each_corner(self) -> None:
        nodes = np.c_[nodes_of(list("NNWWNW"), 1.0, STEPS_4), np.linspace(0.0, 6.0, 7)]
        curve = make_curve(nodes, "piecewise", cell_size_m=1.0)
        assert curve.dimension == 3
        assert curve.max_deviation(nodes) <= 0.2
        assert np.array_equal(curve.evaluate([1.0])[0], nodes[-1])  # exact: meets the goal exactly
        assert np.all(curve.curvature(np.linspace(0, 1, 101)) >= 0)

    def test_caller_nodes_are_not_mutated(self) -> None:
        nodes = nodes_of(list("NWWN"), 1.0, STEPS_4)
        before = nodes.copy()
        make_curve(nodes, "piecewise", cell_size_m=1.0).sample(count=5)
        assert np.array_equal(nodes, before)  # exact: a copy, compared with no arithmetic


class TestBadInput:
    def test_a_path_that_turns_back_is_refused(self) -> None:
        nodes = np.array([[0.0, 0.0], [0.0, 2.0], [0.0, 1.0]])
        with pytest.raises(CurveError, match=r"^path\.nodes: the path turns back on itself"):
            make_curve(nodes, "piecewise", cell_size_m=1.0)

    def test_a_path_without_length_is_refused(self) -> None:
        with pytest.raises(CurveError, match=r"^path\.nodes: the path has no length"):
            make_curve([[1.0, 1.0], [1.0, 1.0]], "piecewise", cell_size_m=1.0)

    @pytest.mark.parametrize(
        ("kwargs", "message"),
        [
            ({"kind": "spline"}, "curve.kind: unknown kind 'spline'; expected one of"),
            ({"cell_size_m": 0.0}, "grid.cell_size_m: must be a positive finite number, got 0.0"),
            ({"cell_size_m": np.nan}, "grid.cell_size_m: must be a positive finite number"),
            ({"cell_size_m": "wide"}, "grid.cell_size_m: expected a number, got 'wide'"),
        ],
    )
    def test_factory_refuses_bad_kind_and_cell_size(self, kwargs: dict, message: str) -> None:
        kind, cell = kwargs.get("kind", "piecewise"), kwargs.get("cell_size_m", 1.0)
        with pytest.raises(CurveError) as info:
            make_curve([[0.0, 0.0], [0.0, 1.0]], kind, cell_size_m=cell)
        assert str(info.value).startswith(message)

    def test_too_few_nodes(self) -> None:
        with pytest.raises(CurveError, match=r"^curve: needs at least 2 control points, got 1$"):
            make_curve([[0.0, 0.0]], "piecewise", cell_size_m=1.0)

    def test_segments_must_be_cubic(self) -> None:
        with pytest.raises(CurveError, match=r"^curve\.control_points: expected segments of shape"):
            PiecewiseCurve(np.zeros((2, 3, 2)))


#: The 26 moves of the voxel lattice as (d_east, d_north, d_up) in cells and layers.
DELTAS_26 = [d for d in itertools.product((-1, 0, 1), repeat=3) if any(d)]


@st.composite
def staircases_3d(draw: st.DrawFn) -> tuple[np.ndarray, float]:
    """A 3-D lattice path of up to 40 of the 26 moves that never steps straight back, runs of
    one move included, with its cell size; layers 0.3 to 3 cells high."""
    cell = draw(st.floats(0.5, 20.0))
    layer = cell * draw(st.floats(0.3, 3.0))
    moves = [draw(st.sampled_from(DELTAS_26))]
    for _ in range(draw(st.integers(1, 39))):
        repeat = draw(st.booleans())
        back = tuple(-v for v in moves[-1])
        moves.append(moves[-1] if repeat else draw(
            st.sampled_from([d for d in DELTAS_26 if d != back])))
    steps = np.array(moves, dtype=float) * [cell, cell, layer]
    return np.cumsum(np.vstack([np.zeros(3), steps]), axis=0), cell


@settings(derandomize=True, deadline=None, max_examples=60)
@given(staircases_3d())
def test_in_space_the_curve_keeps_within_a_fifth_of_a_cell_of_the_path(case) -> None:
    nodes, cell = case
    curve = make_curve(nodes, "piecewise", cell_size_m=cell)
    deviation = curve.max_deviation(nodes)  # measured in 3-D: east, north and up
    assert deviation <= 0.2 * cell
    oracle, resolution = dense_deviation(curve, nodes)
    assert deviation == pytest.approx(oracle, abs=resolution + 1e-9 * cell)
    ends = curve.evaluate([0.0, 1.0])
    assert np.array_equal(ends, nodes[[0, -1]])  # exact: start and goal are control points
