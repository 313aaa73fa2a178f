r"""Arc length of a curve and waypoints equally spaced along it.

A drone flies waypoints, not parameters: equal steps in ``t`` are unequal steps in metres, so
curveplan places waypoints at equal *arc length*

.. math::

    s(t) = \int_0^t \lVert z'(\tau) \rVert \, d\tau, \qquad L = s(1).

How: the speed :math:`\lVert z' \rVert` is approximated piece by piece by Chebyshev
polynomials (:func:`planner.chebyshev.approximate`), each piece split in two until its trailing
coefficients fall below :data:`~planner.chebyshev.CHEBYSHEV_RTOL` of the function's size.
Integrating the polynomials gives :math:`s(t)` everywhere to about ``1e-13`` relative, and the
waypoints' ``t`` follow from a safeguarded Newton iteration on those polynomials, vectorised
over all waypoints, so that even 10,000 waypoints need no further evaluation of the curve
beyond their positions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache, cached_property
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.polynomial import chebyshev as cheb

from planner.chebyshev import (
    TRIGONOMETRIC_MAX_POINTS,
    ChebyshevPieces,
    chebyshev_cosines,
    chebyshev_values,
)
from planner.checks import check_integer, check_positive
from planner.errors import CurveError

if TYPE_CHECKING:
    # The protocol sits at the top (planner.curve); a type-only import runs nothing.
    from planner.curve import Curve

#: The most waypoints one request may produce unless the caller sets another limit.
DEFAULT_MAX_WAYPOINTS = 100_000
#: Newton stops when the arc-length residual is below this fraction of the curve's length.
NEWTON_RTOL = 1e-13
#: Points per piece in the table of first guesses for the arc-length inversion.
GUESS_GRID = 17
#: Newton steps at most; bisection alone would need about 50 from the piece's whole width.
NEWTON_MAX_STEPS = 60
#: A ratio L / spacing within this relative amount of an integer counts as that integer, so a
#: 10 m line at 2 m spacing gives 5 intervals even if its computed length is 10 + 1e-15.
INTERVAL_RTOL = 1e-10
#: Smallest normal double: the floor of Newton's tolerance, for a curve without length.
_TINY = float(np.finfo(float).tiny)


@cache
def _integration_matrices(q: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For series of ``q`` terms: the matrix ``(q, q + 1)`` taking coefficients to those of the
    antiderivative from -1, the even grid ``(GUESS_GRID,)`` on ``[-1, 1]`` and the matrix
    ``(q + 1, GUESS_GRID)`` evaluating the antiderivative there. Read-only."""
    integrate = cheb.chebint(np.eye(q), axis=1, lbnd=-1)
    grid = np.linspace(-1.0, 1.0, GUESS_GRID)
    tabulate = cheb.chebvander(grid, q).T
    for array in (integrate, grid, tabulate):
        array.flags.writeable = False
    return integrate, grid, tabulate


class ArcLengthTable:
    """Arc length ``s(t)`` of a curve, as integrated Chebyshev pieces of its speed.

    Built from a :class:`ChebyshevPieces` whose ``component`` is the speed.
    """

    def __init__(self, pieces: ChebyshevPieces, component: int = 0) -> None:
        self._breaks = pieces.breaks
        self._h = pieces.half_widths
        self._rows = pieces.rows
        self._speed = pieces.coefficients[:, :, component]  # by row, as the pieces share them
        integrate, _, _ = _integration_matrices(self._speed.shape[1])
        # Antiderivatives from x = -1, in units of x; times h they are metres.
        self._integral = self._speed @ integrate
        piece_lengths = self._h * self._integral.sum(axis=1)[self._rows]  # T_j(1) = 1
        self.cumulative = np.zeros(piece_lengths.size + 1)
        np.cumsum(piece_lengths, out=self.cumulative[1:])  # s at every break, from 0
        self.length = float(self.cumulative[-1])

    @cached_property
    def _guesses(self) -> tuple[np.ndarray, np.ndarray]:
        """``s(t)`` on a grid of every piece, ``(s, t)``, for first guesses: linear
        interpolation in it is within ~1e-3 of a piece, so Newton needs two or three steps
        from there. Built on first use: a tie-break's losers are never sampled."""
        _, grid, tabulate = _integration_matrices(self._speed.shape[1])
        along = (self._integral @ tabulate)[self._rows]
        guess_t = (self._breaks[:-1, None] + self._h[:, None] * (grid + 1.0)).ravel()
        guess_s = (self.cumulative[:-1, None] + self._h[:, None] * along).ravel()
        return guess_s, guess_t

    def approximate_parameters(self, s: np.ndarray) -> np.ndarray:
        """Parameters at arc positions ``s`` to about 1e-3 of a piece: enough to place samples
        evenly, and the first guess of :meth:`parameters`."""
        guess_s, guess_t = self._guesses
        return np.interp(s, guess_s, guess_t)

    def arc_length(self, t: np.ndarray) -> np.ndarray:
        """``s(t)`` in metres for parameters ``t`` ``(m,)``."""
        t = np.asarray(t, float)
        piece = self._breaks[1:-1].searchsorted(t, side="right")  # inner breaks at or before t
        x = ((t - self._breaks[piece]) / self._h[piece] - 1.0).clip(-1.0, 1.0)
        return self.cumulative[piece] + self._h[piece] * chebyshev_values(
            x, self._integral[self._rows[piece]].T
        )

    def parameters(self, s: np.ndarray) -> np.ndarray:
        """The parameters ``t`` ``(m,)`` at arc positions ``s`` ``(m,)``, metres.

        Newton's method on the piece's polynomial ``s(x)``, kept inside a bracket that shrinks
        every step (bisection whenever Newton would leave it or the speed is not positive).
        """
        s = np.asarray(s, float).clip(0.0, self.length)
        piece = (np.searchsorted(self.cumulative, s, side="right") - 1).clip(0, self._h.size - 1)
        h = self._h[piece]
        target = (s - self.cumulative[piece]) / h
        row = self._rows[piece]
        integral, speed = self._integral[row], self._speed[row]
        terms = integral.shape[1]
        x = ((self.approximate_parameters(s) - self._breaks[piece]) / h - 1.0).clip(-1.0, 1.0)
        lo, hi = np.full_like(x, -1.0), np.ones_like(x)
        tolerance = NEWTON_RTOL * max(self.length, _TINY)
        active = np.arange(x.size)
        for _ in range(NEWTON_MAX_STEPS):
            xa = x[active]
            # Few points: one matrix of T_j(x) serves s(x) and, in its first columns, s'(x)
            # (what chebyshev_values would compute twice); many points: Clenshaw, twice.
            few = xa.size <= TRIGONOMETRIC_MAX_POINTS
            if few:
                cosines = chebyshev_cosines(xa, terms)
                residual = (cosines * integral[active]).sum(axis=1) - target[active]
            else:
                residual = chebyshev_values(xa, integral.T[:, active]) - target[active]
            moving = np.abs(residual) * h[active] > tolerance
            active, xa, residual = active[moving], xa[moving], residual[moving]
            if not active.size:
                break
            hi[active] = np.where(residual > 0, xa, hi[active])
            lo[active] = np.where(residual < 0, xa, lo[active])
            if few:
                slope = (cosines[moving, : terms - 1] * speed[active]).sum(axis=1)
            else:
                slope = chebyshev_values(xa, speed.T[:, active])
            with np.errstate(divide="ignore", invalid="ignore"):
                step = xa - residual / slope
            inside = (slope > 0) & (step >= lo[active]) & (step <= hi[active])
            x[active] = np.where(inside, step, 0.5 * (lo[active] + hi[active]))
        return self._breaks[piece] + (x + 1.0) * h


@dataclass(frozen=True)
class Waypoints:
    """Waypoints equally spaced along a curve by arc length.

    Attributes:
        position: ``(m, d)`` east, north[, up] metres; the first and last are the curve's ends.
        s: ``(m,)`` arc position of each, metres from the start.
        t: ``(m,)`` curve parameter of each.
        kappa: ``(m,)`` curvature there, 1/m (NaN where the curve stops, see
            :func:`planner.curvature.curvature_from_derivatives`).
        spacing_m: the spacing used, ``L / intervals``: never more than the one asked for.
        length_m: the curve's length ``L``.
    """

    position: np.ndarray
    s: np.ndarray
    t: np.ndarray
    kappa: np.ndarray
    spacing_m: float
    length_m: float

    def __len__(self) -> int:
        return int(self.s.size)

    def as_dict(self) -> list[dict[str, Any]]:
        """The plan document's ``"waypoints"``: ``seq`` from 0, ``up_m`` only in 3D, and
        ``kappa`` null where the curvature is undefined."""
        axes = ("east_m", "north_m", "up_m")[: self.position.shape[1]]
        # JSON takes Python floats: tolist() gives them, an array at a time.
        return [
            {
                "seq": seq,
                **dict(zip(axes, point, strict=True)),
                "s_m": s,
                "kappa": k if math.isfinite(k) else None,
            }
            for seq, (point, s, k) in enumerate(
                zip(self.position.tolist(), self.s.tolist(), self.kappa.tolist(), strict=True)
            )
        ]


def _intervals(length: float, spacing_m: float | None, count: int | None, limit: int) -> int:
    """The number of equal intervals the request asks for, checked against ``limit``."""
    if (spacing_m is None) == (count is None):
        which = "both" if count is not None else "neither"
        raise CurveError("waypoints", f"give exactly one of spacing_m or count, got {which}")
    if count is not None:
        count = check_integer("waypoints.count", count, 2, CurveError)
        if count > limit:
            raise CurveError(
                "waypoints.count", f"asks for {count} waypoints, more than the limit of {limit}"
            )
        return count - 1
    spacing = check_positive("waypoints.spacing_m", spacing_m, CurveError)
    ratio = length / spacing
    intervals = max(1, math.ceil(ratio * (1.0 - INTERVAL_RTOL))) if math.isfinite(ratio) else None
    if intervals is None or intervals + 1 > limit:
        # A ratio past the largest double is still reported by its order of magnitude.
        magnitude = round(math.log10(length) - math.log10(spacing))
        produced = f"{intervals + 1}" if intervals is not None else f"about 1e+{magnitude}"
        raise CurveError(
            "waypoints.spacing_m",
            f"would produce {produced} waypoints, more than the limit of {limit}",
        )
    return intervals


def sample_by_arclength(
    curve: Curve,
    *,
    spacing_m: float | None = None,
    count: int | None = None,
    max_waypoints: int = DEFAULT_MAX_WAYPOINTS,
) -> Waypoints:
    r"""Waypoints equally spaced along ``curve`` by arc length; give ``spacing_m`` or ``count``.

    With ``spacing_m`` the spacing used is :math:`L / \lceil L / \text{spacing} \rceil`, so
    every interval is equal and none is longer than asked. With ``count`` (>= 2) both ends are
    among the ``count`` waypoints. The first and last waypoints are the curve's ends exactly.

    >>> from planner.bezier import BezierCurve
    >>> line = BezierCurve([[0.0, 0.0], [0.0, 10.0]])
    >>> sample_by_arclength(line, spacing_m=3.0).s.round(6).tolist()
    [0.0, 2.5, 5.0, 7.5, 10.0]
    """
    max_waypoints = check_integer("waypoints.max_waypoints", max_waypoints, 2, CurveError)
    table = curve.arc_length_table
    length = table.length
    intervals = _intervals(length, spacing_m, count, max_waypoints)
    if not length > 0.0:
        raise CurveError("curve.control_points", "the curve has zero length, nothing to sample")
    spacing = length / intervals
    s = np.arange(intervals + 1) * spacing
    s[-1] = length
    t = table.parameters(s)
    t[0], t[-1] = 0.0, 1.0
    position, kappa = curve.position_and_curvature(t)
    return Waypoints(
        position=position, s=s, t=t, kappa=kappa, spacing_m=spacing, length_m=length
    )
