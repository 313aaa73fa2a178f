"""Arc length and waypoints, against scipy's adaptive quadrature."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate

from planner.arclength import DEFAULT_MAX_WAYPOINTS, NEWTON_RTOL, sample_by_arclength
from planner.bezier import BezierCurve
from planner.chebyshev import CHEBYSHEV_RTOL
from planner.curve import CurveError, make_curve

from .conftest import monotone_path

KINDS = ["bezier", "piecewise"]
#: What planner.arclength promises of arc positions, and of the parameters and points found
#: from them, as a fraction of the curve's length: its speed fit is accepted at CHEBYSHEV_RTOL
#: and Newton stops at NEWTON_RTOL (1e-13 each, ~450 ulps); a misplaced waypoint is off by more.
ARC_RTOL = CHEBYSHEV_RTOL + NEWTON_RTOL


def speed(curve, t: float) -> float:
    return float(np.linalg.norm(curve.derivatives(t)[1][0]))


def quad_length(curve, a: float = 0.0, b: float = 1.0) -> float:
    """The oracle: scipy's adaptive quadrature of the speed, piece by piece of the curve."""
    breaks = curve.breakpoints
    inner = breaks[(breaks > a) & (breaks < b)]
    total = 0.0
    for lo, hi in itertools.pairwise([a, *inner, b]):
        total += integrate.quad(
            lambda t: speed(curve, t), lo, hi, epsabs=0.0, epsrel=1e-13, limit=500
        )[0]
    return total


class TestLength:
    @pytest.mark.parametrize("kind", KINDS)
    @pytest.mark.parametrize("edges", [1, 6, 40, 300])
    def test_length_matches_adaptive_quadrature(self, kind: str, edges: int) -> None:
        curve = make_curve(monotone_path(edges, seed=edges, cell=3.0), kind, cell_size_m=3.0)
        assert curve.length == pytest.approx(quad_length(curve), rel=1e-9)

    def test_length_at_degree_2000(self) -> None:
        curve = BezierCurve(monotone_path(2000, seed=1))
        assert curve.length == pytest.approx(quad_length(curve), rel=1e-9)

    def test_length_of_a_line_and_a_three_dimensional_curve(self) -> None:
        assert BezierCurve([[0.0, 0.0], [3.0, 4.0]]).length == pytest.approx(5.0, rel=1e-14)
        helix_like = BezierCurve([[0, 0, 0], [1, 2, 1], [-1, 3, 2], [0, 5, 4.0]])
        assert helix_like.length == pytest.approx(quad_length(helix_like), rel=1e-9)

    def test_arc_length_table_inverts_itself(self) -> None:
        table = BezierCurve(monotone_path(50, seed=9)).arc_length_table
        s = np.linspace(0.0, table.length, 1001)
        np.testing.assert_allclose(table.arc_length(table.parameters(s)), s, atol=1e-11)


class TestWaypoints:
    @pytest.mark.parametrize("kind", KINDS)
    def test_waypoints_are_equally_spaced_along_the_curve(self, kind: str) -> None:
        curve = make_curve(monotone_path(12, seed=4, cell=5.0), kind, cell_size_m=5.0)
        waypoints = curve.sample(spacing_m=2.0)
        # Arc positions measured by quadrature between consecutive waypoints.
        steps = [quad_length(curve, a, b) for a, b in itertools.pairwise(waypoints.t)]
        measured = np.r_[0.0, np.cumsum(steps)]
        targets = np.arange(len(waypoints)) * waypoints.spacing_m
        assert np.abs(measured - targets).max() <= 1e-6 * waypoints.spacing_m
        np.testing.assert_allclose(waypoints.s, targets, rtol=0, atol=1e-9)

    @pytest.mark.parametrize("kind", KINDS)
    def test_spacing_used_divides_the_length_and_never_exceeds_the_request(
        self, kind: str
    ) -> None:
        curve = make_curve(monotone_path(9, seed=2, cell=10.0), kind, cell_size_m=10.0)
        for request in (0.7, 3.0, 12.5, 1e4):
            waypoints = curve.sample(spacing_m=request)
            intervals = math.ceil(curve.length / request)
            assert len(waypoints) == intervals + 1
            assert waypoints.spacing_m == pytest.approx(curve.length / intervals)
            assert waypoints.spacing_m <= request

    def test_a_length_that_is_a_multiple_of_the_spacing_gives_exact_intervals(self) -> None:
        waypoints = BezierCurve([[0.0, 0.0], [0.0, 5.0], [0.0, 10.0]]).sample(spacing_m=2.0)
        np.testing.assert_allclose(waypoints.s, [0, 2, 4, 6, 8, 10], atol=1e-12)
        np.testing.assert_allclose(waypoints.position[:, 1], [0, 2, 4, 6, 8, 10], atol=1e-12)

    @pytest.mark.parametrize("kind", KINDS)
    def test_count_includes_both_ends_exactly(self, kind: str) -> None:
        nodes = monotone_path(20, seed=6, cell=2.5)
        curve = make_curve(nodes, kind, cell_size_m=2.5)
        waypoints = curve.sample(count=37)
        assert len(waypoints) == 37
        # Exact: sample_by_arclength promises "the first and last waypoints are the curve's ends
        # exactly" (t pinned to 0 and 1, s[-1] to the length), and both kinds interpolate their
        # end nodes exactly (planner.bezier, planner.smoothing docstrings).
        assert np.array_equal(waypoints.position[0], nodes[0])
        assert np.array_equal(waypoints.position[-1], nodes[-1])
        assert (waypoints.s[0], waypoints.s[-1]) == (0.0, curve.length)
        # Exact: position_and_curvature and curvature run the same code on the same t.
        np.testing.assert_array_equal(waypoints.kappa, curve.curvature(waypoints.t))
        np.testing.assert_allclose(waypoints.position, curve.evaluate(waypoints.t), atol=1e-12)

    def test_ten_thousand_waypoints_on_a_long_curve(self) -> None:
        curve = make_curve(monotone_path(2000, seed=3), "piecewise", cell_size_m=1.0)
        waypoints = curve.sample(count=10_000)
        assert np.all(np.diff(waypoints.t) > 0)
        table = curve.arc_length_table
        np.testing.assert_allclose(
            table.arc_length(waypoints.t), waypoints.s, atol=1e-9 * waypoints.spacing_m
        )
        # Quadrature between consecutive waypoints, here and there, and from the start to one.
        for i in np.random.default_rng(0).integers(0, 9999, 25):
            assert quad_length(curve, waypoints.t[i], waypoints.t[i + 1]) == pytest.approx(
                waypoints.spacing_m, abs=1e-7 * waypoints.spacing_m
            )
        assert quad_length(curve, 0.0, waypoints.t[700]) == pytest.approx(
            waypoints.s[700], abs=1e-6 * waypoints.spacing_m
        )

    def test_as_dict_gives_the_plan_document_rows(self) -> None:
        rows = BezierCurve([[0.0, 0.0], [0.0, 4.0]]).sample(count=3).as_dict()
        # The middle of a 4 m line, to what planner.arclength promises (ARC_RTOL of the length);
        # approx on a dict also checks its keys. seq is an int, and so compares exactly.
        assert rows[1] == pytest.approx(
            {"seq": 1, "east_m": 0.0, "north_m": 2.0, "s_m": 2.0, "kappa": 0.0},
            rel=0, abs=ARC_RTOL * 4.0,
        )
        rows3 = BezierCurve([[0, 0, 0], [0, 4, 2.0]]).sample(count=2).as_dict()
        assert list(rows3[1]) == ["seq", "east_m", "north_m", "up_m", "s_m", "kappa"]
        # Exact: the last waypoint is the curve's end exactly (sample_by_arclength's docstring).
        assert rows3[1]["up_m"] == 2.0

    def test_undefined_curvature_is_null(self) -> None:
        rows = BezierCurve([[0.0, 0.0], [0.0, 0.0], [0.0, 2.0]]).sample(count=2).as_dict()
        assert rows[0]["kappa"] is None

    @settings(derandomize=True, deadline=None, max_examples=40)
    @given(
        points=st.lists(
            st.tuples(st.floats(-100, 100), st.floats(-100, 100)), min_size=2, max_size=12
        ),
        count=st.integers(2, 300),
    )
    def test_arc_positions_and_parameters_increase(
        self, points: list[tuple[float, float]], count: int
    ) -> None:
        curve = BezierCurve(points)
        if curve.length < 1e-6:
            return
        waypoints = curve.sample(count=count)
        assert np.all(np.diff(waypoints.s) > 0)
        assert np.all(np.diff(waypoints.t) >= 0)
        np.testing.assert_allclose(
            curve.arc_length_table.arc_length(waypoints.t), waypoints.s,
            atol=1e-9 * curve.length,
        )


ONE_OF = "waypoints: give exactly one of spacing_m or count,"
POSITIVE = "waypoints.spacing_m: must be a positive finite number,"
TOO_MANY = "waypoints.spacing_m: would produce"


class TestBadRequests:
    line = BezierCurve([[0.0, 0.0], [0.0, 100.0]])

    @pytest.mark.parametrize(
        ("kwargs", "message"),
        [
            ({}, f"{ONE_OF} got neither"),
            ({"spacing_m": None, "count": None}, f"{ONE_OF} got neither"),
            ({"spacing_m": 1.0, "count": 5}, f"{ONE_OF} got both"),
            ({"spacing_m": 0.0}, f"{POSITIVE} got 0.0"),
            ({"spacing_m": -2.0}, f"{POSITIVE} got -2.0"),
            ({"spacing_m": math.nan}, f"{POSITIVE} got nan"),
            ({"spacing_m": math.inf}, f"{POSITIVE} got inf"),
            ({"spacing_m": "2"}, "waypoints.spacing_m: expected a number, got '2'"),
            ({"count": 1}, "waypoints.count: must be an integer >= 2, got 1"),
            ({"count": 2.5}, "waypoints.count: must be an integer >= 2, got 2.5"),
            ({"count": True}, "waypoints.count: must be an integer >= 2, got True"),
            ({"spacing_m": 1e-4}, f"{TOO_MANY} 1000001 waypoints, more than the limit of 100000"),
            (
                {"spacing_m": 1e-310},
                f"{TOO_MANY} about 1e+312 waypoints, more than the limit of 100000",
            ),
            (
                {"count": 100_001},
                "waypoints.count: asks for 100001 waypoints, more than the limit of 100000",
            ),
            (
                {"spacing_m": 10.0, "max_waypoints": 5},
                f"{TOO_MANY} 11 waypoints, more than the limit of 5",
            ),
            (
                {"count": 3, "max_waypoints": 1},
                "waypoints.max_waypoints: must be an integer >= 2, got 1",
            ),
        ],
    )
    def test_bad_waypoint_requests_name_the_field(self, kwargs: dict, message: str) -> None:
        with pytest.raises(CurveError) as info:
            sample_by_arclength(self.line, **kwargs)
        assert str(info.value) == message

    def test_the_default_limit_is_generous_but_finite(self) -> None:
        assert DEFAULT_MAX_WAYPOINTS == 100_000
        assert len(self.line.sample(count=DEFAULT_MAX_WAYPOINTS)) == DEFAULT_MAX_WAYPOINTS

    def test_a_curve_of_no_length_cannot_be_sampled(self) -> None:
        with pytest.raises(CurveError, match=r"^curve\.control_points: the curve has zero length"):
            BezierCurve([[1.0, 1.0], [1.0, 1.0]]).sample(count=3)
