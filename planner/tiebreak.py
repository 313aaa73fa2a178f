"""The paper's tie-break (section 4.2): among equally cheap paths, fly the smoothest curve.

Equal cost does not mean equal flight: the paper compares the curvature profiles of tied
paths and prefers the one that turns one way only, with the smaller swing of curvature. The
ranking of level candidates (2D paths, or 3D paths all at one altitude: plane curves, whose
curvature is signed), criterion by criterion (:data:`CRITERIA`):

1. fewest curvature sign changes (inflections: switches between left and right turns),
2. smallest curvature range ``max - min``,
3. smallest peak ``max |kappa|``,
4. the candidate's index (a deterministic last resort).

Off the plane signed curvature has no meaning (a left turn seen from above is a right turn
seen from below), so as soon as one candidate leaves its altitude every candidate is ranked by
the space criteria (:data:`SPACE_CRITERIA`):

1. smallest peak ``max |kappa|``,
2. smallest bending energy ``int kappa^2 ds``,
3. smallest integral of the torsion squared ``int tau^2 ds`` (the less the curve twists),
4. the candidate's index.

Floats compare equal within :data:`RANK_RTOL`, so two mirror images (which have the same
figures up to rounding) are tied and the index decides; a figure no number gives (NaN: a curve
that never moves) ranks last. Every candidate's report is kept, so a user sees why one won
(:attr:`TieBreak.decided_by`).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

from numpy.typing import ArrayLike

from planner.bezier import shared_bands
from planner.checks import as_points
from planner.curvature import (
    DEFAULT_PROFILE_SAMPLES,
    CurvatureProfile,
    CurvatureSummary,
    check_profile_samples,
    curvature_profile,
    is_level,
    summarize_curvature,
)
from planner.curve import make_curve
from planner.errors import CurveError

#: Relative tolerance for comparing curvature figures: far above their numerical error
#: (~1e-12 relative) and far below any difference a pilot would feel.
RANK_RTOL = 1e-9
#: The criteria for level candidates in order, as :attr:`TieBreak.decided_by` names them.
CRITERIA = ("sign_changes", "curvature_range", "max_abs")
#: The criteria when a candidate climbs or descends, in order.
SPACE_CRITERIA = ("max_abs", "bending_energy", "torsion_squared")


class CurveReport:
    """A path's curve and everything the plan document says about it; figures are computed
    on first use (the tie-break needs only the summary of each candidate).

    Args:
        nodes: the path's node positions ``(n, 2 | 3)``, metres.
        kind: ``"bezier"`` or ``"piecewise"`` (:func:`planner.curve.make_curve`).
        cell_size_m: the grid's cell size.
        profile_samples: points in the displayed curvature profile.
    """

    def __init__(
        self,
        nodes: ArrayLike,
        kind: str = "bezier",
        *,
        cell_size_m: float,
        profile_samples: int = DEFAULT_PROFILE_SAMPLES,
    ) -> None:
        self.nodes = as_points(nodes, "path.nodes")
        self.curve = make_curve(self.nodes, kind, cell_size_m=cell_size_m)
        # Checked now, so a bad request fails before any figure is computed.
        self.profile_samples = check_profile_samples(profile_samples)

    @cached_property
    def summary(self) -> CurvatureSummary:
        return summarize_curvature(self.curve)

    @cached_property
    def profile(self) -> CurvatureProfile:
        return curvature_profile(self.curve, self.profile_samples)

    @property
    def length_m(self) -> float:
        return self.curve.length

    @cached_property
    def max_deviation_m(self) -> float:
        """How far the curve strays from the planned path (the polyline through the nodes)."""
        return self.curve.max_deviation(self.nodes)

    def as_dict(self) -> dict[str, Any]:
        """The plan document's ``"curve"`` object."""
        return {
            "kind": self.curve.kind,
            "control_points": self.curve.control_points.tolist(),
            "length_m": self.length_m,
            "max_deviation_m": self.max_deviation_m,
            "curvature": self.summary.as_dict(),
            "profile": self.profile.as_list(),
        }


@dataclass(frozen=True)
class TieBreak:
    """The outcome of :func:`rank_by_curvature`.

    Attributes:
        winner: index of the chosen candidate.
        order: every candidate's index, best first.
        reports: one :class:`CurveReport` per candidate, in the candidates' order.
        decided_by: the criterion that put the winner ahead of the runner-up (one of
            :data:`CRITERIA` or :data:`SPACE_CRITERIA`, ``"index"`` when all figures tie,
            ``"single candidate"``).
    """

    winner: int
    order: tuple[int, ...]
    reports: tuple[CurveReport, ...]
    decided_by: str

    def as_dict(self) -> dict[str, Any]:
        """``winner``, ``order``, ``decided_by`` and each candidate's curvature summary."""
        return {
            "winner": self.winner,
            "order": list(self.order),
            "decided_by": self.decided_by,
            "candidates": [
                {"index": i, "curvature": report.summary.as_dict()}
                for i, report in enumerate(self.reports)
            ],
        }


def _figures(summary: CurvatureSummary, level: bool) -> tuple[float, ...]:
    """The figures :data:`CRITERIA` (``level``) or :data:`SPACE_CRITERIA` name, NaN as inf."""
    if level:
        figures = (summary.sign_changes, summary.curvature_range, summary.max_abs)
    else:
        assert summary.space is not None  # one is not level: all are 3D (rank_by_curvature)
        figures = (summary.max_abs, summary.bending_energy,
                   summary.space.torsion_squared_integral)
    return tuple(math.inf if math.isnan(f) else f for f in figures)


def _differs(a: float, b: float) -> int:
    """-1, 0 or 1 as ``a`` is clearly smaller, about equal, or clearly larger than ``b``."""
    if a == b or abs(a - b) <= RANK_RTOL * max(abs(a), abs(b)):  # a == b: inf ties inf
        return 0
    return -1 if a < b else 1


def _first_difference(a: CurvatureSummary, b: CurvatureSummary, level: bool) -> tuple[int, str]:
    names = CRITERIA if level else SPACE_CRITERIA
    for name, x, y in zip(names, _figures(a, level), _figures(b, level), strict=True):
        verdict = _differs(x, y)
        if verdict:
            return verdict, name
    return 0, "index"


def rank_by_curvature(
    candidates: Sequence[ArrayLike],
    *,
    kind: str = "bezier",
    cell_size_m: float,
    profile_samples: int = DEFAULT_PROFILE_SAMPLES,
) -> TieBreak:
    """Rank equally cheap paths by their curves' curvature (module docstring: the plane's
    criteria if every candidate is level, the space criteria otherwise) and pick one.

    Args:
        candidates: each path's node positions ``(n_k, 2 | 3)``, metres.
        kind: the curve kind built for every candidate.
        cell_size_m: the grid's cell size.
        profile_samples: points in each candidate's displayed profile.

    >>> cell = 1.0
    >>> l_turn = [[0, 0], [0, 1], [0, 2], [-1, 2], [-2, 2]]     # N N W W
    >>> zigzag = [[0, 0], [0, 1], [-1, 1], [-1, 2], [-2, 2]]    # N W N W
    >>> result = rank_by_curvature([zigzag, l_turn], kind="piecewise", cell_size_m=cell)
    >>> result.winner, result.decided_by, [r.summary.sign_changes for r in result.reports]
    (1, 'sign_changes', [2, 0])
    """
    if len(candidates) == 0:
        raise CurveError("candidates", "needs at least one path to choose from")
    reports = tuple(
        CurveReport(nodes, kind, cell_size_m=cell_size_m, profile_samples=profile_samples)
        for nodes in candidates
    )

    if len({report.curve.dimension for report in reports}) > 1:
        raise CurveError("candidates", "mixes 2-D and 3-D paths; tied paths share their lattice")
    level = all(is_level(report.curve) for report in reports)

    def compare(i: int, j: int) -> int:
        verdict, _ = _first_difference(reports[i].summary, reports[j].summary, level)
        return verdict or (i > j) - (i < j)

    if len(reports) == 1:
        return TieBreak(winner=0, order=(0,), reports=reports, decided_by="single candidate")
    with shared_bands():  # the candidates' curves share a degree and their first parameters
        order = tuple(sorted(range(len(reports)), key=functools.cmp_to_key(compare)))
    first, second = (reports[k].summary for k in order[:2])
    decided_by = _first_difference(first, second, level)[1]
    return TieBreak(winner=order[0], order=order, reports=reports, decided_by=decided_by)
