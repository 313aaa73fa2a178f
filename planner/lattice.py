"""Exact dynamic programming over the monotone (north/west) lattice.

With only ``N`` and ``W`` moves the grid between start and goal is a DAG whose nodes can be swept
row by row. In window coordinates (start at ``(0, 0)``, goal at ``(R-1, C-1)``) the cheapest cost
of reaching a node is

.. math::

    F_{r,c} = \\min\\left(F_{r-1,c} + n_{r-1,c},\\; F_{r,c-1} + w_{r,c-1}\\right),
    \\qquad F_{0,0} = 0,

with ``n`` the cost of the ``N`` edge leaving a node and ``w`` that of the ``W`` edge. Along one
row the ``W`` term is a sequential dependency, which a prefix sum removes: with
:math:`P_c = \\sum_{j<c} w_{r,j}` and :math:`G_c = F_{r-1,c} + n_{r-1,c}`,

.. math::

    F_{r,c} = P_c + \\min_{j \\le c} (G_j - P_j),

one ``cumsum`` over the whole array, then one add and one ``minimum.accumulate`` per row, each
vectorised across the columns. A missing ``W`` edge (``inf``) cuts the row into segments, each
scanned on its own.

Ties: an edge ``u -> v`` is *tight* when
:math:`F_u + c_{uv} \\le F_v + \\mathrm{tol} \\cdot F_{goal}`.
In exact arithmetic this is the same as :math:`F_u + c_{uv} + B_v = F_{goal}` (``B`` the cost to
the goal) for the edges that reach the goal, and it needs no backward DP. The number of tight
paths from each node to the goal,

.. math::

    K_{r,c} = [\\text{N tight}]\\, K_{r+1,c} + [\\text{W tight}]\\, K_{r,c+1}, \\qquad K_{goal} = 1,

is again a row recurrence, solved with suffix sums over runs of tight ``W`` edges. It runs in
float64, again in uint64 when a row sum may exceed 2**52, and in exact Python integers only when
the count itself may exceed 2**62.
"""

from __future__ import annotations

import itertools

import numpy as np

from planner.paths import TIE_RTOL, Optimum, first_paths

_CODE_N = 0  # index of "N" in DIRECTION_ORDER
_CODE_W = 1  # index of "W"
_EXACT_FLOAT = 2.0**52  # row sums of counts below this are exact in float64 (with a margin)
_EXACT_UINT64 = 2.0**62  # float estimates of counts below this are surely below 2**64


def monotone_costs(north: np.ndarray, west: np.ndarray) -> np.ndarray:
    """Float64 ``(R, C)``: the cheapest cost from ``(0, 0)`` to every node of the window.

    ``north`` is ``(R-1, C)``, the cost of the ``N`` edge leaving ``(r, c)``; ``west`` is
    ``(R, C-1)``, the cost of the ``W`` edge leaving ``(r, c)``; ``inf`` marks an edge that cannot
    be travelled. Unreachable nodes get ``inf``. The inputs are not modified.

    The sweep carries :math:`Q_r = F_r - P_r`, so that a row costs two numpy calls:
    :math:`Q_{r,c} = \\min_{j \\le c} (Q_{r-1,j} + D_{r-1,j})` with the precomputed
    :math:`D_{r-1} = P_{r-1} + n_{r-1} - P_r`.
    """
    rows, cols = west.shape[0], north.shape[1]
    finite_west = np.isfinite(west)
    prefix = np.zeros((rows, cols))
    cuts: dict[int, list[int]] = {}  # per row, the segment starts after each missing W edge
    if finite_west.all():
        np.cumsum(west, axis=1, out=prefix[:, 1:])
    else:
        np.cumsum(np.where(finite_west, west, 0.0), axis=1, out=prefix[:, 1:])
        cut_rows, cut_cols = np.nonzero(~finite_west)
        for r, c in zip(cut_rows.tolist(), cut_cols.tolist(), strict=True):
            cuts.setdefault(r, []).append(c + 1)
    step = prefix[:-1] + north
    step -= prefix[1:]
    offset = np.empty((rows, cols))  # Q
    offset[0].fill(np.inf)
    offset[0, 0] = 0.0
    for r in range(rows):
        row = offset[r]
        if r:
            np.add(offset[r - 1], step[r - 1], out=row)
        if r in cuts:
            bounds = [0, *cuts[r], cols]
            for lo, hi in itertools.pairwise(bounds):
                np.minimum.accumulate(row[lo:hi], out=row[lo:hi])
        else:
            np.minimum.accumulate(row, out=row)
    offset += prefix
    return offset


def tight_edges(cost: np.ndarray, north: np.ndarray,
                west: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bool ``(R-1, C)`` and ``(R, C-1)``: the N and W edges that lie on a cheapest path from the
    start to their head node (within :data:`~planner.paths.TIE_RTOL` of the goal's cost)."""
    slack = TIE_RTOL * cost[-1, -1]
    reached = np.isfinite(cost)
    tight_north = reached[:-1] & (cost[:-1] + north <= cost[1:] + slack)
    tight_west = reached[:, :-1] & (cost[:, :-1] + west <= cost[:, 1:] + slack)
    return tight_north, tight_west


def count_to_goal(tight_north: np.ndarray, tight_west: np.ndarray,
                  dtype: type = np.float64) -> tuple[np.ndarray, object]:
    """The number of tight paths from each node to the goal, ``(R, C)`` of ``dtype``, and the
    largest row sum of those counts (a ``dtype`` value; meaningless for uint64 if it wrapped).

    Each row is a suffix sum minus a suffix sum, so a dtype is exact while every row sum is:
    float64 below 2**53; uint64 always, for counts below 2**64 (the subtraction is modulo 2**64,
    so an overflowing intermediate sum cancels); ``object`` (Python ints) always.
    """
    rows, cols = tight_west.shape[0], tight_north.shape[1]
    # run_end[r, c]: the last column reachable from c along tight W edges of row r.
    stops = np.concatenate([~tight_west, np.ones((rows, 1), dtype=bool)], axis=1)
    run_end = np.where(stops, np.arange(cols), cols)
    run_end = np.minimum.accumulate(run_end[:, ::-1], axis=1)[:, ::-1]
    past_index = cols - run_end - 1  # suffix[cols - e - 1]: the sum of entering[e + 1:]
    count = np.zeros((rows, cols), dtype=dtype)
    entering = np.zeros(cols, dtype=dtype)  # paths to the goal through the N edge of each node
    entering[-1] = 1  # the goal itself
    suffix = np.zeros(cols + 1, dtype=dtype)  # suffix[k]: sum of the last k entries of entering
    past = np.empty(cols, dtype=dtype)
    largest_row = suffix[0]
    for r in range(rows - 1, -1, -1):
        if r < rows - 1:
            np.multiply(tight_north[r], count[r + 1], out=entering)
        np.cumsum(entering[::-1], out=suffix[1:])
        largest_row = max(largest_row, suffix[-1])
        np.take(suffix, past_index[r], out=past)
        np.subtract(suffix[:0:-1], past, out=count[r])  # suffix[cols - c] - suffix[cols - e - 1]
    return count, largest_row


def optimum(north: np.ndarray, west: np.ndarray, tie_cap: int) -> Optimum:
    """The optimal cost, the exact number of optimal paths and the first ``tie_cap`` of them.

    ``north`` (``(R-1, C)``) and ``west`` (``(R, C-1)``) as in :func:`monotone_costs`. Codes are
    ``0`` for N and ``1`` for W; paths come in lexicographic order (N before W).
    """
    rows, cols = west.shape[0], north.shape[1]
    edges = (rows - 1) * cols + rows * (cols - 1)
    cost = monotone_costs(north, west)
    best = float(cost[-1, -1])
    if not np.isfinite(best):
        return Optimum(best, [], 0, None, edges)
    tight_north, tight_west = tight_edges(cost, north, west)
    count, largest_row = count_to_goal(tight_north, tight_west)
    if not largest_row < _EXACT_FLOAT:
        # The float count is inexact now but off by a tiny fraction (the rounding of at most
        # rows * cols additions), far inside the factor 4 between 2**62 and 2**64: enough to choose.
        exact = np.uint64 if count[0, 0] < _EXACT_UINT64 else object
        count, _ = count_to_goal(tight_north, tight_west, dtype=exact)
    goal = (rows - 1, cols - 1)

    def successors(node: tuple[int, int]) -> list[tuple[int, tuple[int, int]]]:
        r, c = node
        steps = []
        if r < rows - 1 and tight_north[r, c] and count[r + 1, c] > 0:
            steps.append((_CODE_N, (r + 1, c)))
        if c < cols - 1 and tight_west[r, c] and count[r, c + 1] > 0:
            steps.append((_CODE_W, (r, c + 1)))
        return steps

    first = first_paths((0, 0), goal, successors, tie_cap)
    return Optimum(best, first, int(count[0, 0]), None, edges)
