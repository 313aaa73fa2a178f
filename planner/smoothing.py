r"""The ``"piecewise"`` curve: straight runs joined by rounded corners, close to the path.

One Bézier through every node (the paper's curve) is smooth but, at high degree, a weighted
average of far-away nodes: it drifts several cells from the planned path. The piecewise curve
keeps the path's straight runs and rounds only its real corners (collinear nodes, as in
``NNNW``, are no corners), so it stays within 0.2 cells of the path at any length and meets the
start and goal exactly.

Each corner at node :math:`V`, arriving along unit :math:`u_1` and leaving along :math:`u_2`
(turn angle :math:`\theta`), is two cubic Bézier segments, mirror images of each other:

.. math::

    B = \bigl(V - d u_1,\; V - \alpha d u_1,\; V - \beta d u_1,\; J\bigr), \quad
    E = \bigl(J,\; V + \beta d u_2,\; V + \alpha d u_2,\; V + d u_2\bigr), \quad
    J = V + \tfrac{\beta d}{2} (u_2 - u_1).

Three collinear control points at each end make the curvature 0 where the corner meets the
straight runs, the symmetry makes the two halves' curvatures equal at :math:`J`, and
:math:`B_2, J, E_1` are collinear with :math:`J` their midpoint: the curve is :math:`G^2`
(continuous tangent *and* curvature), so a drone's lateral acceleration never jumps.
The curve is farthest from the path at :math:`J`, at distance
:math:`\tfrac{\beta d}{2} \sin\theta` from the legs; :math:`d` is chosen to keep that within
:data:`CORNER_DEVIATION` cells, and no larger than half of either leg (a whole leg for the first
and last), so neighbouring corners never overlap.
"""

from __future__ import annotations

from functools import cache, cached_property

import numpy as np
from numpy.typing import ArrayLike

from planner.bezier import bernstein_basis, derivative_nodes
from planner.checks import as_parameters, as_points, check_cell_size
from planner.curvebase import CurveMethods
from planner.errors import CurveError

#: Corner shape (see the module docstring), from a search over both: a right-angle corner
#: between one-cell legs then peaks at 2.5 / cell. alpha = 0.9 would lower that to 2.1 but
#: makes the corner's start so slow that the numerics need twice the pieces; below 0.75 the
#: peak passes 2.7.
ALPHA, BETA = 0.8, 0.5
#: Largest distance, in cells, from a corner's curve to the path: under the 0.2-cell promise
#: with room for the tolerance of how it is measured.
CORNER_DEVIATION = 0.15
#: Directions whose angle has a sine below this are collinear: the node between is no corner.
COLLINEAR_SINE = 1e-9
#: Gauss-Legendre points for each cubic's length, which only sets the curve's parameter scale.
LENGTH_GAUSS_POINTS = 16
#: The curve counts as stopped below this fraction of its top speed (it never does: every
#: segment built here moves).
STATIONARY_RTOL = 1e-13


@cache
def _length_rule() -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre on ``[0, 1]``: the cubic basis at its points ``(g, 4)`` and its weights."""
    x, w = np.polynomial.legendre.leggauss(LENGTH_GAUSS_POINTS)
    return bernstein_basis(3, 0.5 * (x + 1.0)), 0.5 * w


def _corner_segments(directions: np.ndarray, sizes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The two cubic halves of every corner ``(c, 4, d)`` each (see the module docstring),
    relative to the corner's vertex: computed without it, so that equal corners anywhere on
    the path have equal halves, bit for bit."""
    u1, u2 = directions[:-1], directions[1:]
    d = sizes[:, None, None]
    junction = 0.5 * BETA * sizes[:, None] * (u2 - u1)
    along_in = np.array([1.0, ALPHA, BETA])[None, :, None]
    arriving = -(d * along_in * u1[:, None, :])
    leaving = d * along_in[:, ::-1] * u2[:, None, :]
    first_half = np.concatenate([arriving, junction[:, None]], axis=1)
    second_half = np.concatenate([junction[:, None], leaving], axis=1)
    return first_half, second_half


def _straight_segment(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Lines as cubics with evenly spaced control points: ``(k, 4, d)``, constant speed."""
    lines = start[:, None, :] + (end - start)[:, None, :] * (np.arange(4) / 3.0)[None, :, None]
    lines[:, -1] = end  # exactly, not start + (end - start)
    return lines


def _corners(nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The path's real corners: its vertices ``(k + 1, d)`` with collinear nodes and repeated
    nodes removed, the unit leg directions ``(k, d)`` and leg lengths ``(k,)``."""
    steps = np.diff(nodes, axis=0)
    lengths = np.linalg.norm(steps, axis=1)
    scale = float(lengths.max())
    if scale == 0.0:
        raise CurveError("path.nodes", "the path has no length: all its nodes coincide")
    keep = lengths > 1e-12 * scale
    vertices = np.concatenate([nodes[:1], nodes[1:][keep]])
    units = steps[keep] / lengths[keep, None]
    dots = np.einsum("kd,kd->k", units[:-1], units[1:])
    sines = np.linalg.norm(units[1:] - dots[:, None] * units[:-1], axis=1)
    if np.any((dots < 0) & (sines < COLLINEAR_SINE)):
        node = int(np.flatnonzero((dots < 0) & (sines < COLLINEAR_SINE))[0]) + 1
        raise CurveError("path.nodes", f"the path turns back on itself at vertex {node}")
    turning = np.ones(len(vertices), dtype=bool)  # the ends, and every real corner
    turning[1:-1] = sines >= COLLINEAR_SINE
    vertices = vertices[turning]
    steps = np.diff(vertices, axis=0)
    lengths = np.linalg.norm(steps, axis=1)
    return vertices, steps / lengths[:, None], lengths


def _largest_norms(nodes: np.ndarray) -> np.ndarray:
    """The largest row norm of every segment's nodes ``(s, 4, d)``: ``(s,)``."""
    return np.sqrt(np.einsum("sjd,sjd->sj", nodes, nodes).max(axis=1))


def _shape_labels(local: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A label per segment ``(s,)`` from its shape ``(s, 4, d)``, equal for equal shapes and
    numbered from 0 in the order the shapes first occur, and each shape's first segment.

    A stable lexicographic sort puts equal shapes together, each group in path order; a new
    shape starts wherever a row differs from the one before."""
    keys = local.reshape(len(local), -1) + 0.0  # -0.0 becomes 0.0: the same point
    order = np.lexsort(keys.T[::-1])
    ordered = keys[order]
    new = np.ones(len(keys), dtype=bool)
    np.any(ordered[1:] != ordered[:-1], axis=1, out=new[1:])
    firsts = order[new]  # by sorted shape
    numbering = np.empty(len(firsts), dtype=np.intp)
    numbering[np.argsort(firsts)] = np.arange(len(firsts))  # sorted shape -> path order
    labels = np.empty(len(keys), dtype=np.intp)
    labels[order] = numbering[np.cumsum(new) - 1]
    return labels, np.sort(firsts)


class PiecewiseCurve(CurveMethods):
    """A curve of cubic Bézier segments traversed in order; ``t`` in proportion to length.

    Args:
        segments: ``(s, 4, d)`` control points, each segment's last equal to the next's first.
        shapes: ``(s, 4, d)`` each segment's control points relative to a point of its own,
            computed without where the segment lies (:meth:`through` does). The derivatives,
            which do not depend on where a segment lies, are taken from these; segments of equal
            shapes are translated copies, analysed once for all
            (:func:`planner.chebyshev.approximate`). Default: relative to each segment's first
            control point.

    Most callers want :meth:`through`, which builds the rounded-corner curve of a path and
    knows its shapes: a grid path turns the same few corners thousands of times.
    """

    kind = "piecewise"

    def __init__(self, segments: ArrayLike, shapes: ArrayLike | None = None) -> None:
        array = np.array(segments, dtype=np.float64)
        if array.ndim != 3 or array.shape[1] != 4 or array.shape[2] not in (2, 3):
            raise CurveError(
                "curve.control_points",
                f"expected segments of shape (s, 4, 2) or (s, 4, 3), got shape {array.shape}",
            )
        as_points(array.reshape(-1, array.shape[2]))  # finiteness, with the usual message
        array.flags.writeable = False
        self._segments = array
        local = array - array[:, :1] if shapes is None else np.asarray(shapes, dtype=np.float64)
        if local.shape != array.shape:
            raise CurveError(
                "shapes", f"expected the shape of the segments, {array.shape}, got {local.shape}"
            )
        as_points(local.reshape(-1, array.shape[2]), "shapes")
        # One set of derivative nodes, one length and one bound per shape, taken from its
        # first segment and shared by its copies.
        self.shapes, representatives = _shape_labels(local)
        self._shape_points = local[representatives]
        first, second = derivative_nodes(self._shape_points)
        self._shape_derivatives = np.concatenate([first, second], axis=2)  # (shapes, 4, 2 d)
        lengths = self._segment_lengths(first)[self.shapes]
        self._knots = np.concatenate([[0.0], np.cumsum(lengths)]) / lengths.sum()
        self._knots[-1] = 1.0
        self._spans = np.diff(self._knots)
        # |z'| and |z''| never exceed these on a segment (convex hull), in the global t.
        self._bounds = (
            _largest_norms(first)[self.shapes] / self._spans,
            _largest_norms(second)[self.shapes] / self._spans**2,
        )
        self.stationary_speed = STATIONARY_RTOL * float(self._bounds[0].max())

    @cached_property
    def _with_third(self) -> tuple[np.ndarray, np.ndarray]:
        """Every shape's three derivatives stacked ``(shapes, 4, 3 d)``, and the bound ``(s,)``
        on the third derivative's size on each segment in the global ``t``: built when torsion
        is first asked for."""
        third = derivative_nodes(self._shape_points, 3)[2]
        return (
            np.concatenate([self._shape_derivatives, third], axis=2),
            _largest_norms(third)[self.shapes] / self._spans**3,
        )

    @classmethod
    def through(cls, nodes: ArrayLike, *, cell_size_m: float) -> PiecewiseCurve:
        """The rounded-corner curve of the path through ``nodes`` ``(n, 2 | 3)``."""
        cell = check_cell_size(cell_size_m)
        vertices, directions, lengths = _corners(as_points(nodes, "path.nodes"))
        # Each interior leg is shared by two corners, the first and last by one.
        shares = lengths / 2.0
        shares[[0, -1]] = lengths[[0, -1]]
        dots = np.einsum("kd,kd->k", directions[:-1], directions[1:])
        sines = np.linalg.norm(directions[1:] - dots[:, None] * directions[:-1], axis=1)
        sizes = np.minimum.reduce(
            [2.0 * CORNER_DEVIATION * cell / (BETA * sines), shares[:-1], shares[1:]]
        )
        first_local, second_local = _corner_segments(directions, sizes)
        corner = vertices[1:-1, None, :]
        first_half, second_half = corner + first_local, corner + second_local
        starts = np.concatenate([vertices[:1], second_half[:, -1]])
        ends = np.concatenate([first_half[:, 0], vertices[-1:]])
        straights = _straight_segment(starts, ends)
        # Each run's shape, computed without where it lies: its leg less the corners' parts.
        run = lengths - (np.concatenate([[0.0], sizes]) + np.concatenate([sizes, [0.0]]))
        run_local = _straight_segment(np.zeros_like(directions), directions * run[:, None])
        runs = run > 1e-12 * cell
        # Where a run is empty its two ends differ only by rounding: make them one point, so
        # the curve is exactly continuous and starts and ends exactly at the path's ends.
        empty = np.flatnonzero(~runs)
        inner = empty[empty < len(sizes)]
        first_half[inner, 0] = starts[inner]
        if not runs[-1]:
            second_half[-1, -1] = vertices[-1]
        # Order: run 0, corner 1 (two halves), run 1, corner 2, ..., run k; empty runs dropped.
        corners = len(sizes)
        pieces = np.empty((3 * corners + 1, 4, vertices.shape[1]))
        local = np.empty_like(pieces)
        for every, absolute, relative in (
            (slice(0, None, 3), straights, run_local),
            (slice(1, None, 3), first_half, first_local),
            (slice(2, None, 3), second_half, second_local),
        ):
            pieces[every], local[every] = absolute, relative
        keep = np.ones(len(pieces), dtype=bool)
        keep[0::3] = runs
        return cls(pieces[keep], local[keep])

    @staticmethod
    def _segment_lengths(first: np.ndarray) -> np.ndarray:
        """Each segment's length ``(s,)`` from its derivative nodes ``(s, 4, d)``."""
        basis, weights = _length_rule()
        velocity = basis @ first  # (s, g, d)
        return np.sqrt(np.einsum("sgd,sgd->sg", velocity, velocity)) @ weights

    @property
    def control_points(self) -> np.ndarray:
        """``(segments, 4, d)`` read-only: every segment's four control points."""
        return self._segments

    @property
    def dimension(self) -> int:
        return self._segments.shape[2]

    @property
    def breakpoints(self) -> np.ndarray:
        """The joints between segments ``(s + 1,)``."""
        return self._knots

    def _locate(self, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        t = as_parameters(t)
        segment = self._knots[1:-1].searchsorted(t, side="right")  # inner knots at or before t
        # take(), not a fancy index: the same gather, at a third of the cost on short arrays
        # (a short path's curve is analysed in a few hundred parameters at a time).
        u = ((t - self._knots.take(segment)) / self._spans.take(segment)).clip(0.0, 1.0)
        return segment, u

    def evaluate(self, t: ArrayLike) -> np.ndarray:
        """Points ``(m, d)`` at parameters ``t`` ``(m,)``."""
        segment, u = self._locate(t)
        return np.einsum("mj,mjd->md", bernstein_basis(3, u), self._segments.take(segment, 0))

    def derivatives(self, t: ArrayLike, order: int = 2) -> tuple[np.ndarray, ...]:
        """Position and the first ``order`` (2 or 3) derivatives with respect to the global
        ``t``, ``(m, d)`` each."""
        segment, u = self._locate(t)
        basis = bernstein_basis(3, u)
        position = np.einsum("mj,mjd->md", basis, self._segments.take(segment, 0))
        rows = self._shape_derivatives if order == 2 else self._with_third[0]
        values = np.einsum("mj,mjk->mk", basis, rows.take(self.shapes.take(segment), 0))
        d, scale = self.dimension, 1.0 / self._spans.take(segment)[:, None]
        derivatives = [position]
        for k in range(order):  # the k + 1-th derivative: its columns, scaled to the global t
            derivatives.append(values[:, k * d: (k + 1) * d] * scale ** (k + 1))
        return tuple(derivatives)

    def derivative_bounds(self, t: ArrayLike, order: int = 2) -> tuple[np.ndarray, ...]:
        r"""Bounds ``(m,)`` on the size of the first ``order`` (2 or 3) derivatives on the
        segment of each ``t``."""
        segment, _ = self._locate(t)
        bounds = self._bounds[0].take(segment), self._bounds[1].take(segment)
        return bounds if order == 2 else (*bounds, self._with_third[1].take(segment))

    def __repr__(self) -> str:
        return f"PiecewiseCurve(segments={len(self._segments)}, dimension={self.dimension})"
