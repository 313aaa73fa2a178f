r"""Chebyshev pieces: a vector function on ``[0, 1]`` approximated piece by piece, adaptively.

:func:`approximate` samples a function at the Chebyshev points of every piece, turns the
samples into Chebyshev coefficients and halves every piece whose trailing coefficients exceed
:data:`CHEBYSHEV_RTOL` of the function's size (or the rounding noise its samples carry).
Arc length (:mod:`planner.arclength`) integrates the speed's pieces; the curvature summary
(:mod:`planner.curvature`) reads extremes, inflections and bending energy from the curvature's.

On a piece :math:`[b_p, b_{p+1}]` with local coordinate
:math:`x = 2 (t - b_p) / (b_{p+1} - b_p) - 1` a component is

.. math::

    f(t) \approx \sum_{j < q} a_j T_j(x), \qquad T_j(x) = \cos(j \arccos x).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache, cached_property

import numpy as np
from numpy.polynomial import chebyshev as cheb

#: Chebyshev points per piece: a degree-32 polynomial resolves a corner segment in one piece.
CHEBYSHEV_POINTS = 33
#: A piece is accepted when its last coefficients are below this fraction of the function's
#: largest value (plus the rounding noise its samples carry): ~500 units of double rounding.
CHEBYSHEV_RTOL = 1e-13
#: Trailing coefficients judged; more than one so a function that is odd or even on a piece
#: (whose every other coefficient vanishes) is not accepted by accident.
TAIL_COEFFICIENTS = 3
#: Rounding units of ``t`` a sample may be off by: a piece whose tail is already within this
#: noise is as resolved as doubles allow (short pieces of a long piecewise curve reach it).
PARAMETER_NOISE = 4.0
#: Pieces narrower than this (in ``t``) are accepted as they are: only a point where the curve
#: stops (zero speed, unbounded curvature) drives splitting so deep.
MIN_PIECE_WIDTH = 1e-12
#: Hard cap on pieces, far above what any planned path needs (2,000 corners use ~5,000).
MAX_PIECES = 200_000
#: Up to this many points a Chebyshev series is evaluated as cosines, beyond by Clenshaw.
TRIGONOMETRIC_MAX_POINTS = 512
#: Double rounding unit: the rounding of a sample's parameter, see :func:`approximate`.
_EPS = float(np.finfo(float).eps)


@cache
def _chebyshev_transform(q: int) -> tuple[np.ndarray, np.ndarray]:
    """Chebyshev points of the first kind on ``[-1, 1]`` and the matrix from values there to
    Chebyshev coefficients (a type-II cosine transform), both read-only."""
    k = np.arange(q)
    theta = np.pi * (k + 0.5) / q
    nodes = np.cos(theta)
    transform = (2.0 / q) * np.cos(np.outer(k, theta))
    transform[0] *= 0.5
    nodes.flags.writeable = False
    transform.flags.writeable = False
    return nodes, transform


def chebyshev_values(x: np.ndarray, coefficients: np.ndarray) -> np.ndarray:
    r""":math:`\sum_j c_{jk} T_j(x_k)`: ``x`` ``(m,)`` in ``[-1, 1]``, ``coefficients`` ``(q, m)``.

    Few points: :math:`T_j(x) = \cos(j \arccos x)` as one matrix, three array operations in
    all. Many points: Clenshaw's recurrence, whose ``q`` steps then cost less than ``q m``
    cosines.
    """
    if x.size <= TRIGONOMETRIC_MAX_POINTS:
        return (chebyshev_cosines(x, len(coefficients)) * coefficients.T).sum(axis=1)
    return cheb.chebval(x, coefficients, tensor=False)


def chebyshev_cosines(x: np.ndarray, q: int) -> np.ndarray:
    r""":math:`T_j(x_k) = \cos(j \arccos x_k)` for ``j < q``: ``(m, q)`` for ``x`` ``(m,)``.

    One matrix serves every series evaluated at the same points (a series of fewer terms
    takes its first columns), which is how :func:`chebyshev_values` evaluates few points.
    """
    return np.cos(np.arccos(x.clip(-1.0, 1.0))[:, None] * chebyshev_orders(q))


@cache
def chebyshev_orders(q: int) -> np.ndarray:
    """``0 .. q - 1`` as floats, read-only: the orders ``j`` of a ``q``-term series."""
    orders = np.arange(q, dtype=np.float64)
    orders.flags.writeable = False
    return orders


@dataclass(frozen=True)
class ChebyshevPieces:
    r"""A piecewise Chebyshev approximation of a vector function on ``[0, 1]``.

    On piece ``p`` (``breaks[p] <= t <= breaks[p + 1]``) component ``c`` is
    :math:`\sum_j a_{rjc} T_j(x)` with :math:`x = 2 (t - b_p) / (b_{p+1} - b_p) - 1` and
    ``r = rows[p]``. Pieces on copies of one shape (:func:`approximate`) hold the same function
    of ``x``: they share one row of the arrays below, computed once.

    Attributes:
        breaks: ``(P + 1,)`` increasing, from 0 to 1.
        rows: ``(P,)`` the row each piece reads.
        coefficients: ``(R, q, C)``.
        values: ``(R, q, C)`` the samples the row was made from, NaN where the function is
            undefined (such samples count as 0 in the coefficients).
        errors: ``(R, C)`` the largest rounding error of any sample of the row, as the
            function bounded it: values within it of 0 are 0 as far as doubles can tell.
        tolerance: ``(R, C)`` the accuracy each row was accepted at (its trailing
            coefficients were below it); the polynomial is good to a small multiple of it.
        resolved: ``(R,)`` False for rows accepted only because their piece reached
            :data:`MIN_PIECE_WIDTH` (or the piece cap): next to a point where the curve stops,
            whose curvature is unbounded. Their polynomials are not to be trusted.
    """

    breaks: np.ndarray
    rows: np.ndarray
    coefficients: np.ndarray
    values: np.ndarray
    errors: np.ndarray
    tolerance: np.ndarray
    resolved: np.ndarray

    @cached_property
    def half_widths(self) -> np.ndarray:
        """``(P,)`` half the width of each piece: ``dt = h dx``."""
        return 0.5 * (self.breaks[1:] - self.breaks[:-1])

    def integrals(self) -> np.ndarray:
        r"""``(P, C)`` the integral of every component over every piece.

        .. math:: \int_{-1}^{1} T_j = \frac{2}{1 - j^2} \text{ for even } j, \; 0 \text{ odd}.
        """
        weights = _even_integrals(self.coefficients.shape[1])
        per_row = np.einsum("rjc,j->rc", self.coefficients[:, ::2], weights)
        return self.half_widths[:, None] * per_row[self.rows]

    def locate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The piece index ``(m,)`` of every parameter and its local coordinate ``x``: the
        piece is the number of inner breakpoints at or before ``t``."""
        piece = self.breaks[1:-1].searchsorted(t, side="right")
        x = (t - self.breaks[piece]) / self.half_widths[piece] - 1.0
        return piece, x.clip(-1.0, 1.0)

    def evaluate(self, t: np.ndarray, component: int) -> np.ndarray:
        """One component of the approximation at parameters ``t`` ``(m,)``."""
        piece, x = self.locate(t)
        return chebyshev_values(x, self.coefficients[self.rows[piece], :, component].T)

    def first_piece(self, row: int) -> int:
        """The first piece along ``[0, 1]`` that reads ``row``."""
        return int(np.argmax(self.rows == row))


@cache
def _even_integrals(q: int) -> np.ndarray:
    """``2 / (1 - j^2)`` for the even ``j < q``: the integrals of the even ``T_j``, read-only."""
    j = np.arange(0, q, 2)
    weights = 2.0 / (1.0 - j**2)
    weights.flags.writeable = False
    return weights


def approximate(
    function: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
    breaks: np.ndarray,
    shapes: np.ndarray | None = None,
    *,
    rtol: float = CHEBYSHEV_RTOL,
) -> ChebyshevPieces:
    """Approximate a vector function on ``[0, 1]`` by Chebyshev pieces.

    ``function`` maps parameters ``(m,)`` to values ``(m, C)`` and a bound on their rounding
    errors ``(m, C)``. Starting from the intervals between ``breaks``, every piece is halved
    whose trailing coefficients exceed ``rtol`` times the largest magnitude seen for that
    component and the noise its samples carry (splitting cannot resolve noise), all pieces of
    a round sampled in one vectorised call.

    ``shapes`` ``(s,)`` labels the intervals, numbered from 0 in the order they first occur
    along ``[0, 1]`` (a piecewise curve's :attr:`~planner.smoothing.PiecewiseCurve.shapes`):
    intervals of one label hold the same function of their local coordinate (a curve's
    translated copies of one segment). Only the first of each label is sampled; its pieces are
    laid along the others. Without labels every interval is its own.
    """
    breaks = np.asarray(breaks, float)
    shape_of = np.arange(breaks.size - 1) if shapes is None else np.asarray(shapes)
    # Each label's first interval; numbered as they first occur, the labels keep path order.
    first = np.unique(shape_of, return_index=True)[1]
    lo, hi, *rows = _resolve(function, breaks[first], breaks[first + 1], rtol)
    return _laid_along(breaks, first, shape_of, lo, hi, rows)


def _laid_along(
    breaks: np.ndarray, first: np.ndarray, shape_of: np.ndarray,
    lo: np.ndarray, hi: np.ndarray, rows: list[np.ndarray],
) -> ChebyshevPieces:
    """The pieces of every interval between ``breaks``: interval ``i`` takes the pieces
    ``lo, hi`` (in order, with their ``rows`` of arrays) resolved on the first interval of
    its shape, ``first[shape_of[i]]``, scaled into its own span."""
    coefficients, values, errors, tolerance, resolved = rows
    if lo.size == first.size == shape_of.size:  # no copies, no split: the intervals it is
        return ChebyshevPieces(
            breaks=breaks, rows=np.arange(lo.size), coefficients=coefficients, values=values,
            errors=errors, tolerance=tolerance, resolved=resolved,
        )
    shape_lo, shape_hi = breaks[first], breaks[first + 1]
    owner = shape_lo.searchsorted(lo, side="right") - 1  # the shape each row was resolved on
    per_shape = np.bincount(owner, minlength=first.size)
    start = np.concatenate([[0], np.cumsum(per_shape)[:-1]])
    counts = per_shape[shape_of]
    interval = np.repeat(np.arange(shape_of.size), counts)
    within = np.arange(interval.size) - np.repeat(np.cumsum(counts) - counts, counts)
    piece_rows = start[shape_of][interval] + within
    # Each piece's start as a fraction of its shape's interval, exactly 0 for the first.
    fraction = (lo - shape_lo[owner]) / (shape_hi - shape_lo)[owner]
    span = breaks[1:] - breaks[:-1]
    starts = breaks[:-1][interval] + fraction[piece_rows] * span[interval]
    return ChebyshevPieces(
        breaks=np.concatenate([starts, breaks[-1:]]), rows=piece_rows,
        coefficients=coefficients, values=values, errors=errors, tolerance=tolerance,
        resolved=resolved,
    )


def _resolve(
    function: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
    lo: np.ndarray, hi: np.ndarray, rtol: float,
) -> tuple[np.ndarray, ...]:
    """The adaptive splitting of :func:`approximate` on the pieces ``lo, hi``: the accepted
    pieces' ``lo, hi, coefficients, values, errors, tolerance, resolved``, in order of ``lo``."""
    x, transform = _chebyshev_transform(CHEBYSHEV_POINTS)
    done: list[tuple[np.ndarray, ...]] = []
    scale: np.ndarray | None = None
    total = 0
    while lo.size:
        half = 0.5 * (hi - lo)
        nodes = 0.5 * (lo + hi)[:, None] + half[:, None] * x
        values, errors = function(nodes.ravel())
        values = values.reshape(*nodes.shape, -1)
        errors = errors.reshape(values.shape)
        if not np.isfinite(errors).all():  # only next to a stop: unbounded errors count as 0
            errors = np.nan_to_num(errors, nan=0.0, posinf=0.0)
        finite = np.isfinite(values)
        # Samples are undefined only next to a stop; then they count as 0 in the coefficients.
        all_finite = bool(finite.all())
        cleaned = values if all_finite else np.where(finite, values, 0.0)
        # The function's size, from samples that are more than rounding noise.
        size = np.abs(cleaned)
        magnitude = np.where(size > errors, size, 0.0).reshape(-1, size.shape[-1]).max(axis=0)
        scale = magnitude if scale is None else np.maximum(scale, magnitude)
        coefficients = np.matmul(transform, cleaned)
        absolute = np.abs(coefficients)
        tail = absolute[:, -TAIL_COEFFICIENTS:].max(axis=1)
        # Samples at t carry the rounding of t itself (eps absolute, eps / h in x) times the
        # slope, bounded by sum j^2 |a_j|; a tail below that noise cannot shrink by splitting.
        slope = chebyshev_orders(CHEBYSHEV_POINTS) ** 2 @ absolute
        noise = PARAMETER_NOISE * _EPS / half[:, None] * slope
        largest_error = errors.max(axis=1)
        noise += largest_error
        tolerance = rtol * scale + noise
        resolved = (tail <= tolerance).all(axis=1)
        total += lo.size
        accept = resolved | (hi - lo <= MIN_PIECE_WIDTH) | (total >= MAX_PIECES)
        if not all_finite:
            resolved &= finite.all(axis=(1, 2))
            # Splitting isolates a point where the function is undefined, but a piece
            # undefined throughout (a curve that never moves) has nothing to resolve.
            undefined = (~finite).all(axis=1).any(axis=1)
            accept = resolved | undefined | (hi - lo <= MIN_PIECE_WIDTH) | (total >= MAX_PIECES)
        round_ = (lo, hi, coefficients, values, largest_error, tolerance, resolved)
        if not done and accept.all():  # resolved at once: the pieces are already in order
            return round_
        done.append(tuple(part[accept] for part in round_))
        mid = 0.5 * (lo + hi)[~accept]
        lo, hi = np.concatenate([lo[~accept], mid]), np.concatenate([mid, hi[~accept]])
    parts = [np.concatenate(part) for part in zip(*done, strict=True)]
    order = np.argsort(parts[0])
    return tuple(part[order] for part in parts)
