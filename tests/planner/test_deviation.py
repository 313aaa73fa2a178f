"""How far a curve strays from a polyline: exact distances, and their maximum along the curve,
against a brute-force oracle that shares no code with planner.deviation."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from planner.bezier import BezierCurve
from planner.curve import make_curve
from planner.deviation import DEVIATION_SAMPLES_PER_SEGMENT, PolylineDistance, max_deviation
from planner.errors import CurveError

from .conftest import monotone_path, nodes_of


def distance_to_polyline(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Oracle: every point against every segment, one segment at a time, by projection."""
    nearest = np.full(len(points), np.inf)
    for a, b in itertools.pairwise(polyline):
        ab = b - a
        squared = float(ab @ ab)
        u = np.zeros(len(points)) if squared == 0 else np.clip((points - a) @ ab / squared, 0, 1)
        nearest = np.minimum(nearest, np.linalg.norm(points - a - u[:, None] * ab, axis=1))
    return nearest


def brute_force_deviation(curve, polyline: np.ndarray, samples: int = 20_001) -> float:
    """Oracle: the curve sampled at ``samples`` even parameters (and its breakpoints), then each
    of the 40 worst local maxima polished by a bounded scalar search on its bracket."""
    t = np.unique(np.concatenate([np.linspace(0.0, 1.0, samples), curve.breakpoints]))
    d = distance_to_polyline(curve.evaluate(t), polyline)
    padded = np.concatenate([[-np.inf], d, [-np.inf]])
    peaks = np.flatnonzero((d >= padded[:-2]) & (d >= padded[2:]))
    worst = float(d.max())
    for i in peaks[np.argsort(d[peaks])[::-1][:40]]:
        lo, hi = t[max(i - 1, 0)], t[min(i + 1, t.size - 1)]
        found = minimize_scalar(
            lambda s: -distance_to_polyline(curve.evaluate([s]), polyline)[0],
            bounds=(lo, hi), method="bounded", options={"xatol": 1e-14},
        )
        worst = max(worst, -float(found.fun))
    return worst


def sample_spacing(polyline: np.ndarray) -> float:
    """max_deviation's sample spacing along the curve: the median leg over the samples per leg."""
    legs = np.linalg.norm(np.diff(polyline, axis=0), axis=1)
    return float(np.median(legs)) / DEVIATION_SAMPLES_PER_SEGMENT


RNG = np.random.default_rng(2024)
WANDER = np.cumsum(RNG.normal(size=(30, 2)), axis=0)
PATH_3D = np.column_stack([monotone_path(12, seed=3), RNG.uniform(0.0, 2.0, 13)])
CASES = {
    # name: (curve, polyline)
    "the paper's 7-node Bézier": (make_curve(nodes_of("NNWWNW"), cell_size_m=1.0),
                                 nodes_of("NNWWNW")),
    "a 40-edge Bézier": (BezierCurve(monotone_path(40, seed=1)), monotone_path(40, seed=1)),
    "a piecewise curve of every move": (
        make_curve(nodes_of("NNWNWWNENNWSW" * 4), "piecewise", cell_size_m=1.0),
        nodes_of("NNWNWWNENNWSW" * 4),
    ),
    "a 3D Bézier": (BezierCurve(PATH_3D), PATH_3D),
    "a Bézier against another polyline": (BezierCurve(WANDER[::3] + 0.3), WANDER),
}


class TestMaxDeviation:
    @pytest.mark.parametrize("name", list(CASES))
    def test_agrees_with_a_brute_force_oracle_within_its_documented_bound(self, name: str) -> None:
        curve, polyline = CASES[name]
        got = max_deviation(curve, polyline)
        truth = brute_force_deviation(curve, polyline)
        # Every figure is an exact distance at some t: never above the true maximum.
        assert got <= truth + 1e-12
        # A refined peak is under-reported by at most about a thousandth of a sample spacing.
        assert got >= truth - 1e-3 * sample_spacing(polyline)

    def test_the_method_and_the_function_agree(self) -> None:
        curve, polyline = CASES["a 40-edge Bézier"]
        assert curve.max_deviation(polyline) == max_deviation(curve, polyline)

    def test_a_parabola_strays_half_its_height_at_its_vertex(self) -> None:
        # z(t) = (2t, 2t(1 - t)): farthest from the chord at t = 1/2, by 1/2. The peak is smooth
        # and no sample lands on it: refinement finds it to ~1e-7 of the sample spacing.
        chord = np.array([[0.0, 0.0], [2.0, 0.0]])
        got = max_deviation(BezierCurve([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]), chord)
        assert 0.5 - 1e-7 * sample_spacing(chord) <= got <= 0.5

    def test_a_line_beside_a_parallel_polyline_is_its_offset_away(self) -> None:
        line = BezierCurve([[0.0, 0.0], [10.0, 0.0]])
        assert max_deviation(line, [[-1.0, 1.0], [11.0, 1.0]]) == pytest.approx(1.0, abs=1e-15)

    def test_a_polyline_of_one_repeated_node_measures_from_that_point(self) -> None:
        # Every leg has zero length: the samples follow the curve's length instead.
        line = BezierCurve([[0.0, 0.0], [3.0, 4.0]])
        assert max_deviation(line, [[0.0, 0.0], [0.0, 0.0]]) == 5.0  # exact: at the end, t = 1

    def test_a_curve_on_its_own_straight_path_does_not_stray(self) -> None:
        nodes = np.array([[0.0, 0.0], [0.0, 2.0], [0.0, 5.0]])
        assert max_deviation(BezierCurve(nodes), nodes) < 1e-15

    def test_the_callers_polyline_is_not_changed(self) -> None:
        curve, polyline = CASES["a Bézier against another polyline"]
        before = polyline.copy()
        max_deviation(curve, polyline)
        np.testing.assert_array_equal(polyline, before)

    @pytest.mark.parametrize(
        ("polyline", "message"),
        [
            ([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], "path.nodes: has 3 coordinates, the curve has 2"),
            ([0.0, 1.0, 2.0], "path.nodes: expected an array of shape (n, 2) or (n, 3), got "
                              "shape (3,)"),
            ([[0.0, 0.0], [np.nan, 1.0]], "path.nodes: coordinates must be finite, row 1 is "
                                          "[nan, 1.0]"),
            ("path", "path.nodes: expected numbers, got str"),
        ],
    )
    def test_a_bad_polyline_is_refused_naming_the_field(self, polyline, message: str) -> None:
        curve = BezierCurve([[0.0, 0.0], [1.0, 1.0]])
        with pytest.raises(CurveError) as info:
            max_deviation(curve, polyline)
        assert str(info.value) == message
        assert info.value.field == "path.nodes"


class TestPolylineDistance:
    def test_the_tree_path_is_exact_on_legs_of_wildly_different_lengths(self) -> None:
        # Enough pairs for the k-d tree, legs from 1e-3 to 1e3 long (cut into pieces of the
        # median length, at most a 64th of the longest), repeated nodes, and points far away
        # whose nearest piece is not among the nearest midpoints.
        rng = np.random.default_rng(7)
        steps = rng.normal(size=(400, 2)) * 10.0 ** rng.uniform(-3, 3, (400, 1))
        polyline = np.cumsum(np.insert(steps, [50, 51, 200], 0.0, axis=0), axis=0)
        low, high = polyline.min(axis=0), polyline.max(axis=0)
        points = rng.uniform(low - (high - low), high + (high - low), (300, 2))
        assert len(points) * (len(polyline) - 1) > PolylineDistance.BRUTE_FORCE_PAIRS
        np.testing.assert_allclose(
            PolylineDistance(polyline)(points), distance_to_polyline(points, polyline),
            rtol=1e-12, atol=1e-12 * float(np.abs(polyline).max()),
        )

    def test_a_single_leg_is_one_piece_for_the_tree(self) -> None:
        rng = np.random.default_rng(8)
        polyline = np.array([[0.0, 0.0], [5.0, 0.0]])
        points = rng.uniform(-3.0, 8.0, (PolylineDistance.BRUTE_FORCE_PAIRS + 1, 2))
        np.testing.assert_allclose(
            PolylineDistance(polyline)(points), distance_to_polyline(points, polyline),
            rtol=1e-15, atol=1e-15,
        )

    @pytest.mark.parametrize("nodes", [3, 400])  # every pair measured; then the tree
    def test_a_polyline_that_never_moves_is_a_point(self, nodes: int) -> None:
        points = np.random.default_rng(9).normal(size=(300, 3))
        distance = PolylineDistance(np.ones((nodes, 3)))(points)
        np.testing.assert_allclose(distance, np.linalg.norm(points - 1.0, axis=1), rtol=1e-15)

    @pytest.mark.parametrize("nodes", [10, 400])  # every pair measured; then the tree
    def test_points_on_the_polyline_are_at_distance_zero(self, nodes: int) -> None:
        polyline = np.cumsum(np.random.default_rng(nodes).normal(size=(nodes, 2)), axis=0)
        on = np.concatenate([polyline, 0.5 * (polyline[:-1] + polyline[1:])])
        assert PolylineDistance(polyline)(on).max() < 1e-12
