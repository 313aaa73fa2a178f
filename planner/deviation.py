r"""How far a curve strays from the planned path: exact point-to-polyline distance, and its
maximum along the curve.

.. math::

    \max_{t \in [0, 1]} \; \min_{p \in \text{polyline}} \lVert z(t) - p \rVert

The inner minimum is exact (:class:`PolylineDistance`, a k-d tree over short pieces of the
polyline); the outer maximum samples the curve at equal arc length and refines around its
worst peaks (:func:`max_deviation`). A curve reports it as ``curve.max_deviation(path)``
(:class:`planner.curvebase.CurveMethods`).
"""

from __future__ import annotations

import statistics
from functools import cache, cached_property
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

from planner.checks import as_points
from planner.errors import CurveError

if TYPE_CHECKING:
    # The protocol sits at the top (planner.curve); a type-only import runs nothing.
    from planner.curve import Curve


class PolylineDistance:
    """Exact distance from points to a polyline, with a k-d tree so long paths stay fast.

    The polyline's segments are cut into pieces no longer than ``2 h``; a point's nearest piece
    then has its midpoint within ``distance + h``, so asking the tree for every midpoint in that
    radius never misses the nearest piece: the answer is exact, not sampled.
    """

    #: Nearest midpoints checked first; most queries are settled by them alone.
    NEIGHBOURS = 8
    #: Up to this many (point, segment) pairs every pair is measured: no tree to build.
    BRUTE_FORCE_PAIRS = 1 << 16
    #: Points asked of the tree at a time.
    QUERY_CHUNK = 1 << 11

    def __init__(self, polyline: np.ndarray) -> None:
        self._starts, self._ends = polyline[:-1], polyline[1:]
        # For measuring every pair: the segments' starts and directions coordinate-major
        # ``(d, k, 1)``, and each segment's 1 / |b - a|^2 ``(k, 1)`` (0 for a repeated node:
        # u = 0 there). Segments run down the first axis, points along the second: the nearest
        # segment of every point is one reduction over whole rows.
        self._a = np.ascontiguousarray(self._starts.T)[:, :, None]
        self._ab = np.ascontiguousarray((self._ends - self._starts).T)[:, :, None]
        squared = (self._ab * self._ab).sum(axis=0)
        self._inverse_squared = np.divide(
            1.0, squared, out=np.zeros_like(squared), where=squared > 0
        )

    @cached_property
    def _pieces(self) -> tuple[np.ndarray, np.ndarray, float, cKDTree]:
        """The segments cut into pieces ``a -> b``, half the longest piece, and a tree of the
        pieces' midpoints; built on first use (short polylines never need them)."""
        starts, ends = self._starts, self._ends
        lengths = np.linalg.norm(ends - starts, axis=1)
        piece = max(float(np.median(lengths)), float(lengths.max()) / 64.0, 1e-300)
        cuts = np.maximum(1, np.ceil(lengths / piece).astype(np.int64))
        owner = np.repeat(np.arange(len(starts)), cuts)
        k = np.arange(owner.size) - np.repeat(np.cumsum(cuts) - cuts, cuts)
        fraction = np.stack([k, k + 1], axis=1) / np.repeat(cuts, cuts)[:, None]
        direction = (ends - starts)[owner]
        a = starts[owner] + fraction[:, :1] * direction
        b = starts[owner] + fraction[:, 1:] * direction
        half = 0.5 * float(np.linalg.norm(b - a, axis=1).max())
        return a, b, half, cKDTree(0.5 * (a + b))

    @staticmethod
    def _to_segments(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Distances from points ``(m, 1, d)`` to segments ``a -> b`` (``(m | 1, k, d)``).

        Coordinate by coordinate, as :meth:`_to_every_segment` measures: arrays of points and
        segments rather than of their 2 or 3 coordinates.
        """
        dims = range(points.shape[-1])
        ab = [b[..., i] - a[..., i] for i in dims]
        ap = [points[..., i] - a[..., i] for i in dims]
        denom = sum(x * x for x in ab)
        along = sum(x * y for x, y in zip(ap, ab, strict=True))
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.where(denom > 0, np.clip(along / denom, 0.0, 1.0), 0.0)
        return np.sqrt(sum((x - u * y) ** 2 for x, y in zip(ap, ab, strict=True)))

    def _to_every_segment(self, points: np.ndarray) -> np.ndarray:
        """Distances from points ``(m, d)`` to their nearest segment, measuring every pair
        ``(k, m)`` at once, coordinate by coordinate and in place: short paths need only these
        few array operations."""
        offsets = [points[:, i] - a for i, a in enumerate(self._a)]
        along = offsets[0] * self._ab[0]
        for offset, ab in zip(offsets[1:], self._ab[1:], strict=True):
            along += offset * ab
        u = (along * self._inverse_squared).clip(0.0, 1.0)
        for offset, ab in zip(offsets, self._ab, strict=True):
            offset -= u * ab
            offset *= offset
        squared = offsets[0]
        for offset in offsets[1:]:
            squared += offset
        # sqrt is monotone and correctly rounded: the root of the least square is the least root.
        return np.sqrt(squared.min(axis=0))

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """Distance ``(m,)`` from each of ``points`` ``(m, d)`` to the polyline."""
        if len(points) * len(self._starts) <= self.BRUTE_FORCE_PAIRS:
            return self._to_every_segment(points)
        # A chunk at a time: the work arrays of a query hold NEIGHBOURS pieces a point, some
        # 1 kB; a long path's ten thousand samples at once would hold 10 MB.
        return np.concatenate([
            self._to_nearest_pieces(points[start:start + self.QUERY_CHUNK])
            for start in range(0, len(points), self.QUERY_CHUNK)
        ])

    def _to_nearest_pieces(self, points: np.ndarray) -> np.ndarray:
        """:meth:`__call__` by the tree of pieces."""
        a, b, half, tree = self._pieces
        k = min(self.NEIGHBOURS, tree.n)
        mid_dist, pieces = tree.query(points, k=k)
        pieces = pieces.reshape(len(points), k)
        mid_dist = mid_dist.reshape(len(points), k)
        best = self._to_segments(points[:, None, :], a[pieces], b[pieces]).min(axis=1)
        if k == tree.n:
            return best
        # A piece not among the k nearest midpoints is at least (k-th midpoint distance - h)
        # away; where that could beat `best`, ask the tree for every candidate.
        for i in np.flatnonzero(mid_dist[:, -1] - half < best):
            near = np.array(tree.query_ball_point(points[i], best[i] + half))
            best[i] = self._to_segments(points[i], a[near], b[near]).min()
        return best


#: Deviation samples per polyline segment length of curve: the distance to the polyline
#: changes character at every node, so sampling follows the nodes' spacing.
DEVIATION_SAMPLES_PER_SEGMENT = 4
#: Cap on those samples, for polylines whose segments differ wildly in length.
DEVIATION_MAX_SAMPLES = 200_000
#: Local refinement around the worst samples: each round samples the bracket at this many
#: points and narrows it 32-fold, so two rounds locate a peak to ~1e-3 of the sample spacing
#: and its value (flat at a peak) to ~1e-7 of it.
DEVIATION_REFINE_POINTS = 65
DEVIATION_REFINE_ROUNDS = 2
#: Local maxima refined: the worst ones by sampled value.
DEVIATION_CANDIDATES = 16


@cache
def _refine_grid() -> np.ndarray:
    """``DEVIATION_REFINE_POINTS`` even fractions from 0 to 1, read-only."""
    grid = np.linspace(0.0, 1.0, DEVIATION_REFINE_POINTS)
    grid.flags.writeable = False
    return grid


def max_deviation(curve: Curve, polyline: ArrayLike) -> float:
    r"""The largest distance from the curve to the polyline, in metres.

    .. math::

        \max_{t \in [0, 1]} \; \min_{p \in \text{polyline}} \lVert z(t) - p \rVert

    Distances to the polyline are exact (:class:`PolylineDistance`). The outer maximum samples
    the curve at equal arc length, :data:`DEVIATION_SAMPLES_PER_SEGMENT` samples per median
    polyline segment, and at every joint between the curve's pieces; then it resamples a
    narrowing bracket around each of the worst local maxima. The distance changes by at most
    the arc length moved, so a peak no refinement visits is under-reported by at most half a
    sample spacing (an eighth of a cell for a grid path). A refined peak is located to
    1/2048 of its bracket (two sample spacings), so it is under-reported by at most about a
    thousandth of a sample spacing where the peak is a kink (the nearest segment changes
    there, as it usually does on a grid path), and by far less where it is smooth.
    """
    nodes = as_points(polyline, "path.nodes")
    if nodes.shape[1] != curve.dimension:
        raise CurveError(
            "path.nodes", f"has {nodes.shape[1]} coordinates, the curve has {curve.dimension}"
        )
    distance = PolylineDistance(nodes)
    table = curve.arc_length_table
    legs = nodes[1:] - nodes[:-1]
    step = statistics.median(np.sqrt((legs * legs).sum(axis=1)).tolist())
    step = step / DEVIATION_SAMPLES_PER_SEGMENT if step > 0 else table.length
    count = int(min(np.ceil(table.length / max(step, 1e-300)), DEVIATION_MAX_SAMPLES))
    along = table.approximate_parameters(np.linspace(0.0, table.length, max(count, 1) + 1))
    t = np.unique(np.concatenate([along, curve.breakpoints]))
    d = distance(curve.evaluate(t))
    worst = float(d.max())
    is_peak = np.ones(d.size, dtype=bool)
    if d.size > 2:
        is_peak[1:-1] = d[1:-1] >= np.maximum(d[:-2], d[2:])
    # Between samples the distance exceeds the larger neighbour by at most half the arc
    # between them: only peaks within that of the worst sample can hide a larger value.
    spacing = table.length / max(count, 1)
    peaks = np.flatnonzero(is_peak & (d >= worst - 0.5 * spacing))
    peaks = peaks[np.argsort(d[peaks])[::-1][:DEVIATION_CANDIDATES]]
    lo = t[np.maximum(peaks - 1, 0)]
    hi = t[np.minimum(peaks + 1, t.size - 1)]
    grid = _refine_grid()
    # |z'| never exceeds this anywhere (convex hull of the hodograph, piece by piece).
    speed_bound = float(curve.derivative_bounds(curve.breakpoints)[0].max())
    for refinement in range(1, DEVIATION_REFINE_ROUNDS + 1):
        trial = lo[:, None] + (hi - lo)[:, None] * grid
        dt = distance(curve.evaluate(trial.ravel())).reshape(trial.shape)
        worst = float(dt.max(initial=worst))  # no bracket left: nothing changes
        if refinement == DEVIATION_REFINE_ROUNDS:
            break  # no round left to sample narrower brackets
        best = dt.argmax(axis=1)
        rows = np.arange(len(lo))
        centre = trial[rows, best]
        half = (hi - lo) / (DEVIATION_REFINE_POINTS - 1)
        # The distance moves no faster than the curve: in the next bracket (within `half` of
        # `centre`) it stays below d(centre) + speed_bound * half. Brackets where that is below
        # the worst so far cannot change the answer, and are dropped: the result is the same.
        keep = dt[rows, best] + speed_bound * half >= worst
        centre, half = centre[keep], half[keep]
        lo, hi = np.maximum(centre - half, 0.0), np.minimum(centre + half, 1.0)
    return worst
