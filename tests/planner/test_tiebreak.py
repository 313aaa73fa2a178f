"""The paper's tie-break (section 4.2) on the 4 x 4 grid, against a brute-force ranking."""

from __future__ import annotations

import functools
import itertools

import numpy as np
import pytest

from planner.bezier import BezierCurve, bernstein_basis
from planner.curvature import summarize_curvature
from planner.curve import CurveError, make_curve
from planner.tiebreak import CRITERIA, SPACE_CRITERIA, CurveReport, rank_by_curvature

from .conftest import EPS, nodes_of

CELL = 10.0
#: How closely 100,001 samples pin a curve's curvature figures (they miss a peak by ~5e-9 of
#: it): figures of distinct 4 x 4 paths differ by 3e-3 or more, mirror images by rounding.
SAMPLED_RTOL = 1e-6


def nodes(moves: str, cell: float = CELL) -> np.ndarray:
    """The paper's lattice from node 1 (south-east): N is +1 row, W is +1 col;
    east = -col * cell, north = row * cell."""
    row = col = 0
    points = [(0.0, 0.0)]
    for move in moves:
        row, col = (row + 1, col) if move == "N" else (row, col + 1)
        points.append((-col * cell, row * cell))
    return np.array(points)


def brute_force_figures(moves: str, kind: str) -> tuple[int, float, float]:
    """Sign changes, range and peak of the curvature from 100,001 samples of the curve."""
    curve = make_curve(nodes(moves), kind, cell_size_m=CELL)
    kappa = curve.curvature(np.linspace(0.0, 1.0, 100_001))
    sides = np.sign(kappa[np.abs(kappa) > 1e-9 / curve.length])
    return (
        int(np.count_nonzero(sides[1:] != sides[:-1])),
        float(kappa.max() - kappa.min()),
        float(np.abs(kappa).max()),
    )


ALL_4X4 = sorted({"".join(p) for p in itertools.permutations("NNNWWW")})


class TestPaperExample:
    def test_the_l_shaped_path_beats_the_zigzag_on_sign_changes(self) -> None:
        l_turn, zigzag = nodes("NNNWWW"), nodes("NWNWNW")
        result = rank_by_curvature([zigzag, l_turn], kind="piecewise", cell_size_m=CELL)
        assert result.winner == 1
        assert result.order == (1, 0)
        assert result.decided_by == "sign_changes"
        assert result.reports[1].summary.sign_changes == 0  # one left turn
        assert result.reports[0].summary.sign_changes == 4  # five corners, alternating
        assert result.reports[0].summary.min < 0 < result.reports[0].summary.max
        # Exact: summarize_curvature sets extremes within its zero tolerance to 0.0.
        assert result.reports[1].summary.min == 0.0 < result.reports[1].summary.max

    def test_with_the_papers_single_bezier_the_l_wins_against_a_path_that_inflects(
        self,
    ) -> None:
        # The degree-6 Bézier of N W N W N W smooths every wiggle away (no inflection), so
        # against the zigzag the range decides; N N W W N W keeps two inflections.
        l_turn, wiggly = nodes("NNNWWW"), nodes("NNWWNW")
        result = rank_by_curvature([wiggly, l_turn], cell_size_m=CELL)
        assert (result.winner, result.decided_by) == (1, "sign_changes")
        assert [r.summary.sign_changes for r in result.reports] == [2, 0]

        zigzag = nodes("NWNWNW")
        result = rank_by_curvature([zigzag, l_turn], cell_size_m=CELL)
        assert [r.summary.sign_changes for r in result.reports] == [0, 0]
        assert result.decided_by == "curvature_range"
        ranges = [r.summary.curvature_range for r in result.reports]
        assert result.winner == int(np.argmin(ranges))

    def test_mirror_images_tie_and_the_index_decides(self) -> None:
        l_turn = nodes("NNNWWW")
        mirror = np.c_[-l_turn[:, 1], -l_turn[:, 0]]  # N <-> W: W W W N N N, turning right
        for kind in ("bezier", "piecewise"):
            first = rank_by_curvature([l_turn, mirror], kind=kind, cell_size_m=CELL)
            second = rank_by_curvature([mirror, l_turn], kind=kind, cell_size_m=CELL)
            assert (first.winner, first.decided_by) == (0, "index")
            assert (second.winner, second.decided_by) == (0, "index")
            a, b = (r.summary for r in first.reports)
            assert (a.max, a.min) == pytest.approx((-b.min, -b.max), rel=1e-12)

    @pytest.mark.parametrize("kind", ["bezier", "piecewise"])
    def test_ranking_of_all_twenty_paths_matches_brute_force(self, kind: str) -> None:
        result = rank_by_curvature([nodes(m) for m in ALL_4X4], kind=kind, cell_size_m=CELL)
        figures = [brute_force_figures(m, kind) for m in ALL_4X4]
        for i, report in enumerate(result.reports):
            changes, spread, peak = figures[i]
            assert report.summary.sign_changes == changes
            assert report.summary.curvature_range == pytest.approx(spread, rel=SAMPLED_RTOL)
            assert report.summary.max_abs == pytest.approx(peak, rel=SAMPLED_RTOL)

        # The order sorts by the criteria; figures equal to SAMPLED_RTOL (mirror pairs, and
        # corners of one shape) tie, and the index decides.
        def compare(i: int, j: int) -> int:
            for a, b in zip(figures[i], figures[j], strict=True):
                if a != pytest.approx(b, rel=SAMPLED_RTOL):
                    return -1 if a < b else 1
            return (i > j) - (i < j)

        expected = sorted(range(len(ALL_4X4)), key=functools.cmp_to_key(compare))
        assert list(result.order) == expected
        assert result.winner == result.order[0]


class TestReports:
    def test_every_candidate_is_reported_with_its_summary(self) -> None:
        result = rank_by_curvature([nodes("NWNWNW"), nodes("NNNWWW")], cell_size_m=CELL)
        document = result.as_dict()
        assert document["winner"] == result.winner
        assert document["decided_by"] in (*CRITERIA, "index")
        assert [c["index"] for c in document["candidates"]] == [0, 1]
        assert set(document["candidates"][0]["curvature"]) == {
            "max", "min", "max_abs", "sign_changes", "min_radius_m", "bending_energy",
        }

    def test_curve_report_has_the_plan_document_shape(self) -> None:
        path = nodes("NNWNWW")
        report = CurveReport(path, "bezier", cell_size_m=CELL, profile_samples=11)
        document = report.as_dict()
        assert list(document) == [
            "kind", "control_points", "length_m", "max_deviation_m", "curvature", "profile",
        ]
        assert document["kind"] == "bezier"
        assert document["control_points"] == path.tolist()  # exact: a copy of the nodes
        assert len(document["profile"]) == 11
        # The profile's parameters run from 0 to 1, to an ulp or two.
        assert document["profile"][0][0] == pytest.approx(0.0, abs=4 * EPS)
        assert document["profile"][-1][0] == pytest.approx(1.0, abs=4 * EPS)
        assert document["length_m"] == pytest.approx(report.curve.length)
        assert 0 < document["max_deviation_m"] < CELL

    def test_piecewise_report_lists_every_segment(self) -> None:
        report = CurveReport(nodes("NNNWWW"), "piecewise", cell_size_m=CELL)
        control_points = report.as_dict()["control_points"]
        assert np.array(control_points).shape == (4, 4, 2)
        assert report.max_deviation_m <= 0.2 * CELL

    def test_one_candidate_wins_alone(self) -> None:
        result = rank_by_curvature([nodes("NNNWWW")], cell_size_m=CELL)
        assert (result.winner, result.order, result.decided_by) == (0, (0,), "single candidate")


class TestBadInput:
    def test_no_candidates(self) -> None:
        with pytest.raises(CurveError, match=r"^candidates: needs at least one path"):
            rank_by_curvature([], cell_size_m=CELL)

    def test_bad_profile_samples_fail_before_any_work(self) -> None:
        with pytest.raises(CurveError, match=r"^curve\.profile_samples: must be an integer >= 2"):
            rank_by_curvature([nodes("NW")], cell_size_m=CELL, profile_samples=1)

    def test_unknown_kind(self) -> None:
        with pytest.raises(CurveError, match=r"^curve\.kind: unknown kind 'bspline'"):
            rank_by_curvature([nodes("NW")], kind="bspline", cell_size_m=CELL)

    def test_a_candidate_with_one_node(self) -> None:
        with pytest.raises(CurveError, match=r"^curve: needs at least 2 control points, got 1$"):
            rank_by_curvature([nodes("NW"), np.zeros((1, 2))], cell_size_m=CELL)


def test_tied_candidates_rank_as_if_each_were_alone() -> None:
    paths = [nodes_of("NWNWNW", 10.0), nodes_of("WNNWNW", 10.0), nodes_of("NNNWWW", 10.0)]
    ranked = rank_by_curvature(paths, cell_size_m=10.0)
    for report, path in zip(ranked.reports, paths, strict=True):
        # Exact: a report's summary is summarize_curvature(BezierCurve(nodes)), this same code.
        assert report.summary == summarize_curvature(BezierCurve(path))


def staircase(moves: str, cell: float = CELL, up: float = 0.0) -> np.ndarray:
    """Node positions of N / W / U moves (north, west, up one cell) from (0, 0, up)."""
    step = {"N": (0.0, cell, 0.0), "W": (-cell, 0.0, 0.0), "U": (0.0, 0.0, cell)}
    return np.cumsum([(0.0, 0.0, up)] + [step[m] for m in moves], axis=0)


def helix(radius: float, rise: float, turns: float) -> np.ndarray:
    """Control points of a degree-24 Bézier least-squares fitted to ``turns`` of the helix
    (a cos th, a sin th, b th): curvature a / (a^2 + b^2), torsion b / (a^2 + b^2)."""
    t = 0.5 - 0.5 * np.cos(np.pi * (np.arange(400) + 0.5) / 400)
    theta = 2.0 * np.pi * turns * t
    points = np.c_[radius * np.cos(theta), radius * np.sin(theta), rise * theta]
    return np.linalg.lstsq(bernstein_basis(24, t), points, rcond=None)[0]


class TestInSpace:
    @pytest.mark.parametrize("kind", ["bezier", "piecewise"])
    def test_level_candidates_rank_by_the_papers_rule_on_their_plane_curves(
        self, kind: str
    ) -> None:
        plane = [nodes(m) for m in ALL_4X4]
        level = [np.c_[p, np.full(len(p), 30.0)] for p in plane]
        flat, lifted = (rank_by_curvature(c, kind=kind, cell_size_m=CELL) for c in (plane, level))
        assert (lifted.order, lifted.decided_by) == (flat.order, flat.decided_by)
        assert lifted.reports[0].curve.dimension == 3  # the reports stay in space
        # The paper's example, lifted: the L beats the zigzag on sign changes, as in the plane.
        pair = [np.c_[nodes(m), np.full(7, 30.0)] for m in ("NWNWNW", "NNNWWW")]
        result = rank_by_curvature(pair, kind="piecewise", cell_size_m=CELL)
        assert (result.winner, result.decided_by) == (1, "sign_changes")

    def test_the_smallest_peak_curvature_wins_first(self) -> None:
        # One corner between two-cell legs (rounded at 0.6 cell) against three corners between
        # one-cell legs (each at most half a leg: sharper).
        one, three = staircase("NNUU"), staircase("NUNU")
        result = rank_by_curvature([three, one], kind="piecewise", cell_size_m=CELL)
        assert (result.winner, result.decided_by) == (1, "max_abs")
        peaks = [r.summary.max_abs for r in result.reports]
        assert peaks[1] < peaks[0]

    def test_then_the_smallest_bending_energy(self) -> None:
        # The same corner once and twice: equal peaks, twice the energy.
        once, twice = staircase("NNUU"), staircase("NNUUNN")
        result = rank_by_curvature([twice, once], kind="piecewise", cell_size_m=CELL)
        assert (result.winner, result.decided_by) == (1, "bending_energy")
        a, b = (r.summary for r in result.reports)
        assert a.max_abs == pytest.approx(b.max_abs, rel=1e-12)
        assert a.bending_energy == pytest.approx(2 * b.bending_energy, rel=1e-9)

    def test_then_the_smallest_integral_of_torsion_squared(self) -> None:
        # Two helices of curvature 0.4 and the same length (pi sqrt(5)): a = 2, b = 1 over half
        # a turn twists at 0.2, a = 0.5, b = 1 over a whole turn at 0.8.
        gentle, tight = helix(2.0, 1.0, 0.5), helix(0.5, 1.0, 1.0)
        result = rank_by_curvature([tight, gentle], cell_size_m=CELL)
        assert (result.winner, result.order, result.decided_by) == (1, (1, 0), "torsion_squared")
        squared = [r.summary.space.torsion_squared_integral for r in result.reports]
        length = np.pi * np.sqrt(5.0)
        assert squared == pytest.approx([0.64 * length, 0.04 * length], rel=1e-9)

    def test_mirror_images_tie_and_the_index_decides(self) -> None:
        path = staircase("NNUWWU")
        mirror = path * [-1.0, 1.0, 1.0]  # east <-> west: torsion changes sign, not its square
        for kind in ("bezier", "piecewise"):
            result = rank_by_curvature([path, mirror], kind=kind, cell_size_m=CELL)
            assert (result.winner, result.decided_by) == (0, "index")

    def test_one_candidate_that_climbs_ranks_all_by_the_space_criteria(self) -> None:
        # Level N N W W against a climbing path: the plane's sign_changes no longer applies.
        level, climbing = staircase("NNWW"), staircase("NNUU")
        result = rank_by_curvature([level, climbing], kind="piecewise", cell_size_m=CELL)
        # The same corner in another plane: equal peaks and energy, no torsion: the index.
        assert (result.winner, result.decided_by) == (0, "index")

    def test_candidates_of_both_dimensions_are_refused(self) -> None:
        with pytest.raises(CurveError, match=r"^candidates: mixes 2-D and 3-D paths"):
            rank_by_curvature([nodes("NW"), staircase("NU")], cell_size_m=CELL)

    def test_the_document_lists_every_candidate_s_torsion(self) -> None:
        result = rank_by_curvature([staircase("NUNU"), staircase("NNUU")], cell_size_m=CELL)
        curvature = result.as_dict()["candidates"][0]["curvature"]
        assert {"max_abs_torsion", "torsion_squared_integral", "max_climb_deg"} <= set(curvature)
        assert result.decided_by in SPACE_CRITERIA
