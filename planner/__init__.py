"""curveplan's planner: pure computation on numpy arrays.

The grid model (:class:`Grid`), the paper's permutation method, the exact lattice DP and
Dijkstra solvers behind one :func:`solve`, and the exact Pareto front (:func:`pareto_front`).
Then the curve through the planned path: :func:`make_curve` builds either kind
(:class:`BezierCurve`, :class:`PiecewiseCurve`; both a :class:`Curve`), whose curvature
(:func:`summarize_curvature`, :func:`curvature_profile`) the tie-break ranks
(:func:`rank_by_curvature`) and whose waypoints lie at equal arc length (:class:`Waypoints`).
Zones on the map (:func:`polygon_zone`, :func:`circle_zone`) close nodes and edges or make them
dearer (:func:`apply_zones`), and the flown curve is kept clear of them (:func:`fly_clear`),
within the vehicle's turn radius (:func:`check_turns`) and climb limits (:func:`check_climb`).
The paper's future work, a lattice with altitude layers (:class:`SpaceGrid`), is solved by
:func:`solve_space` with the same methods (:mod:`planner.space`).
Every error is a :class:`PlannerError` (a ``ValueError``) carrying the ``field`` at fault and the
``reason``; its message is ``"<field>: <reason>"``.
"""

from planner.arclength import DEFAULT_MAX_WAYPOINTS, Waypoints, sample_by_arclength
from planner.bezier import BezierCurve
from planner.clearance import Clearance, Flight, check_turns, fly_clear, turn_radius
from planner.climb import ClimbCheck, check_climb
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
    ZoneError,
)
from planner.grid import Grid
from planner.moves import DIRECTION_ORDER, DIRECTIONS, MOVE_SETS
from planner.paths import TIE_RTOL, Path
from planner.permutation import arrangements
from planner.smoothing import PiecewiseCurve
from planner.solve import METHODS, Solution, pareto_front, solve
from planner.space.grid import SpaceGrid
from planner.space.solve import solve_space
from planner.tiebreak import CurveReport, TieBreak, rank_by_curvature
from planner.zoned_grid import ZonedGrid, apply_zones
from planner.zones import Zone, circle_zone, polygon_zone

__all__ = [
    "CURVE_KINDS",
    "DEFAULT_MAX_WAYPOINTS",
    "DIRECTIONS",
    "DIRECTION_ORDER",
    "METHODS",
    "MOVE_SETS",
    "TIE_RTOL",
    "BezierCurve",
    "Clearance",
    "ClimbCheck",
    "CurvatureProfile",
    "CurvatureSummary",
    "Curve",
    "CurveError",
    "CurveReport",
    "Flight",
    "Grid",
    "GridError",
    "Path",
    "PiecewiseCurve",
    "PlannerError",
    "Solution",
    "SpaceGrid",
    "TieBreak",
    "TooManyPathsError",
    "UnreachableError",
    "Waypoints",
    "Zone",
    "ZoneError",
    "ZonedGrid",
    "apply_zones",
    "arrangements",
    "check_climb",
    "check_turns",
    "circle_zone",
    "curvature_profile",
    "fly_clear",
    "make_curve",
    "pareto_front",
    "polygon_zone",
    "rank_by_curvature",
    "sample_by_arclength",
    "solve",
    "solve_space",
    "summarize_curvature",
    "turn_radius",
]
