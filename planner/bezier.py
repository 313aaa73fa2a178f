r"""Bézier curves of any degree (the paper's eq. 5-6), sound at degree 2000 and beyond.

.. math::

    z(t) = \sum_{i=0}^{n} P_i B_i^n(t), \qquad
    B_i^n(t) = \binom{n}{i} t^i (1 - t)^{n - i}, \qquad 0 \le t \le 1.

The textbook product overflows: :math:`\binom{2000}{1000} \approx 10^{600}` does not fit a
double (the limit is reached near degree 1030) while :math:`t^{1000}` underflows. curveplan
evaluates every basis function in log space,

.. math::

    \log B_i^n(t) = \log \binom{n}{i} + i \log t + (n - i) \log(1 - t),

with the binomials exact (Python integers) and their logarithms correctly rounded, so each
basis function is accurate to a few units of :math:`10^{-13}` relative at degree 2000 (the
rounding of three logarithms of a few hundred), and sets the rows at ``t = 0`` and ``t = 1``
to the unit vectors, so the ends interpolate exactly (eq. 9). (``gammaln`` for the binomials
would be ten times less accurate: its values near :math:`\log\Gamma(2001) \approx 13\,200`
round at ``2e-12``, and the random errors of the basis are what a third derivative, summed
with heavy cancellation, loses first: the torsion at degree 1000 to ``3e-9``.)

Derivatives come from the hodograph :math:`z' = n \sum (P_{i+1} - P_i) B_i^{n-1}`, raised back
to degree ``n`` (degree elevation, a convex combination, so no accuracy is lost): one basis
matrix then gives position and derivatives in a single matrix product.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from functools import cache, cached_property, lru_cache

import numpy as np
from numpy.typing import ArrayLike
from scipy import sparse

from planner.checks import as_parameters, as_points
from planner.curvebase import CurveMethods

#: Parameters are evaluated in chunks of this many ``degree + 1`` rows' worth of entries, so the
#: work arrays stay in cache-friendly megabytes whatever the degree and the number of points.
BASIS_CHUNK_ENTRIES = 1 << 19
#: The curve counts as stopped where its speed is below this fraction of the largest speed its
#: hodograph allows: about 500 times the rounding error of the computed speed.
STATIONARY_RTOL = 1e-13
#: Initial pieces per square root of the degree for the curve's numerics: a basis function of
#: degree n is about sqrt(t (1 - t) / n) wide, and Chebyshev-spaced breakpoints follow that
#: width, so the pieces grow only as sqrt(n).
PIECES_PER_ROOT_DEGREE = 2.0
#: Up to this degree the textbook product is used: C(n, i) < 2e8 is exact, t^i (1 - t)^(n - i)
#: cannot underflow while it still matters, and it is exact at t = 0 and t = 1 (0^0 = 1).
DIRECT_MAX_DEGREE = 30
#: Basis entries below exp(-NEGLIGIBLE_LOG) / (n + 1) are left out of the band: their sum is
#: below 2e-22 of the largest control point, far under double rounding.
NEGLIGIBLE_LOG = 50.0
#: Bases of up to this many entries are remembered, keyed by degree and parameters: the curves
#: of a plan's tied paths share a degree and are analysed at the same parameters (the Chebyshev
#: points of their breakpoints), every profile of a size shares its parameters, and a plan asked
#: for again repeats them all. Without the memo the 4 x 4 plan's curve work takes a third longer;
#: bases of more entries (long curves, many waypoints) are computed afresh and not kept.
BASIS_MEMO_ENTRIES = 1 << 13
#: How many such bases are kept (at most 64 kB each, 4 MB in all).
BASIS_MEMO_SIZE = 64
#: Above :data:`DIRECT_MAX_DEGREE`, while :func:`shared_bands` is in effect (a tie-break of
#: several candidates), the bands (:func:`_band_matrix`) of each chunk of parameters are kept
#: until they hold this many bytes: the tied paths' curves share a degree and their analyses
#: start at the same parameters, and from degree 600 on those bands are most of the curves'
#: work. The first chunks are kept and later ones not (a least-recently-used memo would lose
#: every one when the candidates read more chunks, in the same order, than it holds). 16 MB
#: holds what 16 candidates share at degree 1000 and 2000: more is no faster (bench_scale).
BAND_MEMO_BYTES = 16 << 20
#: Log-basis values below this are set to exactly 0 (e^-700 ~ 1e-304, never visible in a sum
#: whose terms add up to 1), which also keeps exp() away from slow subnormal results.
LOG_UNDERFLOW = -700.0


@cache
def _log_binomials(degree: int) -> np.ndarray:
    """``log C(degree, i)`` for ``i = 0 .. degree``, read-only (cached per degree): the exact
    integers ``C(degree, i + 1) = C(degree, i) (degree - i) / (i + 1)``, then their logarithms
    (``math.log`` takes an integer of any size; some 2 ms at degree 2000, 0.13 s at 20,000)."""
    binomial, logs = 1, [0.0]
    for i in range(degree):
        binomial = binomial * (degree - i) // (i + 1)
        logs.append(math.log(binomial))
    logs = np.array(logs)
    logs.flags.writeable = False
    return logs


def _band_half_width(degree: int, t: np.ndarray) -> int:
    r"""Half the width of the index band holding every basis entry that matters at ``t``.

    The basis at ``t`` is the binomial distribution ``Bin(n, t)``, whose terms ``k`` away from
    ``n t`` are below :math:`e^{-A}` once :math:`k \ge A / 3 + \sqrt{A^2 / 9 + 2 A \sigma^2}`,
    :math:`\sigma^2 = n t (1 - t)` (Bernstein's inequality). With
    :math:`A = 50 + \log(n + 1)` the entries left out sum to below :math:`e^{-50}`.
    """
    a = NEGLIGIBLE_LOG + np.log(degree + 1.0)
    variance = degree * float(np.max(t * (1.0 - t), initial=0.0))
    return int(np.ceil(a / 3.0 + np.sqrt(a * a / 9.0 + 2.0 * a * variance)))


def _bernstein_band(degree: int, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The band of basis entries that matter at each parameter: ``columns`` int32 ``(m, w)``,
    the index of each entry (row ``j`` the run from its first, ``first[j] .. first[j] + w - 1``),
    and ``band`` float64 ``(m, w)`` the entries. Computed in two arrays of the band's size, in
    place: fresh memory is slow to touch the first time.
    """
    width = min(degree + 1, 2 * _band_half_width(degree, t) + 2)
    first = np.clip(np.rint(degree * t).astype(np.int64) - width // 2, 0, degree + 1 - width)
    # 32-bit indices: a degree is far below 2**31; half the memory of the CSR matrix's columns.
    columns = (first[:, None] + np.arange(width)).astype(np.int32)
    log_band = _log_binomials(degree)[columns]
    term = np.empty_like(log_band)
    with np.errstate(divide="ignore", invalid="ignore"):
        # log C(n, i) + i log t + (n - i) log(1 - t), added in that order.
        log_band += np.multiply(np.log(t)[:, None], columns, out=term)
        np.subtract(degree, columns, out=term)
        log_band += np.multiply(np.log1p(-t)[:, None], term, out=term)
    # What cannot matter is exactly 0 (see LOG_UNDERFLOW), never a subnormal exp().
    np.copyto(log_band, -np.inf, where=~(log_band >= LOG_UNDERFLOW))
    band = np.exp(log_band, out=log_band)
    # log(0) * 0 is NaN: the end rows are the unit vectors, exactly.
    band[t == 0.0] = np.eye(1, width, 0)
    band[t == 1.0] = np.eye(1, width, width - 1)
    return columns, band


def _bernstein_direct(degree: int, t: np.ndarray) -> np.ndarray:
    """The basis ``(m, degree + 1)`` by the textbook product, for degrees up to
    :data:`DIRECT_MAX_DEGREE` only, where no factor can overflow or underflow to harm and the
    ends are exact without the log space's special case."""
    i = np.arange(degree + 1)
    return _binomials(degree) * t[:, None] ** i * (1.0 - t)[:, None] ** (degree - i)


def _direct_basis(degree: int, t: np.ndarray) -> np.ndarray:
    """:func:`_bernstein_direct`, remembered when the basis is small (then read-only); a
    remembered basis is the one that computing it again would give, bit for bit."""
    if t.size * (degree + 1) <= BASIS_MEMO_ENTRIES:
        return _memoised_direct_basis(degree, t.tobytes())
    return _bernstein_direct(degree, t)


@lru_cache(maxsize=BASIS_MEMO_SIZE)
def _memoised_direct_basis(degree: int, parameters: bytes) -> np.ndarray:
    """The direct basis at the float64 parameters whose bytes are ``parameters``, read-only."""
    basis = _bernstein_direct(degree, np.frombuffer(parameters, dtype=np.float64))
    basis.flags.writeable = False
    return basis


def _band_matrix(degree: int, t: np.ndarray) -> sparse.csr_array:
    """The basis at ``t`` as a sparse ``(m, degree + 1)`` matrix of its bands
    (:func:`_bernstein_band`), from the bands :func:`shared_bands` keeps, if it is in effect."""
    shared = _SHARED_BANDS.get()
    return _as_band_matrix(degree, t) if shared is None else shared.band_matrix(degree, t)


class _SharedBands:
    """The band matrices of the chunks of parameters of one tie-break, read-only, keyed by
    degree and the parameters' bytes, kept until they hold :data:`BAND_MEMO_BYTES`."""

    def __init__(self) -> None:
        self._kept: dict[tuple[int, bytes], sparse.csr_array] = {}
        self._room = BAND_MEMO_BYTES

    def band_matrix(self, degree: int, t: np.ndarray) -> sparse.csr_array:
        key = (degree, t.tobytes())
        matrix = self._kept.get(key)
        if matrix is None:
            matrix = _as_band_matrix(degree, t)
            arrays = (matrix.data, matrix.indices, matrix.indptr)
            size = sum(array.nbytes for array in arrays)
            if size <= self._room:
                for array in arrays:
                    array.flags.writeable = False
                self._kept[key] = matrix
                self._room -= size
        return matrix


_SHARED_BANDS: ContextVar[_SharedBands | None] = ContextVar("shared_bands", default=None)


@contextmanager
def shared_bands() -> Iterator[None]:
    """Within this context (of one thread or task), Bézier curves above
    :data:`DIRECT_MAX_DEGREE` evaluated at the same chunk of parameters share its basis bands,
    computed once: for the candidates of one tie-break. Leaving it drops them."""
    token = _SHARED_BANDS.set(_SharedBands())
    try:
        yield
    finally:
        _SHARED_BANDS.reset(token)


def _as_band_matrix(degree: int, t: np.ndarray) -> sparse.csr_array:
    """The bands of :func:`_bernstein_band` at ``t`` as a CSR matrix: row ``j`` holds its band
    from its first column on, so a product with the nodes reads each row's window of nodes where
    it lies, with no copy of the windows."""
    columns, band = _bernstein_band(degree, t)
    rows, width = band.shape
    # 32-bit row starts: a chunk's entries are far below 2**31.
    starts = np.arange(0, rows * width + 1, width, dtype=np.int32)
    return sparse.csr_array((band.reshape(-1), columns.reshape(-1), starts),
                            shape=(rows, degree + 1))


@cache
def _binomials(degree: int) -> np.ndarray:
    """``C(degree, i)`` as exact floats (only used up to :data:`DIRECT_MAX_DEGREE`)."""
    values = np.array([math.comb(degree, i) for i in range(degree + 1)], dtype=np.float64)
    values.flags.writeable = False
    return values


def bernstein_basis(degree: int, t: ArrayLike) -> np.ndarray:
    """The Bernstein basis of ``degree`` at parameters ``t``, shape ``(m, degree + 1)``.

    Above :data:`DIRECT_MAX_DEGREE` computed in log space (see the module docstring), so it
    neither overflows nor underflows to nonsense at any degree; only the band of entries that
    can matter (:func:`_band_half_width`, about 520 of 2001 at degree 2000) is computed, the
    rest, and any entry below :data:`LOG_UNDERFLOW`, are exactly 0.

    >>> bernstein_basis(2, [0.0, 0.5, 1.0]).round(12).tolist()
    [[1.0, 0.0, 0.0], [0.25, 0.5, 0.25], [0.0, 0.0, 1.0]]
    """
    t = np.atleast_1d(np.asarray(t, dtype=np.float64))
    if degree <= DIRECT_MAX_DEGREE:
        return _bernstein_direct(degree, t)
    columns, band = _bernstein_band(degree, t)
    basis = np.zeros((t.size, degree + 1))
    np.put_along_axis(basis, columns, band, axis=1)
    return basis


def elevate(nodes: np.ndarray) -> np.ndarray:
    r"""The same Bézier curve one degree higher: nodes ``(..., m + 1, d)`` to ``(..., m + 2, d)``.

    .. math:: Q_j = \frac{j}{m + 1} P_{j - 1} + \Bigl(1 - \frac{j}{m + 1}\Bigr) P_j

    Leading axes, if any, index separate curves (the segments of a piecewise curve).
    """
    m = nodes.shape[-2] - 1
    w, rest = _elevation_weights(m)
    raised = np.empty((*nodes.shape[:-2], m + 2, nodes.shape[-1]))
    raised[..., 0, :] = nodes[..., 0, :]
    raised[..., -1, :] = nodes[..., -1, :]
    raised[..., 1:-1, :] = w * nodes[..., :-1, :] + rest * nodes[..., 1:, :]
    return raised


@cache
def _elevation_weights(m: int) -> tuple[np.ndarray, np.ndarray]:
    """The weights ``j / (m + 1)`` and ``1 - j / (m + 1)``, ``j = 1 .. m``, as read-only
    columns ``(m, 1)``: :func:`elevate` of degree ``m``."""
    w = (np.arange(1, m + 1) / (m + 1))[:, None]
    rest = 1.0 - w
    w.flags.writeable = rest.flags.writeable = False
    return w, rest


def derivative_nodes(nodes: np.ndarray, order: int = 2) -> tuple[np.ndarray, ...]:
    r"""The curve's first ``order`` derivatives as Bézier nodes of the curve's own degree.

    .. math::

        z^{(k)} = \frac{n!}{(n - k)!} \sum_{i=0}^{n-k} \Delta^k P_i \, B_i^{n-k}, \qquad
        \Delta P_i = P_{i+1} - P_i,

        z' = \sum_{i=0}^{n-1} n (P_{i+1} - P_i) B_i^{n-1}, \qquad
        z'' = \sum_{i=0}^{n-2} n (n - 1) (P_{i+2} - 2 P_{i+1} + P_i) B_i^{n-2},

    each elevated ``k`` times back to degree ``n`` (a derivative of order above ``n`` is 0).
    ``nodes`` ``(..., n + 1, d)``; returns ``order`` arrays of that shape.
    """
    n = nodes.shape[-2] - 1
    # Differences of neighbouring nodes: np.diff's formula, written out for the node axis.
    differences, factor, derivatives = nodes, 1, []
    for k in range(1, order + 1):
        if k > n:
            derivatives.append(np.zeros_like(nodes))
            continue
        differences = differences[..., 1:, :] - differences[..., :-1, :]
        factor *= n - k + 1  # n! / (n - k)!, an exact integer
        raised = factor * differences
        for _ in range(k):
            raised = elevate(raised)
        derivatives.append(raised)
    return tuple(derivatives)


def evaluate_stacked(nodes: np.ndarray, t: np.ndarray) -> np.ndarray:
    r""":math:`\sum_i N_i B_i^n(t)` for stacked nodes ``(n + 1, k)``: ``(m, k)``.

    Each row multiplies its band of the basis with the matching window of nodes (a sparse
    product), in chunks so the work arrays stay small (a few MB) at any degree and any number of
    parameters.
    """
    degree = nodes.shape[0] - 1
    out = np.empty((t.size, nodes.shape[1]))
    basis = _direct_basis if degree <= DIRECT_MAX_DEGREE else _band_matrix
    # Chunks of degree + 1 entries a row even for a narrower band: each chunk's band is as wide
    # as its widest row needs, and short chunks keep the bands near the ends (narrow there)
    # narrow, which saves more than the calls that longer chunks would save.
    chunk = max(1, BASIS_CHUNK_ENTRIES // (degree + 1))
    for start in range(0, t.size, chunk):
        rows = slice(start, start + chunk)
        out[rows] = basis(degree, t[rows]) @ nodes
    return out


@cache
def _chebyshev_breakpoints(degree: int) -> np.ndarray:
    """:attr:`BezierCurve.breakpoints` of every curve of ``degree`` (read-only, kept per degree:
    the same for all of them, so their analyses sample the same parameters)."""
    pieces = max(1, int(np.ceil(PIECES_PER_ROOT_DEGREE * np.sqrt(degree))))
    breaks = 0.5 * (1.0 - np.cos(np.pi * np.arange(pieces + 1) / pieces))
    breaks[0], breaks[-1] = 0.0, 1.0
    breaks.flags.writeable = False
    return breaks


def _largest_norm(nodes: np.ndarray) -> float:
    """The largest row norm of ``nodes`` ``(k, d)``: the root of the largest square (sqrt is
    monotone and correctly rounded, so this is the largest norm exactly)."""
    return float(np.sqrt((nodes * nodes).sum(axis=1).max()))


class BezierCurve(CurveMethods):
    """The Bézier curve with control points ``P_0 .. P_n`` (eq. 5), in 2D or 3D.

    Args:
        control_points: ``(n + 1, 2)`` or ``(n + 1, 3)``, metres; ``n >= 1``. Copied.

    >>> curve = BezierCurve([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    >>> curve.evaluate([0.0, 0.5, 1.0]).tolist()
    [[0.0, 0.0], [1.0, 0.5], [2.0, 0.0]]
    >>> float(curve.curvature(0.5)[0])  # a right (clockwise) turn: negative
    -1.0
    """

    kind = "bezier"
    #: One polynomial: its pieces between breakpoints are no copies of one another.
    shapes = None

    def __init__(self, control_points: ArrayLike) -> None:
        self._nodes = as_points(control_points)
        first, second = derivative_nodes(self._nodes)
        d = self.dimension
        self._stacked = np.concatenate([self._nodes, first, second], axis=1)
        self._slices = tuple(slice(k * d, (k + 1) * d) for k in range(4))
        # Convex hull property of the hodographs: |z'| and |z''| never exceed these.
        self._bounds = (_largest_norm(first), _largest_norm(second))
        self.stationary_speed = STATIONARY_RTOL * self._bounds[0]

    @cached_property
    def _with_third(self) -> tuple[np.ndarray, float]:
        """Position and three derivatives stacked ``(n + 1, 4 d)``, and the bound on the third
        derivative's size: built when torsion is first asked for."""
        third = derivative_nodes(self._nodes, 3)[2]
        return np.concatenate([self._stacked, third], axis=1), _largest_norm(third)

    @property
    def control_points(self) -> np.ndarray:
        """``(n + 1, d)`` read-only."""
        return self._nodes

    @property
    def degree(self) -> int:
        return self._nodes.shape[0] - 1

    @property
    def dimension(self) -> int:
        return self._nodes.shape[1]

    @property
    def breakpoints(self) -> np.ndarray:
        """Chebyshev-spaced: ``(1 - cos(pi j / M)) / 2`` with ``M ~ sqrt(n)``; read-only."""
        return _chebyshev_breakpoints(self.degree)

    def evaluate(self, t: ArrayLike) -> np.ndarray:
        """Points ``(m, d)`` at parameters ``t`` ``(m,)``."""
        return evaluate_stacked(self._nodes, as_parameters(t))

    def derivatives(self, t: ArrayLike, order: int = 2) -> tuple[np.ndarray, ...]:
        """Position and the first ``order`` (2 or 3) derivatives, ``(m, d)`` each, from one
        basis matrix."""
        stacked = self._stacked if order == 2 else self._with_third[0]
        values = evaluate_stacked(stacked, as_parameters(t))
        return tuple(values[:, s] for s in self._slices[: order + 1])

    def derivative_bounds(self, t: ArrayLike, order: int = 2) -> tuple[np.ndarray, ...]:
        r"""Bounds ``(m,)`` on the size of the first ``order`` (2 or 3) derivatives near ``t``:
        the largest derivative control point (the same for every ``t``)."""
        m = np.atleast_1d(t).shape[0]
        bounds = np.full(m, self._bounds[0]), np.full(m, self._bounds[1])
        return bounds if order == 2 else (*bounds, np.full(m, self._with_third[1]))

    def __repr__(self) -> str:
        return f"BezierCurve(degree={self.degree}, dimension={self.dimension})"
