"""curveplan's planner: pure computation on numpy arrays.

The grid model (:class:`Grid`), the paper's permutation method, the exact lattice DP and
Dijkstra solvers behind one :func:`solve`, and the exact Pareto front (:func:`pareto_front`).
Every error is a :class:`PlannerError` (a ``ValueError``) whose message names the field.
"""

from planner.errors import GridError, PlannerError, TooManyPathsError, UnreachableError
from planner.grid import DIRECTION_ORDER, DIRECTIONS, MOVE_SETS, Grid
from planner.paths import TIE_RTOL, Path
from planner.permutation import arrangements
from planner.solve import METHODS, Solution, pareto_front, solve

__all__ = [
    "DIRECTIONS",
    "DIRECTION_ORDER",
    "METHODS",
    "MOVE_SETS",
    "TIE_RTOL",
    "Grid",
    "GridError",
    "Path",
    "PlannerError",
    "Solution",
    "TooManyPathsError",
    "UnreachableError",
    "arrangements",
    "pareto_front",
    "solve",
]
