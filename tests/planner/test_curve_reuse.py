"""What the curve numerics keep between calls (bases per degree and parameters, breakpoints,
profile parameters) never leaks from one curve into another, nor into a caller's hands."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.bezier import BezierCurve, _memoised_direct_basis
from planner.curvature import curvature_profile, summarize_curvature
from planner.curve import make_curve
from planner.deviation import _median
from planner.tiebreak import rank_by_curvature

from .conftest import EPS, de_casteljau, monotone_path, nodes_of


def test_curves_of_one_degree_evaluated_at_the_same_parameters_keep_their_own_points() -> None:
    # Both curves read the one remembered basis of degree 6 at these parameters.
    t = np.linspace(0.0, 1.0, 41)
    first, second = nodes_of("NWNWNW", 10.0), nodes_of("WNNWNW", 10.0)
    for points in (first, second, first):
        expected = np.array([de_casteljau(points, u) for u in t])
        np.testing.assert_allclose(BezierCurve(points).evaluate(t), expected, atol=1e-12)


def test_points_handed_out_are_the_callers_to_change() -> None:
    curve = BezierCurve(nodes_of("NNWW"))
    t = np.linspace(0.0, 1.0, 9)
    points = curve.evaluate(t)
    points[:] = 123.0
    _, first, _ = curve.derivatives(t)
    handed_out = first.copy()
    first[:] = -1.0
    # Exact: a Bézier interpolates its end nodes exactly (planner.bezier's docstring, eq. 9).
    np.testing.assert_array_equal(curve.evaluate(t)[[0, -1]], [[0.0, 0.0], [-2.0, 2.0]])
    # Exact: the same call on the same curve and t gives the same bits, unless the -1.0
    # written into the array handed out leaked back into the curve.
    np.testing.assert_array_equal(curve.derivatives(t)[1], handed_out)


def test_a_forgotten_basis_gives_the_same_figures_bit_for_bit() -> None:
    nodes = monotone_path(8, seed=3)
    remembered = summarize_curvature(BezierCurve(nodes))
    _memoised_direct_basis.cache_clear()
    fresh = summarize_curvature(BezierCurve(nodes))
    # Exact: the memo holds _bernstein_direct's own result, so recomputing it runs the same code.
    assert fresh == remembered


def test_tied_candidates_rank_as_if_each_were_alone() -> None:
    paths = [nodes_of("NWNWNW", 10.0), nodes_of("WNNWNW", 10.0), nodes_of("NNNWWW", 10.0)]
    ranked = rank_by_curvature(paths, cell_size_m=10.0)
    for report, path in zip(ranked.reports, paths, strict=True):
        _memoised_direct_basis.cache_clear()
        # Exact: a report's summary is summarize_curvature(BezierCurve(nodes)), this same code.
        assert report.summary == summarize_curvature(BezierCurve(path))


def test_profiles_share_their_parameters_but_not_their_curvature() -> None:
    left = curvature_profile(make_curve(nodes_of("NW"), cell_size_m=1.0), 50)
    right = curvature_profile(make_curve(nodes_of("WN"), cell_size_m=1.0), 50)
    # Even parameters in [0, 1]: to an ulp or two of 1, however they are spaced out.
    np.testing.assert_allclose(left.t, np.linspace(0.0, 1.0, 50), rtol=0, atol=4 * EPS)
    assert right.t is left.t  # shared: the very same read-only array
    np.testing.assert_allclose(left.kappa, -right.kappa[::-1], rtol=1e-12)
    with pytest.raises(ValueError, match="read-only"):
        left.t[0] = 0.5


def test_breakpoints_of_a_degree_cannot_be_changed_by_a_caller() -> None:
    breaks = BezierCurve(nodes_of("NWNW")).breakpoints
    with pytest.raises(ValueError, match="read-only"):
        breaks[1] = 0.5
    # Exact: _chebyshev_breakpoints pins the ends to 0.0 and 1.0.
    assert BezierCurve(nodes_of("WWNN")).breakpoints[0] == 0.0


@settings(derandomize=True, deadline=None, max_examples=60)
@given(
    st.lists(
        st.floats(min_value=0.0, max_value=1e6, allow_nan=False), min_size=1, max_size=12
    )
)
def test_median_of_leg_lengths_is_numpys_bit_for_bit(values: list[float]) -> None:
    array = np.array(values)
    assert _median(array) == float(np.median(array))  # exact: _median promises "bit for bit"
