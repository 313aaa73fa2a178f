r"""Curvature of a curve: the formula, the sampled profile and the summary the tie-break ranks.

The paper's eq. 10, signed in the east/north frame so a left (counter-clockwise) turn is
positive; in 3D its magnitude:

.. math::

    \kappa(t) = \frac{x' y'' - y' x''}{\lVert z' \rVert^3} \quad (2D), \qquad
    \kappa(t) = \frac{\lVert z' \times z'' \rVert}{\lVert z' \rVert^3} \quad (3D).

Where the curve stops (:math:`z' = 0`, e.g. a Bézier whose first two control points
coincide) the tangent and so the curvature are undefined; curveplan reports NaN there (null in
JSON) rather than a number made of rounding noise. If the curve stops on a straight line its
curvature nearby is 0; if it stops with a turn the curvature grows without bound there, and
the summary says so with an infinite bending energy (see :func:`summarize_curvature`).

The summary does not come from the 200 display samples: one adaptive pass
(:func:`analyse`) approximates speed, curvature and :math:`\kappa^2 \lVert z' \rVert`
together by Chebyshev pieces fine enough to resolve every turn, and the extremes, the
inflections and the bending energy are read from those pieces.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cache, lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.polynomial import chebyshev as cheb

from planner.arclength import ArcLengthTable
from planner.chebyshev import ChebyshevPieces, approximate, chebyshev_values
from planner.checks import check_integer
from planner.errors import CurveError

if TYPE_CHECKING:
    # The protocol sits at the top (planner.curve); a type-only import runs nothing.
    from planner.curve import Curve

#: Curvature below this many times ``1 / length`` in magnitude is zero (a radius a billion
#: times the curve's length), as is curvature within its rounding error
#: (:func:`curvature_rounding`): a straight line then has no inflections, and no turn a drone
#: could notice is lost.
CURVATURE_ZERO_RTOL = 1e-9
#: Points per piece where the summary reads the curvature approximation (ends included).
SUMMARY_GRID = 65
#: Newton steps locating the extreme curvature on its piece, from the best grid point (within
#: 1/64 of the piece): each roughly squares the error until it reaches EXTREMUM_STEP^2, and the
#: value, flat at an extreme, is then exact to rounding (a fourth step changes it by at most
#: 2e-16 of the largest curvature, over hundreds of random curves and paths of every length).
EXTREMUM_NEWTON_STEPS = 3
#: Spacing (in the piece's coordinate) of the three values that give slope and bend: small
#: enough for a 1e-8 location, large enough that their differences are far above rounding.
EXTREMUM_STEP = 1e-4
#: A Newton step never jumps further than one grid spacing: the grid already bracketed it.
EXTREMUM_MAX_STEP = 2.0 / 64
#: Curvature whose rounding error exceeds this many times ``1 / length`` is undetermined
#: (it happens only next to a point where the curve stops, see :func:`_curvature_along`).
CURVATURE_UNDETERMINED = 1e-3
#: A piece's polynomial is within this many times its acceptance tolerance of the function.
APPROXIMATION_MARGIN = 16.0
#: Rounding units charged to each derivative sum (their terms are few that matter, a few
#: hundred at degree 2000, and rounding errors add up like a random walk).
ROUNDING_ULPS = 64.0
#: Default number of points in the displayed curvature profile.
DEFAULT_PROFILE_SAMPLES = 200
#: Double rounding unit: the relative rounding of each term of a derivative's sum.
_EPS = float(np.finfo(float).eps)


def curvature_from_derivatives(
    first: np.ndarray, second: np.ndarray, stationary_speed: float
) -> np.ndarray:
    r"""Curvature ``(m,)`` from first and second derivatives, each ``(m, d)``.

    Signed in 2D, a magnitude in 3D; NaN where :math:`\lVert z' \rVert` is at or below
    ``stationary_speed`` (the curve stops, the tangent is undefined).

    >>> curvature_from_derivatives(np.array([[1.0, 0.0]]), np.array([[0.0, 2.0]]), 1e-12)
    array([2.])
    """
    return _speed_cube_and_curvature(first, second, stationary_speed)[2]


def _speed_cube_and_curvature(
    first: np.ndarray, second: np.ndarray, stationary_speed: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Speed, its cube (which :func:`curvature_rounding` needs too) and curvature, ``(m,)``."""
    speed = np.sqrt(np.einsum("md,md->m", first, first))
    if first.shape[1] == 2:
        cross = first[:, 0] * second[:, 1] - first[:, 1] * second[:, 0]
    else:
        cross = np.linalg.norm(np.cross(first, second), axis=1)
    cube = speed**3
    # Divided only where the curve moves (NaN elsewhere): nothing is divided by zero, so there
    # is no warning to silence.
    kappa = np.divide(cross, cube, out=np.full(speed.shape, np.nan), where=speed > stationary_speed)
    return speed, cube, kappa


@dataclass(frozen=True)
class CurveAnalysis:
    r"""Speed, curvature and bending-energy density of a curve as Chebyshev pieces.

    Components of ``pieces``: 0 the speed, 1 the curvature, 2 :math:`\kappa^2 \lVert z' \rVert`.
    """

    pieces: ChebyshevPieces
    arc_length_table: ArcLengthTable


def curvature_rounding(
    speed: np.ndarray,
    speed_cubed: np.ndarray,
    second: np.ndarray,
    bounds: tuple[np.ndarray, np.ndarray],
) -> tuple[np.ndarray, np.ndarray]:
    r"""Bounds ``(m,)`` on the rounding errors of the computed speed and curvature, from the
    speed :math:`\lVert z' \rVert` ``(m,)``, its cube (which the curvature needed too) and the
    second derivative ``(m, d)``.

    A derivative summed from control points bounded by :math:`H` carries an error of about
    :math:`\epsilon H` whatever its own size (a straight line's :math:`z''` may cancel to
    almost nothing), so

    .. math::

        \delta\lVert z' \rVert \approx \epsilon H_1, \qquad
        \delta\kappa \approx \epsilon \, \frac{H_2 \lVert z' \rVert + H_1 \lVert z'' \rVert}
                                            {\lVert z' \rVert^3},

    times :data:`ROUNDING_ULPS` for the sums' length. ``bounds`` is :math:`(H_1, H_2)` per
    parameter (:meth:`planner.curve.Curve.derivative_bounds`).
    """
    h1, h2 = bounds
    acceleration = np.sqrt(np.einsum("md,md->m", second, second))
    unit = ROUNDING_ULPS * _EPS
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa_error = unit * (h2 * speed + h1 * acceleration) / speed_cubed
    return unit * h1, kappa_error


def analyse(curve: Curve) -> CurveAnalysis:
    """One adaptive pass over ``curve`` resolving its speed and curvature (see module doc)."""

    def speed_curvature_energy(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        _, first, second = curve.derivatives(t)
        speed, cube, kappa = _speed_cube_and_curvature(first, second, curve.stationary_speed)
        speed_error, kappa_error = curvature_rounding(
            speed, cube, second, curve.derivative_bounds(t)
        )
        # Columns: 0 the speed, 1 the curvature, 2 the bending-energy density (errors alike).
        values, errors = np.empty((t.size, 3)), np.empty((t.size, 3))
        values[:, 0], values[:, 1], errors[:, 0], errors[:, 1] = (
            speed, kappa, speed_error, kappa_error
        )
        square = kappa**2
        np.multiply(square, speed, out=values[:, 2])
        errors[:, 2] = 2.0 * np.abs(kappa) * kappa_error * speed + square * speed_error
        return values, errors

    pieces = approximate(speed_curvature_energy, curve.breakpoints)
    return CurveAnalysis(pieces=pieces, arc_length_table=ArcLengthTable(pieces, component=0))


@dataclass(frozen=True)
class CurvatureProfile:
    """Curvature sampled at evenly spaced parameters, for display: ``t`` and ``kappa`` ``(m,)``."""

    t: np.ndarray
    kappa: np.ndarray

    def as_list(self) -> list[list[float | None]]:
        """``[[t, kappa], ...]`` with null where the curvature is undefined."""
        # JSON takes Python floats: tolist() gives them, an array at a time.
        pairs = zip(self.t.tolist(), self.kappa.tolist(), strict=True)
        if np.isfinite(self.kappa).all():  # defined everywhere: no entry to replace
            return list(map(list, pairs))
        return [[t, k if math.isfinite(k) else None] for t, k in pairs]


def check_profile_samples(samples: int) -> int:
    """The request's ``curve.profile_samples``: an integer >= 2."""
    return check_integer("curve.profile_samples", samples, 2, CurveError)


def curvature_profile(curve: Curve, samples: int = DEFAULT_PROFILE_SAMPLES) -> CurvatureProfile:
    """The curvature at ``samples`` evenly spaced parameters from 0 to 1 (ends included)."""
    t = _profile_parameters(check_profile_samples(samples))
    return CurvatureProfile(t=t, kappa=curve.curvature(t))


@lru_cache(maxsize=8)
def _profile_parameters(samples: int) -> np.ndarray:
    """``samples`` even parameters from 0 to 1, read-only: every profile of that size shares
    them (a request's size is nearly always the default)."""
    t = np.linspace(0.0, 1.0, samples)
    t.flags.writeable = False
    return t


@dataclass(frozen=True)
class CurvatureSummary:
    r"""What the tie-break compares, and what a pilot wants to know about a curve's turns.

    Attributes:
        max, min: the largest and smallest curvature, 1/m (signed in 2D).
        max_abs: the largest magnitude, 1/m.
        sign_changes: inflections: how often the curve switches between left and right turns
            (curvature below :data:`CURVATURE_ZERO_RTOL` does not count as a side). Always 0 in
            3D, where curvature is a magnitude.
        min_radius_m: ``1 / max_abs``; ``inf`` for a straight line.
        bending_energy: :math:`\int \kappa^2 \, ds`, 1/m; ``inf`` where the curve stops
            with a turn.
    """

    max: float
    min: float
    max_abs: float
    sign_changes: int
    min_radius_m: float
    bending_energy: float

    @property
    def curvature_range(self) -> float:
        """``max - min``: how far the curvature swings, the tie-break's second criterion."""
        return self.max - self.min

    def as_dict(self) -> dict[str, Any]:
        """The plan document's ``"curvature"`` object; infinite figures are null."""
        return {
            "max": _finite_or_none(self.max),
            "min": _finite_or_none(self.min),
            "max_abs": _finite_or_none(self.max_abs),
            "sign_changes": self.sign_changes,
            "min_radius_m": _finite_or_none(self.min_radius_m),
            "bending_energy": _finite_or_none(self.bending_energy),
        }


def _finite_or_none(value: float) -> float | None:
    """JSON has no infinity: an infinite radius (a straight line) or energy becomes null."""
    return float(value) if math.isfinite(value) else None


def _polished_extremes(
    pieces: ChebyshevPieces, piece: np.ndarray, x: np.ndarray, sign: np.ndarray
) -> np.ndarray:
    """The curvature's extremes (``sign`` +1 maximum, -1 minimum) on ``piece`` near ``x``.

    Newton's method on the slope of the piece's polynomial, with the slope and its change
    taken from three values :data:`EXTREMUM_STEP` apart (a parabola through them); the best
    value met is kept, so the result is never worse than the grid's best.
    """
    # Each extreme's series three times (one per stencil point), times its sign: negating
    # the terms negates their sum exactly, so this is sign * value, bit for bit.
    own = pieces.coefficients[piece, :, 1] * sign[:, None]
    stencil = np.repeat(own, 3, axis=0)
    offsets = np.array([-EXTREMUM_STEP, 0.0, EXTREMUM_STEP])
    best = None
    for _ in range(EXTREMUM_NEWTON_STEPS):
        trial = (x[:, None] + offsets).clip(-1.0, 1.0)
        left, middle, right = chebyshev_values(trial.reshape(-1), stencil.T).reshape(trial.shape).T
        best = middle if best is None else np.where(middle >= best, middle, best)
        bend = left - 2.0 * middle + right
        # A step only where the parabola bends the right way (no division by zero elsewhere).
        step = np.divide(
            0.5 * EXTREMUM_STEP * (left - right), bend, out=np.zeros_like(bend), where=bend < 0
        )
        x = (x + step.clip(-EXTREMUM_MAX_STEP, EXTREMUM_MAX_STEP)).clip(-1.0, 1.0)
    final = chebyshev_values(x, own.T)
    return sign * np.maximum(best, final)


@cache
def _summary_grid(q: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev extreme points ``(g,)``, ascending, and the matrix ``(q, g)`` evaluating a
    ``q``-term series there. Read-only."""
    grid = np.cos(np.linspace(np.pi, 0.0, SUMMARY_GRID))
    tabulate = cheb.chebvander(grid, q - 1).T
    grid.flags.writeable = False
    tabulate.flags.writeable = False
    return grid, tabulate


def _curvature_along(
    pieces: ChebyshevPieces, length: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The curvature on a fine grid of every piece ``(P, g)`` (in order along the curve), that
    grid in the pieces' own coordinate ``(g,)``, and which pieces are determined ``(P,)``.

    A piece whose curvature doubles cannot determine (unresolved, or rounding error above
    :data:`CURVATURE_UNDETERMINED` / length: only next to a point where the curve stops) is
    0 if all its samples are, a straight stop, and NaN otherwise: a stop with a turn, where
    the curvature is unbounded.
    """
    grid, tabulate = _summary_grid(pieces.coefficients.shape[1])
    dense = pieces.coefficients[:, :, 1] @ tabulate
    determined = pieces.resolved & (pieces.errors[:, 1] * length <= CURVATURE_UNDETERMINED)
    undetermined = ~determined
    if undetermined.any():
        # A NaN sample compares False: its piece is no straight stop.
        samples = pieces.values[undetermined, :, 1]
        straight = np.all(np.abs(samples) * length <= CURVATURE_ZERO_RTOL, axis=1)
        dense[undetermined] = np.where(straight[:, None], 0.0, np.nan)
    return dense, grid, determined


def summarize_curvature(curve: Curve) -> CurvatureSummary:
    """Extremes, inflections, minimum radius and bending energy of ``curve``'s curvature.

    Where the curve stops with a turn (a Bézier whose first control points coincide) the
    curvature is unbounded: the extremes then report the largest values doubles determine
    (:data:`CURVATURE_UNDETERMINED`), and the bending energy, which diverges, is ``inf``.
    A curve that never moves (all control points equal) has no curvature: NaN figures, null
    in JSON.
    """
    analysis: CurveAnalysis = curve.analysis
    pieces = analysis.pieces
    length = analysis.arc_length_table.length
    if not length > 0:  # the curve never moves: no curvature anywhere
        return CurvatureSummary(math.nan, math.nan, math.nan, 0, math.nan, math.nan)
    dense, grid, determined = _curvature_along(pieces, length)
    undefined = np.isnan(dense)
    unbounded = bool(undefined.any())
    if unbounded and undefined.all():  # nothing but a stop with a turn: nothing doubles determine
        return CurvatureSummary(math.nan, math.nan, math.nan, 0, math.nan, math.inf)
    # argmax would pick a NaN; nanargmax skips them, by way of a masked copy, needed only
    # where there are some.
    argmax, argmin = (np.nanargmax, np.nanargmin) if unbounded else (np.argmax, np.argmin)
    piece, at = np.divmod(np.array([argmax(dense), argmin(dense)]), dense.shape[1])
    extremes = dense[piece, at]
    polish = determined[piece]  # a straight stop's 0 has no polynomial worth polishing
    if polish.any():
        signs = np.array([1.0, -1.0])[polish]
        extremes[polish] = _polished_extremes(pieces, piece[polish], grid[at[polish]], signs)
    # Zero: below a radius of a billion lengths, or within what the piece's polynomial can
    # tell from zero (its accuracy includes the rounding of its samples).
    zero = np.maximum(CURVATURE_ZERO_RTOL / length, APPROXIMATION_MARGIN * pieces.tolerance[:, 1])
    extremes = np.where(np.abs(extremes) > zero[piece], extremes, 0.0)
    top, bottom = (float(v) for v in extremes)
    max_abs = max(abs(top), abs(bottom))
    sides = np.sign(dense[np.abs(dense) > zero[:, None]])  # in order; NaN is never > zero
    sign_changes = int(np.count_nonzero(sides[1:] != sides[:-1]))
    energy = math.inf if unbounded else float(pieces.integrals()[:, 2].sum())
    return CurvatureSummary(
        max=top,
        min=bottom,
        max_abs=max_abs,
        sign_changes=sign_changes,
        min_radius_m=1.0 / max_abs if max_abs > 0 else math.inf,
        bending_energy=energy,
    )
