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
    :math:`\sum_j a_{pjc} T_j(x)` with :math:`x = 2 (t - b_p) / (b_{p+1} - b_p) - 1`.

    Attributes:
        breaks: ``(P + 1,)`` increasing, from 0 to 1.
        coefficients: ``(P, q, C)``.
        nodes: ``(P, q)`` the parameters where the function was sampled.
        values: ``(P, q, C)`` the samples there, NaN where the function is undefined (such
            samples count as 0 in the coefficients).
        errors: ``(P, C)`` the largest rounding error of any sample of the piece, as the
            function bounded it: values within it of 0 are 0 as far as doubles can tell.
        tolerance: ``(P, C)`` the accuracy each piece was accepted at (its trailing
            coefficients were below it); the polynomial is good to a small multiple of it.
        resolved: ``(P,)`` False for pieces accepted only because they reached
            :data:`MIN_PIECE_WIDTH` (or the piece cap): next to a point where the curve stops,
            whose curvature is unbounded. Their polynomials are not to be trusted.
    """

    breaks: np.ndarray
    coefficients: np.ndarray
    nodes: np.ndarray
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
        return self.half_widths[:, None] * np.einsum(
            "pjc,j->pc", self.coefficients[:, ::2], weights
        )

    def locate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The piece index ``(m,)`` of every parameter and its local coordinate ``x``: the
        piece is the number of inner breakpoints at or before ``t``."""
        piece = self.breaks[1:-1].searchsorted(t, side="right")
        x = (t - self.breaks[piece]) / self.half_widths[piece] - 1.0
        return piece, x.clip(-1.0, 1.0)

    def evaluate(self, t: np.ndarray, component: int) -> np.ndarray:
        """One component of the approximation at parameters ``t`` ``(m,)``."""
        piece, x = self.locate(t)
        return chebyshev_values(x, self.coefficients[piece, :, component].T)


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
    *,
    rtol: float = CHEBYSHEV_RTOL,
) -> ChebyshevPieces:
    """Approximate a vector function on ``[0, 1]`` by Chebyshev pieces.

    ``function`` maps parameters ``(m,)`` to values ``(m, C)`` and a bound on their rounding
    errors ``(m, C)``. Starting from the pieces between ``breaks``, every piece is halved
    whose trailing coefficients exceed ``rtol`` times the largest magnitude seen for that
    component and the noise its samples carry (splitting cannot resolve noise), all pieces of
    a round sampled in one vectorised call.
    """
    x, transform = _chebyshev_transform(CHEBYSHEV_POINTS)
    lo, hi = np.asarray(breaks[:-1], float), np.asarray(breaks[1:], float)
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
        if not done and accept.all():  # resolved at once: the pieces are already in order
            return ChebyshevPieces(
                breaks=np.concatenate([lo, hi[-1:]]), coefficients=coefficients, nodes=nodes,
                values=values, errors=largest_error, tolerance=tolerance, resolved=resolved,
            )
        done.append(
            (lo[accept], hi[accept], coefficients[accept], nodes[accept], values[accept],
             largest_error[accept], tolerance[accept], resolved[accept])
        )
        mid = 0.5 * (lo + hi)[~accept]
        lo, hi = np.concatenate([lo[~accept], mid]), np.concatenate([mid, hi[~accept]])
    lo, hi, coefficients, nodes, values, errors, tolerance, resolved = (
        np.concatenate(parts) for parts in zip(*done, strict=True)
    )
    order = np.argsort(lo)
    return ChebyshevPieces(
        breaks=np.concatenate([lo[order], hi[order][-1:]]),
        coefficients=coefficients[order],
        nodes=nodes[order],
        values=values[order],
        errors=errors[order],
        tolerance=tolerance[order],
        resolved=resolved[order],
    )
