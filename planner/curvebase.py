"""The half of :class:`planner.curve.Curve` every curve kind derives the same way.

A curve kind supplies what only it knows: ``evaluate``, ``derivatives``, ``derivative_bounds``,
``breakpoints``, ``dimension``, ``control_points`` and ``stationary_speed``. From those,
:class:`CurveMethods` builds the rest (curvature, torsion, the cached analysis, arc length,
waypoints and the deviation from a path) once, for :class:`planner.bezier.BezierCurve` and
:class:`planner.smoothing.PiecewiseCurve` alike.

It lives in a module of its own because it needs :mod:`planner.arclength`,
:mod:`planner.curvature` and :mod:`planner.deviation`: it sits above all three and below the
curve kinds, which :mod:`planner.curve` sits above in turn, so the imports stay acyclic (the
order is drawn in :mod:`planner.curve`).
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from planner.arclength import (
    DEFAULT_MAX_WAYPOINTS,
    ArcLengthTable,
    Waypoints,
    sample_by_arclength,
)
from planner.curvature import CurveAnalysis, analyse, curvature_and_torsion, curve_curvature
from planner.deviation import max_deviation


class CurveMethods:
    """The :class:`planner.curve.Curve` methods built on a kind's own ``derivatives`` and
    ``stationary_speed`` (and, through :func:`planner.curvature.analyse`, its
    ``derivative_bounds`` and ``breakpoints``). A mixin: subclasses supply those."""

    #: Speeds at or below this (m per unit ``t``) count as stopped; each kind sets it.
    stationary_speed: float

    def curvature(self, t: ArrayLike) -> np.ndarray:
        """Curvature ``(m,)``, 1/m: signed in 2D and on a level 3D curve (left turn positive),
        a magnitude otherwise; NaN where the curve stops."""
        _, first, second = self.derivatives(t)
        return curve_curvature(self, first, second)

    def position_and_curvature(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Points ``(m, d)`` and curvature ``(m,)`` at ``t`` from one evaluation."""
        position, first, second = self.derivatives(t)
        return position, curve_curvature(self, first, second)

    def torsion(self, t: ArrayLike) -> np.ndarray:
        """Torsion ``(m,)``, 1/m; NaN where it is undefined (straight stretches, stops), 0 on a
        plane curve (:func:`planner.curvature.curvature_and_torsion`)."""
        return curvature_and_torsion(self, t)[1]

    @cached_property
    def analysis(self) -> CurveAnalysis:
        """Speed and curvature resolved piece by piece (:func:`planner.curvature.analyse`),
        computed once and kept."""
        return analyse(self)

    @property
    def arc_length_table(self) -> ArcLengthTable:
        """Arc length as a function of ``t`` and back, from :attr:`analysis`."""
        return self.analysis.arc_length_table

    @property
    def length(self) -> float:
        """Arc length, metres."""
        return self.arc_length_table.length

    def sample(
        self, *, spacing_m: float | None = None, count: int | None = None,
        max_waypoints: int = DEFAULT_MAX_WAYPOINTS,
    ) -> Waypoints:
        """Waypoints equally spaced by arc length (see :mod:`planner.arclength`)."""
        return sample_by_arclength(
            self, spacing_m=spacing_m, count=count, max_waypoints=max_waypoints
        )

    def max_deviation(self, polyline: ArrayLike) -> float:
        """Largest distance from the curve to ``polyline``
        (:func:`planner.deviation.max_deviation`)."""
        return max_deviation(self, polyline)
