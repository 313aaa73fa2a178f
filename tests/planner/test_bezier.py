"""Bézier curves: known curves, an arbitrary-precision oracle, and the paper's properties."""

from __future__ import annotations

import threading

import mpmath
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

from planner import bezier
from planner.bezier import BezierCurve, bernstein_basis, elevate
from planner.curve import CurveError

from .conftest import EPS, de_casteljau, monotone_path, nodes_of


def mp_basis(degree: int, t: mpmath.mpf) -> list[mpmath.mpf]:
    """B_0 .. B_degree at t in arbitrary precision (eq. 6), by the ratio of neighbours."""
    if t == 0 or t == 1:
        ends = [mpmath.mpf(0)] * (degree + 1)
        ends[0 if t == 0 else degree] = mpmath.mpf(1)
        return ends
    values = [(1 - t) ** degree]
    ratio = t / (1 - t)
    for i in range(1, degree + 1):
        values.append(values[-1] * ratio * (degree - i + 1) / i)
    return values


def mp_bezier(points: np.ndarray, t: float, dps: int = 60) -> tuple[np.ndarray, ...]:
    """Position, first and second derivative at ``t`` with 60-digit arithmetic, straight from
    the Bernstein form (eq. 5-6) and the exact derivatives of its basis."""
    with mpmath.workdps(dps):
        n = len(points) - 1
        tt = mpmath.mpf(t)
        zero = [mpmath.mpf(0)] * 2
        b0 = mp_basis(n, tt)
        b1 = zero + mp_basis(n - 1, tt) + zero
        b2 = zero + (mp_basis(n - 2, tt) if n >= 2 else [mpmath.mpf(0)] * (n - 1)) + zero
        weights = (
            b0,
            [n * (b1[i + 1] - b1[i + 2]) for i in range(n + 1)],
            [n * (n - 1) * (b2[i] - 2 * b2[i + 1] + b2[i + 2]) for i in range(n + 1)],
        )
        columns = [[mpmath.mpf(float(v)) for v in points[:, k]] for k in range(points.shape[1])]
        return tuple(
            np.array([float(mpmath.fdot(w, column)) for column in columns]) for w in weights
        )


class TestKnownCurves:
    def test_quadratic_curvature_matches_its_formula_everywhere(self) -> None:
        p = np.array([[0.0, 0.0], [3.0, 4.0], [7.0, -1.0]])
        t = np.linspace(0.0, 1.0, 101)
        first = 2 * ((1 - t)[:, None] * (p[1] - p[0]) + t[:, None] * (p[2] - p[1]))
        second = 2 * (p[2] - 2 * p[1] + p[0])
        expected = (first[:, 0] * second[1] - first[:, 1] * second[0]) / np.hypot(
            first[:, 0], first[:, 1]
        ) ** 3
        np.testing.assert_allclose(BezierCurve(p).curvature(t), expected, rtol=1e-12)

    def test_symmetric_parabola_at_its_vertex(self) -> None:
        # z'(1/2) = P2 - P0 = (2, 0), z'' = 2 (P2 - 2 P1 + P0) = (0, -4): kappa = -8 / 8.
        curve = BezierCurve([[-1.0, 0.0], [0.0, 1.0], [1.0, 0.0]])
        assert curve.curvature(0.5)[0] == pytest.approx(-1.0, rel=1e-14)
        assert curve.evaluate(0.5)[0] == pytest.approx([0.0, 0.5], abs=1e-15)

    def test_quarter_circle_cubic_has_curvature_one_over_radius(self) -> None:
        radius = 25.0
        k = 4.0 / 3.0 * (np.sqrt(2.0) - 1.0)
        arc = BezierCurve(
            [[radius, 0.0], [radius, k * radius], [k * radius, radius], [0.0, radius]]
        )
        kappa = arc.curvature(np.linspace(0.0, 1.0, 201)) * radius
        # Counter-clockwise, so positive. The cubic follows the circle's radius to 2.7e-4, its
        # curvature less closely: (2/3)(1 - k) / k^2 / R = 0.979 / R at the ends (from
        # (2/3) |P1 - P0 x P2 - P1| / |P1 - P0|^3), and 9k(1 - k/2) / (54 sqrt2 (1/2 - k/4)^3) / R
        # = 0.994 / R mid-arc (z' and z'' at t = 1/2 by hand).
        assert kappa[0] == pytest.approx(2.0 / 3.0 * (1.0 - k) / k**2, rel=1e-12)
        assert kappa[-1] == pytest.approx(kappa[0], rel=1e-12)
        middle = 9 * k * (1 - k / 2) / (54 * np.sqrt(2.0) * (0.5 - k / 4) ** 3)
        assert kappa[100] == pytest.approx(middle, rel=1e-12)
        np.testing.assert_allclose(kappa, 1.0, atol=0.025)
        radii = np.linalg.norm(arc.evaluate(np.linspace(0.0, 1.0, 201)), axis=1) / radius
        np.testing.assert_allclose(radii, 1.0, atol=2.8e-4)
        assert arc.length == pytest.approx(np.pi * radius / 2, rel=1e-3)

    def test_clockwise_turn_is_negative_counter_clockwise_positive(self) -> None:
        north_then_west = BezierCurve([[0.0, 0.0], [0.0, 1.0], [-1.0, 1.0]])  # a left turn
        north_then_east = BezierCurve([[0.0, 0.0], [0.0, 1.0], [1.0, 1.0]])  # a right turn
        assert np.all(north_then_west.curvature(np.linspace(0, 1, 11)) > 0)
        assert np.all(north_then_east.curvature(np.linspace(0, 1, 11)) < 0)

    def test_straight_line_has_zero_curvature(self) -> None:
        line = BezierCurve([[0.0, 0.0], [1.0, 2.0], [3.0, 6.0], [4.0, 8.0]])
        np.testing.assert_allclose(line.curvature(np.linspace(0, 1, 50)), 0.0, atol=1e-14)

    def test_degree_elevation_keeps_the_curve(self) -> None:
        p = np.random.default_rng(3).normal(size=(6, 2))
        t = np.linspace(0, 1, 33)
        raised = BezierCurve(elevate(elevate(p)))
        np.testing.assert_allclose(raised.evaluate(t), BezierCurve(p).evaluate(t), atol=1e-14)
        np.testing.assert_allclose(raised.curvature(t), BezierCurve(p).curvature(t), rtol=1e-11)


class TestAgainstIndependentEvaluators:
    @pytest.mark.parametrize("degree", [1, 2, 5, 17, 40])
    def test_position_matches_de_casteljau(self, degree: int) -> None:
        p = np.random.default_rng(degree).uniform(-50, 50, size=(degree + 1, 2))
        curve = BezierCurve(p)
        for t in np.linspace(0.0, 1.0, 13):
            np.testing.assert_allclose(curve.evaluate(t)[0], de_casteljau(p, t), atol=1e-12)

    @pytest.mark.parametrize("degree", [3, 60, 700, 2000, 2600])
    def test_position_derivatives_and_curvature_match_60_digit_arithmetic(
        self, degree: int
    ) -> None:
        # Past degree ~1030 the textbook comb(n, i) overflows a double: the log-space basis
        # must stay accurate there.
        points = monotone_path(degree, seed=degree, cell=2.0)
        curve = BezierCurve(points)
        size = float(np.ptp(points, axis=0).max())
        ts = [0.0, 1e-4, 0.013, 0.31, 0.5, 0.77, 0.9991, 1.0]
        position, first, second = curve.derivatives(ts)
        kappa = curve.curvature(ts)
        for k, t in enumerate(ts):
            z, dz, ddz = mp_bezier(points, t)
            assert np.abs(position[k] - z).max() <= 1e-9 * size
            assert np.abs(first[k] - dz).max() <= 1e-9 * np.abs(dz).max()
            assert np.abs(second[k] - ddz).max() <= 1e-9 * max(np.abs(ddz).max(), 1.0)
            exact = (dz[0] * ddz[1] - dz[1] * ddz[0]) / np.hypot(*dz) ** 3
            assert kappa[k] == pytest.approx(exact, rel=1e-8, abs=1e-12)

    def test_basis_at_degree_3000_is_finite_and_sums_to_one(self) -> None:
        basis = bernstein_basis(3000, np.linspace(0.0, 1.0, 41))
        assert np.all(np.isfinite(basis))
        np.testing.assert_allclose(basis.sum(axis=1), 1.0, atol=1e-12)


control_points = st.integers(2, 30).flatmap(
    lambda n: st.lists(
        st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)), min_size=n, max_size=n
    )
)
parameters = st.floats(0.0, 1.0)


class TestPaperProperties:
    @settings(derandomize=True, deadline=None, max_examples=60)
    @given(points=control_points)
    def test_endpoint_interpolation_is_exact(self, points: list[tuple[float, float]]) -> None:
        p = np.array(points)
        ends = BezierCurve(p).evaluate([0.0, 1.0])
        # Exact: planner.bezier sets the basis rows at t = 0 and 1 to unit vectors, "so the
        # ends interpolate exactly (eq. 9)".
        assert np.array_equal(ends[0], p[0])
        assert np.array_equal(ends[1], p[-1])

    @settings(derandomize=True, deadline=None, max_examples=60)
    @given(degree=st.integers(1, 3000), t=st.lists(parameters, min_size=1, max_size=8))
    def test_partition_of_unity_and_non_negativity(self, degree: int, t: list[float]) -> None:
        basis = bernstein_basis(degree, t)
        assert np.all(basis >= 0.0)
        np.testing.assert_allclose(basis.sum(axis=1), 1.0, atol=1e-12)

    @settings(derandomize=True, deadline=None, max_examples=60)
    @given(points=control_points)
    def test_curve_lies_in_the_convex_hull(self, points: list[tuple[float, float]]) -> None:
        p = np.array(points)
        assume(len(p) >= 3)
        span = float(np.ptp(p, axis=0).max())
        centred = p - p.mean(axis=0)
        assume(span > 1e-3 and np.linalg.svd(centred, compute_uv=False)[-1] > 1e-3 * span)
        hull = ConvexHull(p)
        curve = BezierCurve(p).evaluate(np.linspace(0.0, 1.0, 257))
        # equations: normal . x + offset <= 0 inside.
        outside = curve @ hull.equations[:, :2].T + hull.equations[:, 2]
        assert outside.max() <= 1e-9 * span

    def test_three_dimensional_curvature_is_the_planar_magnitude(self) -> None:
        planar = np.array([[0.0, 0.0], [2.0, 3.0], [-1.0, 4.0], [3.0, 6.0]])
        rotation = np.linalg.qr(np.random.default_rng(7).normal(size=(3, 3)))[0]
        spatial = np.c_[planar, np.zeros(4)] @ rotation.T
        t = np.linspace(0, 1, 41)
        np.testing.assert_allclose(
            BezierCurve(spatial).curvature(t), np.abs(BezierCurve(planar).curvature(t)),
            rtol=1e-10,
        )


class TestDegenerateAndBadInput:
    def test_curvature_is_nan_where_the_curve_stops(self) -> None:
        # P0 = P1: z'(0) = 2 (P1 - P0) = 0, the tangent at the start is undefined.
        curve = BezierCurve([[0.0, 0.0], [0.0, 0.0], [0.0, 2.0]])
        kappa = curve.curvature([0.0, 0.5, 1.0])
        assert np.isnan(kappa[0])
        # A straight line: 0 up to rounding, which planner.curvature.curvature_rounding bounds
        # by ~200 ulps of 1/m here (H1 = H2 = 4, speed 2 to 4); a real turn is ~1/m.
        np.testing.assert_allclose(kappa[1:], 0.0, rtol=0, atol=256 * EPS)

    def test_caller_array_is_neither_mutated_nor_shared(self) -> None:
        p = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
        before = p.copy()
        curve = BezierCurve(p)
        assert curve.length > 0
        p[0, 0] = 99.0
        # Exact: stored copies of the caller's numbers, no arithmetic in between.
        assert curve.control_points[0, 0] == 0.0
        assert not curve.control_points.flags.writeable
        assert np.array_equal(before[1:], p[1:])

    @pytest.mark.parametrize(
        ("points", "message"),
        [
            ([[1.0, 2.0]], "curve: needs at least 2 control points, got 1"),
            (np.zeros((0, 2)), "curve: needs at least 2 control points, got 0"),
            ([[0.0, 0.0], [np.nan, 1.0]], "curve.control_points: coordinates must be finite"),
            ([[0.0, 0.0], [np.inf, 1.0]], "curve.control_points: coordinates must be finite"),
            ([1.0, 2.0, 3.0], "curve.control_points: expected an array of shape (n, 2) or"),
            (np.zeros((3, 4)), "curve.control_points: expected an array of shape (n, 2) or"),
            ([["a", "b"], ["c", "d"]], "curve.control_points: expected numbers"),
        ],
    )
    def test_bad_control_points_are_refused_naming_the_field(
        self, points: object, message: str
    ) -> None:
        with pytest.raises(CurveError, match=f"^{message.replace('(', '[(]').replace(')', '[)]')}"):
            BezierCurve(points)  # type: ignore[arg-type]

    def test_parameters_outside_the_curve_are_refused(self) -> None:
        with pytest.raises(CurveError, match=r"^t: curve parameters must lie in \[0, 1\]$"):
            BezierCurve([[0.0, 0.0], [1.0, 0.0]]).evaluate([0.5, 1.5])

    def test_curve_error_is_a_value_error_with_the_field(self) -> None:
        with pytest.raises(ValueError, match="needs at least 2") as info:
            BezierCurve([[0.0, 0.0]])
        assert info.value.field == "curve"  # type: ignore[attr-defined]


# ----------------------------------------------------------------------------- what curves share

def test_remembered_bases_give_what_the_basis_gives_bit_for_bit() -> None:
    """Bases of a degree are remembered by their parameters (planner.bezier's memo): a curve
    evaluated where another of its degree was gives what bernstein_basis gives there."""
    t = np.linspace(0.0, 1.0, 41)
    first, second = nodes_of("NWNWNW", 10.0), nodes_of("WNNWNW", 10.0)
    basis = bernstein_basis(6, t)
    for points in (first, second, first):
        # Exact: the same basis times the same nodes, whether remembered or computed afresh.
        np.testing.assert_array_equal(BezierCurve(points).evaluate(t.copy()), basis @ points)
        expected = np.array([de_casteljau(points, u) for u in t])
        np.testing.assert_allclose(BezierCurve(points).evaluate(t), expected, atol=1e-12)


def test_shared_bands_are_computed_once_a_tie_break_and_dropped_after_it(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Tied paths' curves (degree 300, above the direct product's degrees) evaluated at the
    same parameters: within shared_bands the bands are computed once and give the same bits;
    outside it, or in another thread, nothing is kept."""
    computed: list[int] = []
    band = bezier._bernstein_band
    monkeypatch.setattr(bezier, "_bernstein_band",
                        lambda degree, t: computed.append(t.size) or band(degree, t))
    t = np.linspace(0.0, 1.0, 2 * bezier.BASIS_CHUNK_ENTRIES // 301 + 7)  # three chunks
    tied = [BezierCurve(monotone_path(300, seed)) for seed in range(3)]
    alone = [curve.evaluate(t) for curve in tied]
    assert len(computed) == 3 * 3  # each curve, each chunk
    computed.clear()
    with bezier.shared_bands():
        for curve, expected in zip(tied, alone, strict=True):
            np.testing.assert_array_equal(curve.evaluate(t), expected)  # exact: same bands
        assert len(computed) == 3
        elsewhere = threading.Thread(target=tied[0].evaluate, args=(t,))
        elsewhere.start()
        elsewhere.join()
        assert len(computed) == 6  # another thread's curves do not read this tie-break's
    tied[0].evaluate(t)
    assert len(computed) == 9


def test_shared_bands_keep_the_first_chunks_when_the_rest_do_not_fit(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """With room for the first chunk's bands alone, that chunk is kept and every later curve
    reads it, the others are computed for each: a memo that dropped the oldest would hold the
    last chunk, which no curve reads first."""
    t = np.linspace(0.0, 1.0, 2 * bezier.BASIS_CHUNK_ENTRIES // 301 + 7)
    chunk = bezier.BASIS_CHUNK_ENTRIES // 301
    first = bezier._as_band_matrix(300, t[:chunk])
    monkeypatch.setattr(bezier, "BAND_MEMO_BYTES", sum(
        array.nbytes for array in (first.data, first.indices, first.indptr)))
    computed: list[float] = []  # the first parameter of each chunk whose bands are computed
    band = bezier._bernstein_band
    monkeypatch.setattr(bezier, "_bernstein_band",
                        lambda degree, u: computed.append(float(u[0])) or band(degree, u))
    with bezier.shared_bands():
        for seed in range(3):
            BezierCurve(monotone_path(300, seed)).evaluate(t)
    starts = [float(t[0]), float(t[chunk]), float(t[2 * chunk])]
    assert computed == starts + starts[1:] * 2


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


def test_breakpoints_of_a_degree_cannot_be_changed_by_a_caller() -> None:
    breaks = BezierCurve(nodes_of("NWNW")).breakpoints
    with pytest.raises(ValueError, match="read-only"):
        breaks[1] = 0.5
    # Exact: the breakpoints' ends are pinned to 0.0 and 1.0.
    assert BezierCurve(nodes_of("WWNN")).breakpoints[0] == 0.0
