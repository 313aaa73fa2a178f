"""curveplan's planner: pure computation on numpy arrays.

The grid model (:class:`Grid`), the paper's permutation method, the exact lattice DP and
Dijkstra solvers behind one :func:`solve`, and the exact Pareto front (:func:`pareto_front`).
Then the curve through the planned path: :func:`make_curve` builds either kind
(:class:`BezierCurve`, :class:`PiecewiseCurve`; both a :class:`Curve`), whose curvature
(:func:`summarize_curvature`, :func:`curvature_profile`) the tie-break ranks
(:func:`rank_by_curvature`) and whose waypoints lie at equal arc length (:class:`Waypoints`).
Every error is a :class:`PlannerError` (a ``ValueError``) carrying the ``field`` at fault and the
``reason``; its message is ``"<field>: <reason>"``.
"""

from planner.arclength import DEFAULT_MAX_WAYPOINTS, Waypoints, sample_by_arclength
from planner.bezier import BezierCurve
from planner.curvature import (
    CurvatureProfile,
    CurvatureSummary,
    curvature_profile,
    summarize_curvature,
)
from planner.curve import CURVE_KINDS, Curve, make_curve
from planner.errors import (
    CurveError,
    GridError,
    PlannerError,
    TooManyPathsError,
    UnreachableError,
)
from planner.grid import Grid
from planner.moves import DIRECTION_ORDER, DIRECTIONS, MOVE_SETS
from planner.paths import TIE_RTOL, Path
from planner.permutation import arrangements
from planner.smoothing import PiecewiseCurve
from planner.solve import METHODS, Solution, pareto_front, solve
from planner.tiebreak import CurveReport, TieBreak, rank_by_curvature

__all__ = [
    "CURVE_KINDS",
    "DEFAULT_MAX_WAYPOINTS",
    "DIRECTIONS",
    "DIRECTION_ORDER",
    "METHODS",
    "MOVE_SETS",
    "TIE_RTOL",
    "BezierCurve",
    "CurvatureProfile",
    "CurvatureSummary",
    "Curve",
    "CurveError",
    "CurveReport",
    "Grid",
    "GridError",
    "Path",
    "PiecewiseCurve",
    "PlannerError",
    "Solution",
    "TieBreak",
    "TooManyPathsError",
    "UnreachableError",
    "Waypoints",
    "arrangements",
    "curvature_profile",
    "make_curve",
    "pareto_front",
    "rank_by_curvature",
    "sample_by_arclength",
    "solve",
    "summarize_curvature",
]
