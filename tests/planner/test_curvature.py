"""Curvature profile and summary, against brute-force sampling and scipy's adaptive quadrature."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy import integrate, optimize

from planner.bezier import BezierCurve
from planner.curvature import (
    curvature_from_derivatives,
    curvature_profile,
    summarize_curvature,
)
from planner.curve import CurveError, make_curve

from .conftest import EPS, monotone_path, nodes_of

CELL = 1.0
KINDS = ["bezier", "piecewise"]
#: Bending energy (1/m) that is no energy: a straight line's curvature is rounding noise, whose
#: square over its length is ~1e-23 at most here; a turn of radius 1e6 m over 1 m gives 1e-12.
STRAIGHT_ENERGY_ATOL = 1e-18


def paths_4x4() -> list[str]:
    """All 20 monotone paths of the paper's 4 x 4 grid."""
    return sorted({"".join(p) for p in itertools.permutations("NNNWWW")})


def dense_truth(curve, samples: int = 200_001) -> dict[str, float]:
    """Brute force: the curvature at many parameters, the extremes polished by a scalar
    optimiser; inflections counted where the sign flips (ignoring |kappa| <= 1e-9 / length)."""
    t = np.linspace(0.0, 1.0, samples)
    kappa = curve.curvature(t)
    truth = {}
    for name, sign in (("max", 1.0), ("min", -1.0)):
        i = int(np.nanargmax(sign * kappa))
        lo, hi = t[max(i - 1, 0)], t[min(i + 1, samples - 1)]
        found = optimize.minimize_scalar(
            lambda x, sign=sign: -sign * curve.curvature(x)[0], bounds=(lo, hi),
            method="bounded", options={"xatol": 1e-13},
        )
        truth[name] = max(sign * kappa[i], -found.fun) * sign
    zero = 1e-9 / curve.length
    sides = np.sign(kappa[np.abs(kappa) > zero])
    truth["sign_changes"] = int(np.count_nonzero(sides[1:] != sides[:-1]))
    return truth


class TestCurvatureFormula:
    def test_counter_clockwise_circle_has_positive_curvature_one_over_radius(self) -> None:
        # z = R (cos t, sin t): z' = R (-sin, cos), z'' = -R (cos, sin).
        radius, t = 4.0, np.linspace(0, 6, 13)
        first = radius * np.c_[-np.sin(t), np.cos(t)]
        second = -radius * np.c_[np.cos(t), np.sin(t)]
        np.testing.assert_allclose(curvature_from_derivatives(first, second, 1e-12), 1 / radius)
        np.testing.assert_allclose(
            curvature_from_derivatives(first[:, ::-1], second[:, ::-1], 1e-12), -1 / radius
        )

    def test_three_dimensional_curvature_is_a_magnitude(self) -> None:
        first = np.array([[1.0, 0.0, 0.0]])
        kappa = curvature_from_derivatives(first, np.array([[0.0, -3.0, 0.0]]), 1e-12)
        # A handful of correctly rounded operations on exact inputs: within a few ulps.
        assert kappa == pytest.approx([3.0], rel=4 * EPS, abs=0)

    def test_zero_speed_gives_nan_not_noise(self) -> None:
        kappa = curvature_from_derivatives(np.zeros((1, 2)), np.array([[1.0, 1.0]]), 0.0)
        assert np.isnan(kappa[0])


class TestProfile:
    def test_profile_samples_the_curve_evenly_ends_included(self) -> None:
        curve = BezierCurve(nodes_of("NNWNWW", CELL))
        profile = curvature_profile(curve, 7)
        # Even parameters in [0, 1]: to an ulp or two of 1, however they are spaced out.
        np.testing.assert_allclose(profile.t, np.linspace(0, 1, 7), rtol=0, atol=4 * EPS)
        # Exact: curvature_profile computes kappa by this very call on the same t.
        np.testing.assert_array_equal(profile.kappa, curve.curvature(profile.t))
        assert len(curvature_profile(curve).t) == 200
        first_t, first_kappa = profile.as_list()[0]
        assert first_t == pytest.approx(0.0, abs=4 * EPS)
        assert first_kappa == float(profile.kappa[0])  # exact: as_list only converts the double

    def test_undefined_curvature_is_null_in_the_profile(self) -> None:
        profile = curvature_profile(BezierCurve([[0.0, 0.0], [0.0, 0.0], [0.0, 1.0]]), 3)
        first_t, first_kappa = profile.as_list()[0]
        assert first_t == pytest.approx(0.0, abs=4 * EPS)
        assert first_kappa is None

    @pytest.mark.parametrize("samples", [1, 0, -5, 2.5, True, "200"])
    def test_bad_profile_samples_are_refused(self, samples: object) -> None:
        with pytest.raises(CurveError, match=r"^curve\.profile_samples: must be an integer >= 2"):
            curvature_profile(BezierCurve([[0.0, 0.0], [1.0, 0.0]]), samples)  # type: ignore


class TestSummary:
    @pytest.mark.parametrize("kind", KINDS)
    @pytest.mark.parametrize("moves", paths_4x4())
    def test_summary_agrees_with_brute_force_on_every_4x4_path(
        self, kind: str, moves: str
    ) -> None:
        curve = make_curve(nodes_of(moves, CELL), kind, cell_size_m=CELL)
        summary = summarize_curvature(curve)
        truth = dense_truth(curve)
        assert summary.sign_changes == truth["sign_changes"]
        assert summary.max == pytest.approx(truth["max"], rel=1e-9, abs=1e-12)
        assert summary.min == pytest.approx(truth["min"], rel=1e-9, abs=1e-12)
        # Exact: summarize_curvature defines max_abs as max(abs(top), abs(bottom)).
        assert summary.max_abs == max(abs(summary.max), abs(summary.min))
        assert summary.min_radius_m == pytest.approx(1.0 / summary.max_abs)

    @pytest.mark.parametrize("kind", KINDS)
    def test_summary_of_a_long_path_agrees_with_brute_force(self, kind: str) -> None:
        # 800 edges: a degree-800 Bézier (features shrink like 1/n near its ends, so the brute
        # force samples are Chebyshev-spaced) and a piecewise curve of ~400 corners.
        curve = make_curve(monotone_path(800, seed=8, cell=CELL), kind, cell_size_m=CELL)
        summary = summarize_curvature(curve)
        t = 0.5 * (1.0 - np.cos(np.linspace(0.0, np.pi, 200_001)))
        kappa = curve.curvature(t)
        sides = np.sign(kappa[np.abs(kappa) > 1e-9 / curve.length])
        assert summary.sign_changes == np.count_nonzero(sides[1:] != sides[:-1])
        assert summary.max == pytest.approx(kappa.max(), rel=1e-6)
        assert summary.min == pytest.approx(kappa.min(), rel=1e-6)
        assert summary.max >= kappa.max() - 1e-12  # never below what sampling sees
        assert summary.min <= kappa.min() + 1e-12

    @pytest.mark.parametrize("kind", KINDS)
    @pytest.mark.parametrize("moves", ["NNWNWW", "NWNWNW", "NNNWWW", "NWWNNW"])
    def test_bending_energy_matches_adaptive_quadrature(self, kind: str, moves: str) -> None:
        curve = make_curve(nodes_of(moves, CELL), kind, cell_size_m=CELL)

        def density(t: float) -> float:
            _, first, _ = curve.derivatives(t)
            return float(curve.curvature(t)[0] ** 2 * np.linalg.norm(first[0]))

        breaks = curve.breakpoints
        expected = sum(
            integrate.quad(density, a, b, epsabs=0, epsrel=1e-13, limit=200)[0]
            for a, b in itertools.pairwise(breaks)
        )
        assert summarize_curvature(curve).bending_energy == pytest.approx(expected, rel=1e-9)

    def test_s_curve_has_one_inflection(self) -> None:
        summary = summarize_curvature(BezierCurve([[0, 0], [1, 1], [2, -1], [3, 0.0]]))
        assert summary.sign_changes == 1
        assert summary.min < 0 < summary.max

    def test_straight_line_has_no_inflection_and_an_infinite_radius(self) -> None:
        rng = np.random.default_rng(5)
        spacing = np.sort(rng.uniform(0, 500, 301))  # collinear but unevenly spaced
        line = BezierCurve(np.c_[0.6 * spacing, -0.8 * spacing])
        summary = summarize_curvature(line)
        # Exact: summarize_curvature sets extremes within its zero tolerance to 0.0
        # (CURVATURE_ZERO_RTOL), and then min_radius_m to inf.
        assert (summary.max, summary.min, summary.max_abs, summary.sign_changes) == (0, 0, 0, 0)
        assert summary.min_radius_m == math.inf
        assert summary.bending_energy == pytest.approx(0.0, abs=STRAIGHT_ENERGY_ATOL)
        assert summary.as_dict()["min_radius_m"] is None

    def test_as_dict_has_the_plan_document_fields(self) -> None:
        summary = summarize_curvature(BezierCurve(nodes_of("NNWNWW", CELL)))
        assert list(summary.as_dict()) == [
            "max", "min", "max_abs", "sign_changes", "min_radius_m", "bending_energy",
        ]
        assert summary.curvature_range == summary.max - summary.min  # exact: its definition

    def test_three_dimensional_curve_turns_one_way(self) -> None:
        nodes = np.c_[nodes_of("NWNWNW", CELL), np.linspace(0, 3, 7)]
        summary = summarize_curvature(make_curve(nodes, "piecewise", cell_size_m=CELL))
        assert summary.sign_changes == 0
        assert summary.min >= 0.0 < summary.max

    def test_curve_stopping_with_a_turn_reports_unbounded_figures(self) -> None:
        # P0 = P1: kappa ~ -1 / t near the start, so the bending energy diverges.
        summary = summarize_curvature(BezierCurve([[0, 0], [0, 0], [0, 1], [1, 1.0]]))
        assert summary.max == pytest.approx(-2.0 / 3.0)  # at t = 1: a clockwise turn throughout
        # Near the start the curvature exceeds any bound; the summary reports the largest
        # that doubles still determine (the speed there is ~1e-4 of the curve's).
        # Exact: max_abs is max(abs(max), abs(min)); the diverging energy is inf, by design.
        assert summary.min == -summary.max_abs < -20.0
        assert summary.sign_changes == 0
        assert summary.bending_energy == math.inf
        assert summary.as_dict()["bending_energy"] is None

    def test_curve_stopping_on_a_straight_line_is_straight(self) -> None:
        summary = summarize_curvature(BezierCurve([[0, 0], [0, 0], [0, 2.0]]))
        # Exact: extremes within the zero tolerance are 0.0 (summarize_curvature).
        assert (summary.max_abs, summary.sign_changes) == (0, 0)
        assert summary.bending_energy == pytest.approx(0.0, abs=STRAIGHT_ENERGY_ATOL)


def test_profiles_share_their_parameters_but_not_their_curvature() -> None:
    left = curvature_profile(make_curve(nodes_of("NW"), cell_size_m=1.0), 50)
    right = curvature_profile(make_curve(nodes_of("WN"), cell_size_m=1.0), 50)
    # Even parameters in [0, 1]: to an ulp or two of 1, however they are spaced out.
    np.testing.assert_allclose(left.t, np.linspace(0.0, 1.0, 50), rtol=0, atol=4 * EPS)
    assert right.t is left.t  # shared: the very same read-only array
    np.testing.assert_allclose(left.kappa, -right.kappa[::-1], rtol=1e-12)
    with pytest.raises(ValueError, match="read-only"):
        left.t[0] = 0.5
