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

A *level* 3D curve (every control point at one altitude) is a plane curve: its curvature is
signed as in 2D, from its east/north components (:func:`is_level`).

The summary does not come from the 200 display samples: one adaptive pass
(:func:`analyse`) approximates speed, curvature and :math:`\kappa^2 \lVert z' \rVert`
together by Chebyshev pieces fine enough to resolve every turn, and the extremes, the
inflections and the bending energy are read from those pieces.

Curves in space also twist and climb. Their torsion (how fast the osculating plane turns)
and climb angle (of the tangent above the horizontal) are

.. math::

    \tau = \frac{(z' \times z'') \cdot z'''}{\lVert z' \times z'' \rVert^2}, \qquad
    \gamma = \operatorname{atan2}\bigl(z'_{up}, \lVert (z'_{east}, z'_{north}) \rVert\bigr).

Torsion is undefined where :math:`z' \times z''` vanishes: on a straight stretch there is no
osculating plane to turn. curveplan reports NaN (null in JSON) there, never a quotient of
rounding noise (:data:`TORSION_DEFINED_RTOL`, :data:`TORSION_NOISE_RATIO`). A plane curve has
torsion 0 wherever it is defined (where it bends) and none where it runs straight. A second
adaptive pass for 3D curves (:func:`analyse_space`) gives the summary's torsion and climb
figures (:class:`SpaceSummary`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import cache, lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.polynomial import chebyshev as cheb
from numpy.typing import ArrayLike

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
#: Torsion is undefined where the curvature is below this many times ``1 / H``, ``H`` the
#: curve's speed bound (metres per unit ``t``, at least its length): a radius of turn beyond a
#: million lengths is a straight stretch, whose osculating plane (and with it the torsion,
#: divided by the square of the curvature) is set by rounding, not by the curve.
TORSION_DEFINED_RTOL = 1e-6
#: Torsion is undefined, too, where :math:`\lVert z' \times z'' \rVert` is within this many
#: times its own rounding bound of zero: its square divides the torsion, which is then good to
#: about 2e-6 relative at worst from the denominator.
TORSION_NOISE_RATIO = 1e6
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


def is_level(curve: Curve) -> bool:
    """True for a plane curve in the east/north plane: 2D, or 3D with every control point at one
    altitude (its up coordinate, and every derivative of it, is then exactly 0)."""
    if curve.dimension == 2:
        return True
    up = curve.control_points[..., 2]
    return bool((up == up.flat[0]).all())


def _signed_columns(curve: Curve) -> slice:
    """The derivative columns the curvature is computed from: east/north for a level curve,
    where it is signed as in 2D; all three otherwise, where it is a magnitude."""
    return slice(0, 2) if is_level(curve) else slice(None)


def curve_curvature(curve: Curve, first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """:func:`curvature_from_derivatives` of ``curve``'s derivatives ``(m, d)``: signed for a
    level curve (:func:`is_level`), NaN where the curve stops."""
    columns = _signed_columns(curve)
    return curvature_from_derivatives(first[:, columns], second[:, columns], curve.stationary_speed)


def torsion_from_derivatives(
    first: np.ndarray,
    second: np.ndarray,
    third: np.ndarray,
    bounds: tuple[np.ndarray, ...],
    stationary_speed: float,
) -> tuple[np.ndarray, np.ndarray]:
    r"""Torsion ``(m,)`` and a bound on its rounding error ``(m,)`` from the first three
    derivatives ``(m, 3)`` and bounds :math:`H_1, H_2, H_3` ``(m,)`` on their sizes.

    NaN where it is undefined: the curve stops (speed at or below ``stationary_speed``), or
    :math:`D = \lVert z' \times z'' \rVert` is at most :data:`TORSION_DEFINED_RTOL`
    :math:`\lVert z' \rVert^3 / H_1` (a straight stretch) or :data:`TORSION_NOISE_RATIO` times
    its rounding bound :math:`\delta D = \epsilon (H_1 \lVert z'' \rVert + H_2 \lVert z' \rVert)`.
    With :math:`N = (z' \times z'') \cdot z'''`,

    .. math::

        \delta N = \epsilon (H_1 \lVert z'' \rVert \lVert z''' \rVert
                             + H_2 \lVert z' \rVert \lVert z''' \rVert
                             + H_3 \lVert z' \rVert \lVert z'' \rVert), \qquad
        \delta\tau = \frac{\delta N}{D^2} + 2 \lvert \tau \rvert \frac{\delta D}{D},

    :math:`\epsilon` the rounding unit times :data:`ROUNDING_ULPS`.
    """
    h1, h2, h3 = bounds
    unit = ROUNDING_ULPS * _EPS
    cross = np.cross(first, second)
    size = np.sqrt(np.einsum("md,md->m", cross, cross))
    speed, acceleration, jerk = (
        np.sqrt(np.einsum("md,md->m", v, v)) for v in (first, second, third)
    )
    cross_error = unit * (h1 * acceleration + h2 * speed)
    defined = (
        (speed > stationary_speed)
        & (size * h1 > TORSION_DEFINED_RTOL * speed**3)
        & (size > TORSION_NOISE_RATIO * cross_error)
    )
    square = size * size
    # Divided only where defined (NaN elsewhere): nothing is divided by zero.
    nan = np.full(size.shape, np.nan)
    tau = np.divide(np.einsum("md,md->m", cross, third), square, out=nan, where=defined)
    product = unit * (h1 * acceleration * jerk + h2 * speed * jerk + h3 * speed * acceleration)
    error = np.divide(product, square, out=nan.copy(), where=defined)
    error += 2.0 * np.abs(tau) * np.divide(cross_error, size, out=nan.copy(), where=defined)
    return tau, error


def curvature_and_torsion(curve: Curve, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Curvature and torsion ``(m,)`` of ``curve`` at ``t``, from one evaluation of its first
    three derivatives.

    The curvature is :meth:`planner.curve.Curve.curvature`'s. The torsion is NaN where it is
    undefined (:func:`torsion_from_derivatives`: a straight stretch, or a stop) and 0 where it
    is within its rounding error of 0 (a plane curve, tilted or not, where it bends). A 2D curve
    counts as the plane curve at up = 0.
    """
    _, first, second, third = curve.derivatives(t, 3)
    kappa = curve_curvature(curve, first, second)
    if curve.dimension == 2:
        first, second, third = (np.pad(v, ((0, 0), (0, 1))) for v in (first, second, third))
    tau, error = torsion_from_derivatives(
        first, second, third, curve.derivative_bounds(t, 3), curve.stationary_speed
    )
    # NaN compares False: an undefined torsion stays NaN.
    return kappa, np.where(np.abs(tau) <= error, 0.0, tau)


def climb_angles(first: np.ndarray, stationary_speed: float) -> np.ndarray:
    r"""The climb angle ``(m,)`` in radians, of the tangent above the horizontal, from the first
    derivative ``(m, 3)``: :math:`\operatorname{atan2}(z'_{up}, \lVert (z'_{east}, z'_{north})
    \rVert)`, negative descending; NaN where the curve stops (it has no tangent there)."""
    angle = np.arctan2(first[:, 2], np.hypot(first[:, 0], first[:, 1]))
    moving = np.sqrt(np.einsum("md,md->m", first, first)) > stationary_speed
    return np.where(moving, angle, np.nan)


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

    columns = _signed_columns(curve)

    def speed_curvature_energy(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        _, first, second = curve.derivatives(t)
        first, second = first[:, columns], second[:, columns]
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

    pieces = approximate(speed_curvature_energy, curve.breakpoints, curve.shapes)
    return CurveAnalysis(pieces=pieces, arc_length_table=ArcLengthTable(pieces, component=0))


@dataclass(frozen=True)
class CurvatureProfile:
    """Curvature sampled at evenly spaced parameters, for display: ``t`` and ``kappa`` ``(m,)``,
    and for a 3D curve the torsion ``tau`` ``(m,)`` (None in 2D).

    The torsion is NaN (null in :meth:`as_list`) wherever it is undefined: on every straight
    stretch (a piecewise curve's straight runs, a Bézier whose control points line up) and where
    the curve stops; :attr:`SpaceSummary.torsion_undefined_m` says how much of the curve that is.
    """

    t: np.ndarray
    kappa: np.ndarray
    tau: np.ndarray | None = None

    def as_list(self) -> list[list[float | None]]:
        """``[[t, kappa], ...]`` (2D) or ``[[t, kappa, tau], ...]`` (3D), null where a value is
        undefined."""
        # JSON takes Python floats: tolist() gives them, an array at a time.
        columns = [self.t, self.kappa] if self.tau is None else [self.t, self.kappa, self.tau]
        rows = zip(*(c.tolist() for c in columns), strict=True)
        if all(np.isfinite(c).all() for c in columns[1:]):  # defined everywhere: nothing to null
            return list(map(list, rows))
        return [[v if math.isfinite(v) else None for v in row] for row in rows]


def check_profile_samples(samples: int) -> int:
    """The request's ``curve.profile_samples``: an integer >= 2."""
    return check_integer("curve.profile_samples", samples, 2, CurveError)


def curvature_profile(curve: Curve, samples: int = DEFAULT_PROFILE_SAMPLES) -> CurvatureProfile:
    """The curvature (and in 3D the torsion, :func:`curvature_and_torsion`) at ``samples``
    evenly spaced parameters from 0 to 1 (ends included)."""
    t = _profile_parameters(check_profile_samples(samples))
    if curve.dimension == 2:
        return CurvatureProfile(t=t, kappa=curve.curvature(t))
    kappa, tau = curvature_and_torsion(curve, t)
    return CurvatureProfile(t=t, kappa=kappa, tau=tau)


@lru_cache(maxsize=8)
def _profile_parameters(samples: int) -> np.ndarray:
    """``samples`` even parameters from 0 to 1, read-only: every profile of that size shares
    them (a request's size is nearly always the default)."""
    t = np.linspace(0.0, 1.0, samples)
    t.flags.writeable = False
    return t


@dataclass(frozen=True)
class SpaceSummary:
    r"""How a 3D curve twists and climbs (:func:`summarize_space`).

    Attributes:
        max_abs_torsion: the largest torsion magnitude where it is defined, 1/m (0 for a plane
            curve; NaN if it is defined nowhere, a straight line).
        torsion_squared_integral: :math:`\int \tau^2 \, ds` over where the torsion is defined,
            1/m.
        torsion_undefined_m: the arc length, metres, where the torsion is undefined (straight
            stretches; see :func:`torsion_from_derivatives`).
        max_climb_deg, max_descent_deg: the steepest climb and the steepest descent of the
            tangent against the horizontal, degrees, both positive (0: it never climbs, or never
            descends).
        max_climb_at_m, max_descent_at_m: the arc length where each is reached (None for 0).
    """

    max_abs_torsion: float
    torsion_squared_integral: float
    torsion_undefined_m: float
    max_climb_deg: float
    max_climb_at_m: float | None
    max_descent_deg: float
    max_descent_at_m: float | None

    def as_dict(self) -> dict[str, Any]:
        """The keys a 3D curve adds to the plan document's ``"curvature"`` object."""
        return {
            "max_abs_torsion": _finite_or_none(self.max_abs_torsion),
            "torsion_squared_integral": _finite_or_none(self.torsion_squared_integral),
            "torsion_undefined_m": _finite_or_none(self.torsion_undefined_m),
            "max_climb_deg": _finite_or_none(self.max_climb_deg),
            "max_descent_deg": _finite_or_none(self.max_descent_deg),
        }


#: The figures of a 3D curve that never moves: none at all.
_NO_SPACE = SpaceSummary(math.nan, math.nan, math.nan, math.nan, None, math.nan, None)


@dataclass(frozen=True)
class CurvatureSummary:
    r"""What the tie-break compares, and what a pilot wants to know about a curve's turns.

    Attributes:
        max, min: the largest and smallest curvature, 1/m (signed in 2D and on a level curve).
        max_abs: the largest magnitude, 1/m.
        sign_changes: inflections: how often the curve switches between left and right turns
            (curvature below :data:`CURVATURE_ZERO_RTOL` does not count as a side). Always 0 for
            a 3D curve that is not level, whose curvature is a magnitude.
        min_radius_m: ``1 / max_abs``; ``inf`` for a straight line.
        bending_energy: :math:`\int \kappa^2 \, ds`, 1/m; ``inf`` where the curve stops
            with a turn.
        space: torsion and climb (:class:`SpaceSummary`) of a 3D curve; None in 2D.
    """

    max: float
    min: float
    max_abs: float
    sign_changes: int
    min_radius_m: float
    bending_energy: float
    space: SpaceSummary | None = None

    @property
    def curvature_range(self) -> float:
        """``max - min``: how far the curvature swings, the tie-break's second criterion."""
        return self.max - self.min

    def as_dict(self) -> dict[str, Any]:
        """The plan document's ``"curvature"`` object; infinite figures are null. A 3D curve's
        has the :meth:`SpaceSummary.as_dict` keys too; a 2D curve's has none of them."""
        document = {
            "max": _finite_or_none(self.max),
            "min": _finite_or_none(self.min),
            "max_abs": _finite_or_none(self.max_abs),
            "sign_changes": self.sign_changes,
            "min_radius_m": _finite_or_none(self.min_radius_m),
            "bending_energy": _finite_or_none(self.bending_energy),
        }
        return document if self.space is None else document | self.space.as_dict()


def _finite_or_none(value: float) -> float | None:
    """JSON has no infinity: an infinite radius (a straight line) or energy becomes null."""
    return float(value) if math.isfinite(value) else None


def _polished_extremes(
    pieces: ChebyshevPieces, row: np.ndarray, x: np.ndarray, sign: np.ndarray,
    component: int = 1,
) -> tuple[np.ndarray, np.ndarray]:
    """The extremes (``sign`` +1 maximum, -1 minimum) of one component of ``pieces`` (the
    curvature unless told) on the pieces of ``row`` near ``x``, and where they are (the
    pieces' ``x``).

    Newton's method on the slope of the piece's polynomial, with the slope and its change
    taken from three values :data:`EXTREMUM_STEP` apart (a parabola through them); the best
    value met is kept, so the result is never worse than the grid's best.
    """
    # Each extreme's series three times (one per stencil point), times its sign: negating
    # the terms negates their sum exactly, so this is sign * value, bit for bit.
    own = pieces.coefficients[row, :, component] * sign[:, None]
    stencil = np.repeat(own, 3, axis=0)
    offsets = np.array([-EXTREMUM_STEP, 0.0, EXTREMUM_STEP])
    best = at = None
    for _ in range(EXTREMUM_NEWTON_STEPS):
        trial = (x[:, None] + offsets).clip(-1.0, 1.0)
        left, middle, right = chebyshev_values(trial.reshape(-1), stencil.T).reshape(trial.shape).T
        if best is None:
            best, at = middle, trial[:, 1]
        else:
            better = middle >= best
            best, at = np.where(better, middle, best), np.where(better, trial[:, 1], at)
        bend = left - 2.0 * middle + right
        # A step only where the parabola bends the right way (no division by zero elsewhere).
        step = np.divide(
            0.5 * EXTREMUM_STEP * (left - right), bend, out=np.zeros_like(bend), where=bend < 0
        )
        x = (x + step.clip(-EXTREMUM_MAX_STEP, EXTREMUM_MAX_STEP)).clip(-1.0, 1.0)
    final = chebyshev_values(x, own.T)
    return sign * np.maximum(best, final), np.where(final >= best, x, at)


@cache
def _summary_grid(q: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev extreme points ``(g,)``, ascending, and the matrix ``(q, g)`` evaluating a
    ``q``-term series there. Read-only."""
    grid = np.cos(np.linspace(np.pi, 0.0, SUMMARY_GRID))
    tabulate = cheb.chebvander(grid, q - 1).T
    grid.flags.writeable = False
    tabulate.flags.writeable = False
    return grid, tabulate


def _dense(pieces: ChebyshevPieces, component: int) -> tuple[np.ndarray, np.ndarray]:
    """One component on a fine grid of every row of pieces ``(R, g)``, and that grid in the
    pieces' own coordinate ``(g,)``."""
    grid, tabulate = _summary_grid(pieces.coefficients.shape[1])
    return pieces.coefficients[:, :, component] @ tabulate, grid


def _curvature_along(
    pieces: ChebyshevPieces, length: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The curvature on a fine grid of every row of pieces ``(R, g)``, that grid in the
    pieces' own coordinate ``(g,)``, and which rows are determined ``(R,)``.

    A row whose curvature doubles cannot determine (unresolved, or rounding error above
    :data:`CURVATURE_UNDETERMINED` / length: only next to a point where the curve stops) is
    0 if all its samples are, a straight stop, and NaN otherwise: a stop with a turn, where
    the curvature is unbounded.
    """
    dense, grid = _dense(pieces, 1)
    determined = pieces.resolved & (pieces.errors[:, 1] * length <= CURVATURE_UNDETERMINED)
    undetermined = ~determined
    if undetermined.any():
        # A NaN sample compares False: its piece is no straight stop.
        samples = pieces.values[undetermined, :, 1]
        straight = np.all(np.abs(samples) * length <= CURVATURE_ZERO_RTOL, axis=1)
        dense[undetermined] = np.where(straight[:, None], 0.0, np.nan)
    return dense, grid, determined


def summarize_curvature(curve: Curve) -> CurvatureSummary:
    """Extremes, inflections, minimum radius and bending energy of ``curve``'s curvature; for a
    3D curve its torsion and climb too (:func:`summarize_space`)."""
    summary = _summarize_plane(curve)
    if curve.dimension == 2:
        return summary
    return dataclasses.replace(summary, space=summarize_space(curve))


def _summarize_plane(curve: Curve) -> CurvatureSummary:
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
    row, at = np.divmod(np.array([argmax(dense), argmin(dense)]), dense.shape[1])
    extremes = dense[row, at]
    polish = determined[row]  # a straight stop's 0 has no polynomial worth polishing
    if polish.any():
        signs = np.array([1.0, -1.0])[polish]
        extremes[polish] = _polished_extremes(pieces, row[polish], grid[at[polish]], signs)[0]
    # Zero: below a radius of a billion lengths, or within what the piece's polynomial can
    # tell from zero (its accuracy includes the rounding of its samples).
    zero = np.maximum(CURVATURE_ZERO_RTOL / length, APPROXIMATION_MARGIN * pieces.tolerance[:, 1])
    extremes = np.where(np.abs(extremes) > zero[row], extremes, 0.0)
    top, bottom = (float(v) for v in extremes)
    max_abs = max(abs(top), abs(bottom))
    # Each row's sides (0 within zero; NaN is never > zero), then read along the curve.
    sides = np.where(np.abs(dense) > zero[:, None], np.sign(dense), 0.0).astype(np.int8)
    along = sides[pieces.rows].ravel()
    along = along[along != 0]
    sign_changes = int(np.count_nonzero(along[1:] != along[:-1]))
    energy = math.inf if unbounded else float(pieces.integrals()[:, 2].sum())
    return CurvatureSummary(
        max=top,
        min=bottom,
        max_abs=max_abs,
        sign_changes=sign_changes,
        min_radius_m=1.0 / max_abs if max_abs > 0 else math.inf,
        bending_energy=energy,
    )


def analyse_space(curve: Curve) -> ChebyshevPieces:
    r"""One adaptive pass over a 3D ``curve`` resolving its torsion and climb angle.

    Components of the pieces: 0 the torsion (0 where it is undefined), 1 the torsion-squared
    density :math:`\tau^2 \lVert z' \rVert` (0 there too), 2 the climb angle in radians (NaN
    where the curve stops), 3 the speed where the torsion is undefined and exactly 0 where it
    is defined (its integral is the arc length without torsion).
    """
    unit = ROUNDING_ULPS * _EPS

    def torsion_and_climb(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        _, first, second, third = curve.derivatives(t, 3)
        bounds = curve.derivative_bounds(t, 3)
        tau, tau_error = torsion_from_derivatives(
            first, second, third, bounds, curve.stationary_speed
        )
        speed = np.sqrt(np.einsum("md,md->m", first, first))
        undefined = np.isnan(tau)
        tau[undefined], tau_error[undefined] = 0.0, 0.0
        speed_error = unit * bounds[0]
        values, errors = np.empty((t.size, 4)), np.empty((t.size, 4))
        values[:, 0], errors[:, 0] = tau, tau_error
        values[:, 1] = tau * tau * speed
        errors[:, 1] = 2.0 * np.abs(tau) * tau_error * speed + tau * tau * speed_error
        values[:, 2] = climb_angles(first, curve.stationary_speed)
        with np.errstate(divide="ignore", invalid="ignore"):  # inf at a stop: counted as 0
            errors[:, 2] = speed_error / speed
        values[:, 3] = np.where(undefined, speed, 0.0)
        errors[:, 3] = np.where(undefined, speed_error, 0.0)
        return values, errors

    return approximate(torsion_and_climb, curve.breakpoints, curve.shapes)


def _trusted_dense(pieces: ChebyshevPieces, component: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_dense`, NaN on the pieces not to be trusted (unresolved: next to a stop)."""
    dense, grid = _dense(pieces, component)
    dense[~pieces.resolved] = np.nan
    return dense, grid


def _extreme(
    pieces: ChebyshevPieces, component: int, sign: float, table: ArcLengthTable, length: float
) -> tuple[float, float | None]:
    """The largest (``sign`` 1) or smallest (-1) value of a component and the arc length where
    it is reached; 0 (and None) where it is within the pieces' accuracy of 0 or below a
    :data:`CURVATURE_ZERO_RTOL` of ``1 / length``; NaN where no piece can tell."""
    dense, grid = _trusted_dense(pieces, component)
    if np.isnan(dense).all():
        return math.nan, None
    row, at = divmod(int(np.nanargmax(sign * dense)), dense.shape[1])
    (value,), (x,) = _polished_extremes(
        pieces, np.array([row]), grid[[at]], np.array([sign]), component
    )
    accuracy = APPROXIMATION_MARGIN * pieces.tolerance[row, component]
    zero = max(CURVATURE_ZERO_RTOL / length, accuracy)
    if not sign * value > zero:
        return 0.0, None
    piece = pieces.first_piece(row)
    t = pieces.breaks[piece] + (x + 1.0) * pieces.half_widths[piece]
    # Within [0, length]: the arc length of a parameter at an end may round just past it.
    return float(value), min(max(float(table.arc_length(np.array([t]))[0]), 0.0), length)


def _degrees(angle: float) -> float:
    """A steepest climb (or descent, negated) in degrees: 0 if it never climbs, and at most 90
    (a polished extreme of a vertical stretch may overshoot it by rounding)."""
    return min(max(0.0, math.degrees(angle)), 90.0)


def summarize_space(curve: Curve) -> SpaceSummary:
    """Torsion and climb figures of a 3D ``curve`` (:class:`SpaceSummary`), from
    :func:`analyse_space`: extremes read and polished as the curvature's are, the integral of
    the torsion squared and the arc length without torsion from the pieces' integrals."""
    table = curve.arc_length_table
    length = table.length
    if not length > 0:
        return _NO_SPACE
    pieces = analyse_space(curve)
    integrals = pieces.integrals()
    undefined_m = min(max(float(integrals[:, 3].sum()), 0.0), length)
    if (pieces.values[:, :, 3] == 0.0).any():  # torsion defined somewhere
        highest, _ = _extreme(pieces, 0, 1.0, table, length)
        lowest, _ = _extreme(pieces, 0, -1.0, table, length)
        max_abs_torsion = max(abs(highest), abs(lowest))
        # Within the accuracy of zero everywhere: a plane curve, whose integral is noise.
        squared = float(integrals[:, 1].sum()) if max_abs_torsion > 0 else 0.0
    else:  # a straight line: no torsion anywhere, and nothing to integrate
        max_abs_torsion, squared = math.nan, 0.0
    climb, climb_at = _extreme(pieces, 2, 1.0, table, length)
    descent, descent_at = _extreme(pieces, 2, -1.0, table, length)
    return SpaceSummary(
        max_abs_torsion=max_abs_torsion,
        torsion_squared_integral=squared,
        torsion_undefined_m=undefined_m,
        max_climb_deg=_degrees(climb),
        max_climb_at_m=climb_at,
        max_descent_deg=_degrees(-descent),
        max_descent_at_m=descent_at,
    )
