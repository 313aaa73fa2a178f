"""Torsion of curves in space, against closed forms (the twisted cubic, the helix) and mpmath;
undefined (null) on straight stretches, 0 on plane curves; the summary's torsion figures."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

from planner.bezier import BezierCurve, bernstein_basis
from planner.curvature import (
    TORSION_DEFINED_RTOL,
    curvature_and_torsion,
    curvature_profile,
    summarize_curvature,
    torsion_from_derivatives,
)
from planner.curve import make_curve
from planner.smoothing import PiecewiseCurve

from .conftest import EPS

#: The twisted cubic (t, t^2, t^3) on [0, 1] as a cubic Bézier: exact control points.
TWISTED_CUBIC = np.array([[0.0, 0.0, 0.0], [1 / 3, 0.0, 0.0], [2 / 3, 1 / 3, 0.0], [1.0, 1.0, 1.0]])
#: A Bézier fitted to a helix: how closely its curvature and torsion follow the helix's (a
#: degree-20 least-squares fit is good to ~3e-11 in torsion, the third derivative; the rest of
#: the margin covers another BLAS's rounding of the fit).
HELIX_RTOL = 1e-9
#: Against 60-digit mpmath at degree 200: torsion, a quotient of third derivatives summed from
#: 200 terms, is good to ~1e-11 there.
MPMATH_RTOL = 1e-9


def twisted_cubic_truth(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""r' = (1, 2t, 3t^2), r'' = (0, 2, 6t), r''' = (0, 0, 6): r' x r'' = (6t^2, -6t, 2), so
    tau = 12 / |r' x r''|^2 = 3 / (9t^4 + 9t^2 + 1) and kappa = |r' x r''| / |r'|^3."""
    cross = 2.0 * np.sqrt(9 * t**4 + 9 * t**2 + 1)
    return cross / (1 + 4 * t**2 + 9 * t**4) ** 1.5, 3.0 / (9 * t**4 + 9 * t**2 + 1)


def helix_bezier(radius: float, rise: float, turns: float, degree: int = 24) -> BezierCurve:
    """A Bézier least-squares fitted to ``turns`` of the helix (a cos th, a sin th, b th)."""
    t = 0.5 - 0.5 * np.cos(np.pi * (np.arange(400) + 0.5) / 400)
    theta = 2.0 * np.pi * turns * t
    points = np.c_[radius * np.cos(theta), radius * np.sin(theta), rise * theta]
    control, *_ = np.linalg.lstsq(bernstein_basis(degree, t), points, rcond=None)
    return BezierCurve(control)


def staircase(moves: str, cell: float = 1.0, layer: float = 1.0) -> np.ndarray:
    """Node positions of N / W / U moves (north, west, up) from the origin."""
    step = {"N": (0.0, cell, 0.0), "W": (-cell, 0.0, 0.0), "U": (0.0, 0.0, layer)}
    return np.cumsum([(0.0, 0.0, 0.0)] + [step[m] for m in moves], axis=0)


class TestClosedForms:
    @pytest.mark.parametrize("kind", ["bezier", "piecewise"])
    def test_twisted_cubic(self, kind: str) -> None:
        curve = BezierCurve(TWISTED_CUBIC) if kind == "bezier" else PiecewiseCurve([TWISTED_CUBIC])
        t = np.linspace(0.0, 1.0, 21)
        kappa, tau = curvature_and_torsion(curve, t)
        expected_kappa, expected_tau = twisted_cubic_truth(t)
        # A few dozen rounded operations on exact thirds: within 1e-14.
        np.testing.assert_allclose(kappa, expected_kappa, rtol=1e-14)
        np.testing.assert_allclose(tau, expected_tau, rtol=1e-14)
        np.testing.assert_allclose(curve.torsion(t), tau, rtol=0, atol=0)

    @pytest.mark.parametrize(("radius", "rise"), [(2.0, 1.0), (0.5, 1.0), (3.0, -0.5)])
    def test_helix(self, radius: float, rise: float) -> None:
        curve = helix_bezier(radius, rise, turns=0.5, degree=20)
        t = np.linspace(0.02, 0.98, 49)
        kappa, tau = curvature_and_torsion(curve, t)
        scale = radius**2 + rise**2
        np.testing.assert_allclose(kappa, radius / scale, rtol=HELIX_RTOL)
        np.testing.assert_allclose(tau, rise / scale, rtol=HELIX_RTOL)
        space = summarize_curvature(curve).space
        length = math.pi * math.sqrt(scale)
        assert space.max_abs_torsion == pytest.approx(abs(rise) / scale, rel=HELIX_RTOL)
        assert space.torsion_squared_integral == pytest.approx(
            (rise / scale) ** 2 * length, rel=HELIX_RTOL
        )
        assert space.torsion_undefined_m == 0.0  # exact: defined at every sample, nothing summed

    def test_the_formula_on_a_helix_s_exact_derivatives(self) -> None:
        # z = (a cos s, a sin s, b s): z' = (-a sin, a cos, b), z'' = -a (cos, sin, 0),
        # z''' = a (sin, -cos, 0).
        a, b, s = 1.5, 0.25, np.linspace(0.0, 7.0, 15)
        first = np.c_[-a * np.sin(s), a * np.cos(s), np.full_like(s, b)]
        second = -a * np.c_[np.cos(s), np.sin(s), np.zeros_like(s)]
        third = a * np.c_[np.sin(s), -np.cos(s), np.zeros_like(s)]
        bounds = tuple(np.full(s.shape, h) for h in (math.hypot(a, b), a, a))
        tau, error = torsion_from_derivatives(first, second, third, bounds, 1e-12)
        np.testing.assert_allclose(tau, b / (a * a + b * b), rtol=8 * EPS)
        assert (error < 1e-12).all()


class TestUndefinedAndPlane:
    def test_a_straight_line_has_no_torsion_anywhere(self) -> None:
        line = BezierCurve([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [3.0, 6.0, 9.0]])
        _, tau = curvature_and_torsion(line, np.linspace(0.0, 1.0, 11))
        assert np.isnan(tau).all()
        space = summarize_curvature(line).space
        assert math.isnan(space.max_abs_torsion)
        assert space.torsion_squared_integral == 0.0  # exact: nothing where it is defined
        assert space.torsion_undefined_m == pytest.approx(line.length, rel=1e-12)
        document = summarize_curvature(line).as_dict()
        assert document["max_abs_torsion"] is None

    @pytest.mark.parametrize("kind", ["bezier", "piecewise"])
    def test_a_tilted_plane_curve_has_zero_torsion_where_it_bends(self, kind: str) -> None:
        # N and W-and-up steps: every node on the plane east + up = 0, tilted 45 degrees.
        moves = "NNXNXXNX"
        step = {"N": (0.0, 1.0, 0.0), "X": (-1.0, 0.0, 1.0)}
        nodes = np.cumsum([(0.0, 0.0, 0.0)] + [step[m] for m in moves], axis=0)
        curve = make_curve(nodes, kind, cell_size_m=1.0)
        t = np.linspace(0.0, 1.0, 401)
        kappa, tau = curvature_and_torsion(curve, t)
        bends = np.isfinite(tau)
        # Exact: on a plane curve the torsion is within its rounding error of 0, which is 0.
        assert (tau[bends] == 0.0).all()
        assert bends.any()
        space = summarize_curvature(curve).space
        assert (space.max_abs_torsion, space.torsion_squared_integral) == (0.0, 0.0)
        if kind == "bezier":
            # It bends everywhere but at its start, where its first three control points (N N)
            # line up: a point, no stretch.
            assert bends[1:].all()
            assert not bends[0]
            assert space.torsion_undefined_m == 0.0
        else:
            # Undefined exactly on the straight runs: the segments whose control points line up.
            segments = curve.control_points
            chords = segments[:, 3] - segments[:, 0]
            inner = segments[:, 1] - segments[:, 0]
            straight = np.linalg.norm(np.cross(chords, inner), axis=1) < 1e-12
            runs = float(np.linalg.norm(chords[straight], axis=1).sum())
            assert space.torsion_undefined_m == pytest.approx(runs, rel=1e-9)
            assert (~bends).any()
            assert kappa[~bends] == pytest.approx(0.0, abs=1e-9)

    def test_undefined_where_the_curvature_is_below_the_tolerance(self) -> None:
        # A line bent by 1e-9 of its length: a radius a billion lengths, beyond the tolerance;
        # bent by 1e-3: defined.
        for bend, defined in ((1e-9, False), (1e-3, True)):
            curve = BezierCurve([[0.0, 0.0, 0.0], [1.0, bend, 0.0], [2.0, 0.0, bend]])
            assert bend < TORSION_DEFINED_RTOL or defined
            _, tau = curvature_and_torsion(curve, np.linspace(0.1, 0.9, 9))
            assert np.isfinite(tau).all() == defined
            assert np.isnan(tau).all() != defined

    def test_where_the_curve_stops_torsion_is_undefined(self) -> None:
        curve = BezierCurve([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
        _, tau = curvature_and_torsion(curve, np.array([0.0, 0.5]))
        assert math.isnan(tau[0])
        assert math.isfinite(tau[1])


class TestProfileAndDocument:
    def test_a_3d_profile_carries_torsion_with_null_where_undefined(self) -> None:
        nodes = staircase("NNUUWW")
        profile = curvature_profile(make_curve(nodes, "piecewise", cell_size_m=1.0), 50)
        rows = profile.as_list()
        assert all(len(row) == 3 for row in rows)
        taus = [row[2] for row in rows]
        assert None in taus  # the straight runs
        assert all(tau == 0.0 for tau in taus if tau is not None)  # each corner is planar
        assert rows[0][2] is None  # it starts on a straight run

    def test_a_2d_profile_and_summary_are_unchanged(self) -> None:
        curve = make_curve(staircase("NNWW")[:, :2], "bezier", cell_size_m=1.0)
        assert curvature_profile(curve, 5).tau is None
        assert all(len(row) == 2 for row in curvature_profile(curve, 5).as_list())
        assert list(summarize_curvature(curve).as_dict()) == [
            "max", "min", "max_abs", "sign_changes", "min_radius_m", "bending_energy",
        ]

    def test_a_3d_summary_adds_torsion_and_climb(self) -> None:
        document = summarize_curvature(BezierCurve(TWISTED_CUBIC)).as_dict()
        assert list(document) == [
            "max", "min", "max_abs", "sign_changes", "min_radius_m", "bending_energy",
            "max_abs_torsion", "torsion_squared_integral", "torsion_undefined_m",
            "max_climb_deg", "max_descent_deg",
        ]
        assert document["max_abs_torsion"] == pytest.approx(3.0, rel=1e-12)  # at t = 0
        # int tau^2 |r'| dt of the closed forms, by mpmath.
        exact = mpmath.quad(
            lambda t: 9 / (9 * t**4 + 9 * t**2 + 1) ** 2 * mpmath.sqrt(1 + 4 * t**2 + 9 * t**4),
            [0, 1],
        )
        assert document["torsion_squared_integral"] == pytest.approx(float(exact), rel=1e-12)

    def test_a_level_3d_curve_is_signed_like_its_2d_twin(self) -> None:
        flat = staircase("NWNNWW")[:, :2]
        level = np.c_[flat, np.full(len(flat), 25.0)]
        for kind in ("bezier", "piecewise"):
            plane = summarize_curvature(make_curve(flat, kind, cell_size_m=1.0))
            space = summarize_curvature(make_curve(level, kind, cell_size_m=1.0))
            assert space.sign_changes == plane.sign_changes > 0
            assert (space.max, space.min, space.bending_energy) == pytest.approx(
                (plane.max, plane.min, plane.bending_energy), rel=1e-12
            )
            assert (space.space.max_climb_deg, space.space.max_descent_deg) == (0.0, 0.0)


def mp_curvature_and_torsion(points: np.ndarray, t: float) -> tuple[float, float]:
    """60-digit reference, ``0 <= t < 1``: curvature and torsion from the Bernstein form of the
    first three derivatives (the path's differences are small integers, exact in any
    precision). The Bernstein weights come by the ratio of neighbours, a few multiplications
    each, so a degree-1000 curve is quick enough for bench/bench_curves.py, which reads its
    accuracy figures from this same oracle."""
    with mpmath.workdps(60):
        n, tt = len(points) - 1, mpmath.mpf(t)

        def derivative(order: int) -> list[mpmath.mpf]:
            degree, values, ratio = n - order, [(1 - tt) ** (n - order)], tt / (1 - tt)
            for i in range(1, degree + 1):
                values.append(values[-1] * ratio * (degree - i + 1) / i)
            steps = np.diff(points, n=order, axis=0)
            return [mpmath.ff(n, order) * mpmath.fdot(values, [mpmath.mpf(float(v)) for v in c])
                    for c in steps.T]

        a, b, c = derivative(1), derivative(2), derivative(3)
        cross = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
        square = mpmath.fsum(x * x for x in cross)
        speed = mpmath.sqrt(mpmath.fsum(x * x for x in a))
        torsion = mpmath.fsum(x * y for x, y in zip(cross, c, strict=True)) / square
        return float(mpmath.sqrt(square) / speed**3), float(torsion)


def test_degree_200_against_mpmath() -> None:
    moves = np.random.default_rng(200).integers(0, 3, 200)
    points = np.cumsum(np.vstack([np.zeros(3), np.eye(3)[moves] * [-1.0, 1.0, 1.0]]), axis=0)
    curve = BezierCurve(points)
    probes = np.array([0.013, 0.31, 0.5, 0.77, 0.9991])
    kappa, tau = curvature_and_torsion(curve, probes)
    expected = np.array([mp_curvature_and_torsion(points, p) for p in probes])
    np.testing.assert_allclose(kappa, expected[:, 0], rtol=MPMATH_RTOL)
    np.testing.assert_allclose(tau, expected[:, 1], rtol=MPMATH_RTOL)
