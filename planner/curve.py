"""The top of the curve modules: the interface both curve kinds share, and the factory.

A curve turns the planned path (its nodes, east/north[/up] metres) into something a drone can
fly. Two kinds exist and both satisfy :class:`Curve`:

* ``"bezier"`` (:class:`planner.bezier.BezierCurve`): the paper's single curve with every path
  node as a control point (eq. 5). It is smooth, but at high degree it drifts away from the
  planned cells (about three cells at a thousand edges); :meth:`Curve.max_deviation` reports
  how far.
* ``"piecewise"`` (:class:`planner.smoothing.PiecewiseCurve`): straight runs joined by rounded
  corners, within 0.2 cells of the path at any length.

Both kinds derive curvature, arc length, waypoints and the deviation from a path the same way
from their own derivatives: those methods live once in :class:`planner.curvebase.CurveMethods`.

Every bad input raises :class:`planner.errors.CurveError`; its message starts with the field
as the plan request names it (``waypoints.spacing_m: must be a positive finite number, got
-1.0``).

The curve modules import one another in one direction only, each importing only those listed
before it here (``tests/planner/test_layering.py`` holds them to it)::

    planner.errors      the exception tree, CurveError among it
    planner.checks      input checks (points, parameters, numbers, cell size)
    planner.chebyshev   adaptive Chebyshev pieces of a function on [0, 1]
    planner.arclength   arc length from the speed's pieces; waypoints at equal spacing
    planner.curvature   the curvature formula, its profile, the adaptive analysis, the summary
    planner.deviation   exact distance to a polyline; the curve's largest deviation from it
    planner.curvebase   the methods every kind derives from its own derivatives
    planner.bezier      the Bézier curve of any degree
    planner.smoothing   the piecewise curve: straight runs and rounded corners
    planner.curve       this module: the Curve protocol and make_curve
    planner.tiebreak    the paper's tie-break among equally cheap paths' curves
    planner.clearance   the flown curve against the zones and the vehicle's turn radius
    planner.climb       the flown curve against the vehicle's climb and descent limits

They may also import the grid's modules that import no curve module (``planner.zones``, whose
zones the clearance measures against). A lower module that names :class:`Curve` in an
annotation imports it only for type checkers (``if TYPE_CHECKING:``), which runs nothing. The
service imports :class:`~planner.errors.CurveError` from here, beside the curves that raise it.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from planner.arclength import ArcLengthTable, Waypoints
from planner.bezier import BezierCurve
from planner.checks import check_cell_size
from planner.curvature import CurveAnalysis
from planner.errors import CurveError
from planner.smoothing import PiecewiseCurve

__all__ = [
    "CURVE_KINDS",
    "Curve",
    "CurveError",
    "make_curve",
]

#: The curve kinds :func:`make_curve` builds, as the request's ``curve.kind`` names them.
CURVE_KINDS = ("bezier", "piecewise")


@runtime_checkable
class Curve(Protocol):
    """The interface both curve kinds share. Parameters ``t`` run over ``[0, 1]``."""

    kind: str
    #: Speeds at or below this (m per unit ``t``) count as stopped: the curvature is NaN there.
    stationary_speed: float
    #: A label per interval between :attr:`breakpoints`, numbered from 0 in the order they
    #: first occur; intervals of one label are translated copies of one another, analysed once.
    #: None: no interval is a copy of another.
    shapes: np.ndarray | None

    @property
    def control_points(self) -> np.ndarray:
        """Read-only control points: ``(n + 1, d)`` for a Bézier, ``(segments, 4, d)`` else."""
        ...

    @property
    def dimension(self) -> int:
        """2 (east, north) or 3 (east, north, up)."""
        ...

    @property
    def breakpoints(self) -> np.ndarray:
        """Increasing parameters from 0 to 1 between which the curve is one smooth polynomial
        piece that a few dozen samples resolve; numerics (length, curvature summary, deviation)
        start from these pieces and refine where needed."""
        ...

    @property
    def analysis(self) -> CurveAnalysis:
        """Speed and curvature resolved piece by piece (:func:`planner.curvature.analyse`),
        computed once and kept."""
        ...

    @property
    def arc_length_table(self) -> ArcLengthTable:
        """Arc length as a function of ``t`` and back (see :mod:`planner.arclength`)."""
        ...

    @property
    def length(self) -> float:
        """Arc length in metres."""
        ...

    def evaluate(self, t: ArrayLike) -> np.ndarray:
        """Points ``(m, d)`` at parameters ``t`` of shape ``(m,)``."""
        ...

    def derivatives(self, t: ArrayLike, order: int = 2) -> tuple[np.ndarray, ...]:
        """Position and the derivatives with respect to ``t`` up to ``order`` (2 or 3), each
        ``(m, d)``."""
        ...

    def curvature(self, t: ArrayLike) -> np.ndarray:
        """Curvature ``(m,)`` in 1/m: signed in 2D and on a level 3D curve (left turn
        positive), its magnitude on any other 3D curve."""
        ...

    def torsion(self, t: ArrayLike) -> np.ndarray:
        """Torsion ``(m,)`` in 1/m of a 3D curve; NaN where it is undefined (where
        :math:`z' \\times z''` vanishes: a straight stretch, or where the curve stops)."""
        ...

    def position_and_curvature(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`evaluate` and :meth:`curvature` together, for the price of one evaluation."""
        ...

    def derivative_bounds(self, t: ArrayLike, order: int = 2) -> tuple[np.ndarray, ...]:
        """Upper bounds ``(m,)`` on the size of the derivatives up to ``order`` near ``t``, from
        the control points; they set the rounding error of the computed curvature (and
        torsion)."""
        ...

    def sample(
        self, *, spacing_m: float | None = None, count: int | None = None,
        max_waypoints: int = ...,
    ) -> Waypoints:
        """Waypoints equally spaced by arc length (see :mod:`planner.arclength`)."""
        ...

    def max_deviation(self, polyline: ArrayLike) -> float:
        """Largest distance in metres from the curve to ``polyline`` (see
        :func:`planner.deviation.max_deviation`)."""
        ...


def make_curve(points: ArrayLike, kind: str = "bezier", *, cell_size_m: float) -> Curve:
    """Build the curve of kind ``kind`` through a planned path's node positions.

    Args:
        points: the path's nodes ``(n, 2)`` or ``(n, 3)``, metres, start first.
        kind: ``"bezier"`` (every node a control point) or ``"piecewise"`` (rounded corners).
        cell_size_m: the grid's cell size; the piecewise kind sizes its corners from it.

    >>> path = [[0.0, 0.0], [0.0, 1.0], [-1.0, 1.0]]
    >>> make_curve(path, "piecewise", cell_size_m=1.0).max_deviation(path) <= 0.2
    True
    """
    cell = check_cell_size(cell_size_m)
    if kind == "bezier":
        return BezierCurve(points)
    if kind == "piecewise":
        return PiecewiseCurve.through(points, cell_size_m=cell)
    raise CurveError("curve.kind", f"unknown kind {kind!r}; expected one of {CURVE_KINDS}")
