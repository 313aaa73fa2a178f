"""Exact dynamic programming over the monotone (north/west) lattice, and its parts for stacks.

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

one ``cumsum`` over the whole array, then one add and one running minimum per row, each
vectorised across the columns. A missing ``W`` edge (``inf``) cuts the row into segments, each
scanned on its own.

Ties: an edge ``u -> v`` is *tight* when
:math:`F_u + c_{uv} \\le F_v + \\mathrm{tol} \\cdot F_{goal}`.
In exact arithmetic this is the same as :math:`F_u + c_{uv} + B_v = F_{goal}` (``B`` the cost to
the goal) for the edges that reach the goal, and it needs no backward DP. The number of tight
paths from each node to the goal,

.. math::

    K_{r,c} = [\\text{N tight}]\\, K_{r+1,c} + [\\text{W tight}]\\, K_{r,c+1}, \\qquad K_{goal} = 1,

needs only the *band*, the nodes with :math:`K > 0` (on some optimal path). On random weights
that is a thin ribbon along the optimum, a few thousand of a million nodes, so
:func:`count_on_band` walks it back from the goal one anti-diagonal at a time, with Python ints
(exact at any size). When the band is too wide for that (uniform weights: every node),
:func:`count_on_lattice` solves the recurrence over the whole lattice as a row recurrence, with
suffix sums over runs of tight ``W`` edges: in float64, again in uint64 when a row sum may exceed
2**52, and in exact Python integers only when the count itself may exceed 2**62. Either way the
first tied paths come from one depth-first walk along the band (:func:`lexicographic_paths`).

The same parts serve a stack of planes, the voxel lattice of :mod:`planner.space.lattice` with
``U`` (+layer) moves too: :func:`monotone_costs` and :func:`count_to_goal` take a *source*, what
enters each node from outside the plane (the layer below, the layer above), so a stack is swept
as planes; :func:`tight_edges`, :func:`count_on_band`, :func:`exact_count`, :func:`band_flags` and
:func:`band_budget` work on any number of axes. The moves and their axes, in move order: ``N``
along the rows (axis -2), ``W`` along the columns (axis -1), ``U`` along the layers (axis -3).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from planner.lattice_weights import ScalarCosts
from planner.paths import TIE_RTOL, Optimum

_CODE_N = 0  # index of "N" in DIRECTION_ORDER
_CODE_W = 1  # index of "W"
_MOVE_N = 1  # flag of a node whose tight N edge enters the band of optimal paths
_MOVE_W = 2  # the same for its W edge (and 4 for its U edge: move k has flag 1 << k)
_AXES = (-2, -1, -3)  # the axis each move advances, in move order N, W, U
_TAIL = slice(None, -1)  # the nodes an edge along an axis leaves: all but the last
_HEAD = slice(1, None)  # the nodes it enters: all but the first
_EXACT_FLOAT = 2.0**52  # row sums of counts below this are exact in float64 (with a margin)
_EXACT_UINT64 = 2.0**62  # float estimates of counts below this are surely below 2**64
#: Nodes per block of rows in monotone_costs' sweep: a block's rows of its arrays (256 KiB
#: each) stay in a core's L2 cache from one pass over the block to the next.
_SWEEP_BLOCK = 2**15
#: Edge costs as the solvers read them: an array, or the scalar costs of a window of the
#: lattice's weights, made block by block as the sweep reads them (no window-sized array).
Edges = np.ndarray | ScalarCosts


def monotone_costs(north: Edges, west: Edges, source: np.ndarray | None = None) -> np.ndarray:
    """Float64 ``(R, C)``: the cheapest cost from ``(0, 0)`` to every node of the window.

    ``north`` is ``(R-1, C)``, the cost of the ``N`` edge leaving ``(r, c)``; ``west`` is
    ``(R, C-1)``, the cost of the ``W`` edge leaving ``(r, c)``; ``inf`` marks an edge that cannot
    be travelled. Unreachable nodes get ``inf``. The inputs are not modified; each is read a
    block of rows at a time (``north[lo:hi]``), so :class:`ScalarCosts` serve as well as arrays.

    ``source`` (float64 ``(R, C)``), if given, is the cost of entering each node from outside the
    plane (in a stack, from the layer below), and the recurrence becomes
    :math:`F_{r,c} = \\min(S_{r,c}, F_{r-1,c} + n_{r-1,c}, F_{r,c-1} + w_{r,c-1})`; without it
    the plane is entered at the start alone (:math:`S_{0,0} = 0`, ``inf`` elsewhere).

    The sweep carries :math:`Q_r = F_r - P_r`, so that a row costs two numpy calls:
    :math:`Q_{r,c} = \\min_{j \\le c} (Q_{r-1,j} + D_{r-1,j})` with the precomputed
    :math:`D_{r-1} = P_{r-1} + n_{r-1} - P_r`; a source adds one, the minimum with
    :math:`S_r - P_r` before the scan. The rows go a block at a time (:data:`_SWEEP_BLOCK`
    nodes): the block's :math:`P`, :math:`D`, scans and :math:`F = Q + P` then visit rows that
    stay in cache, and :math:`P` is never held for the whole window.
    """
    rows, cols = west.shape[0], north.shape[1]
    block = max(1, _SWEEP_BLOCK // cols)
    # P of the block's rows after that of the row before the block: prefix[k] is P_{lo - 1 + k}.
    prefix = np.empty((min(block, rows) + 1, cols))
    prefix[:, 0] = 0.0
    offset = np.empty((rows, cols))  # Q, then F once no later row reads Q; D before the sweep
    # With every P finite no NaN can arise (D and S - P are finite or +inf, Q never -inf nor
    # -0.0), and then fmin, which does not look for NaN to propagate, gives minimum's bits. Sums
    # that overflow to inf (weights near 1e308) can make NaN, which minimum propagates: from the
    # first block with such a row on. The rows before that block have no NaN, so there the two
    # scans give the same bits, as if minimum had swept every row.
    scan = np.fmin.accumulate
    for lo in range(0, rows, block):
        hi = min(lo + block, rows)
        window = prefix[:hi - lo + 1]
        sums = window[1:]  # P of the block's rows
        west_rows = west[lo:hi]
        np.cumsum(west_rows, axis=1, out=sums[:, 1:])
        cuts: dict[int, list[tuple[int, int]]] = {}  # per row, its segments between missing W
        if not np.isfinite(sums[:, -1]).all():  # a missing W edge makes the rest of its row inf
            finite_west = np.isfinite(west_rows)
            np.cumsum(np.where(finite_west, west_rows, 0.0), axis=1, out=sums[:, 1:])
            cut_rows, cut_cols = np.nonzero(~finite_west)
            starts: dict[int, list[int]] = {}
            for r, c in zip((cut_rows + lo).tolist(), cut_cols.tolist(), strict=True):
                starts.setdefault(r, [0]).append(c + 1)
            cuts = {r: list(itertools.pairwise([*s, cols])) for r, s in starts.items()}
            if not np.isfinite(sums[:, -1]).all():
                scan = np.minimum.accumulate
        entry = None if source is None else source[lo:hi] - sums  # S - P, inf where none enters
        if lo == 0:  # the start's row: no row before it, so no D
            if entry is None:
                offset[0].fill(np.inf)
                offset[0, 0] = 0.0
            else:
                offset[0] = entry[0]
        first = max(lo, 1)
        np.add(window[first - lo:-1], north[first - 1:hi - 1], out=offset[first:hi])
        offset[first:hi] -= window[first - lo + 1:]
        below = offset[lo - 1:hi - 1] if lo else itertools.chain([None], offset[:hi - 1])
        for r, (row, before) in enumerate(zip(offset[lo:hi], below, strict=True), lo):
            if before is not None:
                np.add(before, row, out=row)  # Q_{r-1} + D_{r-1}
                if entry is not None:
                    np.minimum(row, entry[r - lo], out=row)  # propagates a NaN, as the scan may
            segments = cuts.get(r)
            if segments is None:
                scan(row, out=row)
            else:
                for start, stop in segments:
                    scan(row[start:stop], out=row[start:stop])
        done = max(lo - 1, 0)  # the rows from here to the block's last but one: no row reads Q
        offset[done:hi - 1] += window[done - lo + 1:-1]
        prefix[0] = window[-1]
    offset[-1] += prefix[0]
    return offset


def _moves(north: np.ndarray, west: np.ndarray,
           up: np.ndarray | None) -> tuple[np.ndarray, ...]:
    """The edge arrays in move order: N, W, and U on a stack."""
    return (north, west) if up is None else (north, west, up)


def _part(axis: int, part: slice) -> tuple[object, ...]:
    """The index that takes ``part`` of ``axis`` (counted from the end) and all of later axes."""
    return (Ellipsis, part, *[slice(None)] * (-axis - 1))


def tight_edges(cost: np.ndarray, north: np.ndarray, west: np.ndarray,
                up: np.ndarray | None = None) -> tuple[np.ndarray, ...]:
    """Bool ``(R-1, C)`` and ``(R, C-1)``: the N and W edges that lie on a cheapest path from the
    start to their head node (within :data:`~planner.paths.TIE_RTOL` of the goal's cost).

    On a stack (``cost`` ``(L, R, C)``, with ``up``) the same per move along its axis:
    ``(L, R-1, C)``, ``(L, R, C-1)`` and ``(L-1, R, C)`` for the U edges. Each edge array is
    one shorter than ``cost`` along its move's axis, or of ``cost``'s shape (the entries whose
    edge leaves the lattice are then not read).
    """
    slack = TIE_RTOL * cost.flat[-1]
    reached = np.isfinite(cost)
    tight = []
    for edges, axis in zip(_moves(north, west, up), _AXES, strict=False):
        tail, head = _part(axis, _TAIL), _part(axis, _HEAD)
        if edges.shape[axis] == cost.shape[axis]:
            edges = edges[tail]
        tight.append(reached[tail] & (cost[tail] + edges <= cost[head] + slack))
    return tuple(tight)


def count_to_goal(tight_north: np.ndarray, tight_west: np.ndarray, dtype: type = np.float64,
                  source: np.ndarray | None = None) -> tuple[np.ndarray, object]:
    """The number of tight paths from each node to the goal, ``(R, C)`` of ``dtype``, and the
    largest row sum of those counts (a ``dtype`` value; meaningless for uint64 if it wrapped).

    Each row is a suffix sum minus a suffix sum, so a dtype is exact while every row sum is:
    float64 below 2**53; uint64 always, for counts below 2**64 (the subtraction is modulo 2**64,
    so an overflowing intermediate sum cancels); ``object`` (Python ints) always.

    ``source`` (``(R, C)`` of ``dtype``), if given, is the number of tight paths to the goal that
    leave each node out of the plane (in a stack, by its tight U edge into the layer above), added
    to those through its N edge: :math:`K = [\\text{N}] K_{r+1} + [\\text{W}] K_{c+1} + S`.
    Without it the goal is in the plane, at ``(R-1, C-1)``, and :math:`S` is 1 there, 0 elsewhere.
    """
    rows, cols = tight_west.shape[0], tight_north.shape[1]
    # run_end[r, c]: the last column reachable from c along tight W edges of row r.
    stops = np.concatenate([~tight_west, np.ones((rows, 1), dtype=bool)], axis=1)
    run_end = np.where(stops, np.arange(cols), cols)
    run_end = np.minimum.accumulate(run_end[:, ::-1], axis=1)[:, ::-1]
    past_index = cols - run_end - 1  # suffix[cols - e - 1]: the sum of entering[e + 1:]
    count = np.zeros((rows, cols), dtype=dtype)
    entering = np.zeros(cols, dtype=dtype)  # paths to the goal through the N edge of each node
    if source is None:
        entering[-1] = 1  # the goal itself
    else:
        entering[:] = source[-1]
    suffix = np.zeros(cols + 1, dtype=dtype)  # suffix[k]: sum of the last k entries of entering
    past = np.empty(cols, dtype=dtype)
    largest_row = suffix[0]
    for r in range(rows - 1, -1, -1):
        if r < rows - 1:
            np.multiply(tight_north[r], count[r + 1], out=entering)
            if source is not None:
                entering += source[r]
        np.cumsum(entering[::-1], out=suffix[1:])
        largest_row = max(largest_row, suffix[-1])
        np.take(suffix, past_index[r], out=past)
        np.subtract(suffix[:0:-1], past, out=count[r])  # suffix[cols - c] - suffix[cols - e - 1]
    return count, largest_row


def count_on_band(cost: np.ndarray, north: Edges, west: Edges, max_nodes: int,
                  up: np.ndarray | None = None) -> tuple[int, dict[int, int]] | None:
    """The exact number of tight start-to-goal paths and the tight moves of the nodes they cross,
    visiting only those nodes; ``None`` once they number more than ``max_nodes``.

    ``cost`` is :func:`monotone_costs` of ``north`` and ``west``, with a finite goal; or, with
    ``up``, the ``(L, R, C)`` costs of a stack (edge arrays as :func:`tight_edges` takes them).
    The walk goes backwards from the goal one anti-diagonal (:math:`r + c = d`, on a stack the
    plane :math:`l + r + c = d`) at a time, keeping the nodes of the band, those with
    :math:`K > 0`, with their counts as Python ints: exact at any size.
    Tightness is the test of :func:`tight_edges`, in the same float64 operations (its reached
    test holds by itself: only a finite :math:`F_u` can be tight into a finite one). On random
    weights the band is a thin ribbon along the optimum (some 2,400 of 10**6 nodes at 1000 x 1000
    for 10**15 ties), so this beats any sweep of the whole lattice; a band too wide for a Python
    loop (uniform weights: every node) is left to :func:`count_on_lattice`.

    Returns ``(K at the start, moves)``: ``moves[i]``, ``i`` the node's flat index
    (:math:`r C + c`, on a stack :math:`(l R + r) C + c`), has bit ``1`` when the ``N`` edge
    of the node is tight and enters the band, bit ``2`` for the ``W`` edge, bit ``4`` for the
    ``U`` edge; the goal and the nodes off the band have no entry.
    """
    shape = cost.shape
    # memoryview items are Python floats, the same IEEE doubles: the walk below is plain Python.
    f = memoryview(np.ascontiguousarray(cost).reshape(-1))
    steps = []  # per move: block, stride, cut, flag, edge costs (see below)
    for k, (edges, axis) in enumerate(zip(_moves(north, west, up), _AXES, strict=False)):
        stride = math.prod(shape[axis:][1:])
        # A block is one step along the axis of everything after it: node i is on the first
        # plane of the axis when i % block < stride. An edge array one shorter along its axis
        # holds node i at i - (i // block) * cut.
        cut = 0 if edges.shape[axis] == shape[axis] else stride
        steps.append((stride * shape[axis], stride, cut, 1 << k, _edge_cost(edges)))
    goal = cost.size - 1
    slack = TIE_RTOL * f[goal]
    moves: dict[int, int] = {}
    level = {goal: 1}  # node -> K on the current anti-diagonal
    visited = 1
    for _ in range(sum(shape) - len(shape)):
        below: dict[int, int] = {}
        for v, paths in level.items():
            limit = f[v] + slack
            for block, stride, cut, flag, edges in steps:
                if v % block >= stride:  # v is not on the lattice's first plane of this axis
                    u = v - stride
                    if f[u] + edges(u - u // block * cut) <= limit:
                        # Each move out of u ends on this anti-diagonal: u is in moves iff in below.
                        if u in below:
                            below[u] += paths
                            moves[u] |= flag
                        else:
                            below[u] = paths
                            moves[u] = flag
        visited += len(below)
        if visited > max_nodes:
            return None
        level = below
    return level.get(0, 0), moves


def _edge_cost(edges: Edges) -> Callable[[int], float]:
    """The cost of an edge by its flat index into ``edges``, a Python float (the same double)."""
    if isinstance(edges, ScalarCosts):
        return edges.cost_at
    return memoryview(np.ascontiguousarray(edges).reshape(-1)).__getitem__


def exact_count(count_paths: Callable[[type], tuple[np.ndarray, object]]) -> np.ndarray:
    """The counts ``count_paths(dtype)`` finds (with the largest row sum, as
    :func:`count_to_goal` returns them), exact: in float64 while every row sum is below 2**52,
    else again in uint64, or in Python ints when the count at the start may pass 2**64.

    The float count that is inexact is still off by a tiny fraction (the rounding of at most one
    addition per node), far inside the factor 4 between 2**62 and 2**64: enough to choose. A float
    count that overflows (inf, NaN) chooses Python ints.
    """
    with np.errstate(over="ignore", invalid="ignore"):  # overflow only sends us to a wider type
        count, largest_row = count_paths(np.float64)
    if not largest_row < _EXACT_FLOAT:
        exact = np.uint64 if count.flat[0] < _EXACT_UINT64 else object
        count, _ = count_paths(exact)
    return count


def band_flags(tight: Sequence[np.ndarray], count: np.ndarray) -> memoryview:
    """Uint8 flags, one per node in flat order, of the tight moves (``tight`` in move order, as
    :func:`tight_edges` returns them) that enter a node with a positive ``count``: the moves of
    :func:`count_on_band`, ``0`` off the band."""
    on_band = count > 0
    flags = np.zeros(count.shape, dtype=np.uint8)
    for k, (edges, axis) in enumerate(zip(tight, _AXES, strict=False)):
        tail = _part(axis, _TAIL)
        np.bitwise_or(flags[tail], 1 << k, out=flags[tail],
                      where=edges & on_band[_part(axis, _HEAD)])
    return memoryview(flags.reshape(-1))


def count_on_lattice(cost: np.ndarray, north: np.ndarray,
                     west: np.ndarray) -> tuple[int, memoryview]:
    """What :func:`count_on_band` returns, from sweeps of the whole lattice: :func:`count_to_goal`
    made exact by :func:`exact_count`. ``moves`` is a memoryview of uint8 flags, one per node
    (``0`` off the band)."""
    tight = tight_edges(cost, north, west)
    count = exact_count(lambda dtype: count_to_goal(*tight, dtype))
    return int(count[0, 0]), band_flags(tight, count)


def lexicographic_paths(moves: Mapping[int, int] | Sequence[int], cols: int, goal: int,
                        limit: int) -> list[list[int]]:
    """The first ``limit`` paths from node ``0`` to ``goal`` along ``moves`` (flags as
    :func:`count_on_band` returns them, the start on the band), in lexicographic order.

    A depth-first walk that prefers ``N``: the first path takes ``N`` wherever it can; each next
    one leaves the previous at its deepest node where it went ``N`` and could have gone ``W``, goes
    ``W`` there and then again ``N`` wherever it can. Every move stays on the band, so nothing is
    walked in vain: O(limit * path length), in practice a few moves past the first path.
    """
    found: list[list[int]] = []
    codes: list[int] = []
    forks: list[tuple[int, int]] = []  # (depth, node) where the walk went N and W was open too
    node = 0
    while True:
        while node != goal:
            open_moves = moves[node]
            if open_moves & _MOVE_N:
                if open_moves & _MOVE_W:
                    forks.append((len(codes), node))
                codes.append(_CODE_N)
                node += cols
            else:
                codes.append(_CODE_W)
                node += 1
        found.append(codes.copy())
        if len(found) == limit or not forks:
            return found
        depth, node = forks.pop()
        del codes[depth:]
        codes.append(_CODE_W)
        node += 1


def optimum(north: Edges, west: Edges, tie_cap: int) -> Optimum:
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
    counted = count_on_band(cost, north, west, band_budget(rows, cols))
    if counted is None:  # the sweeps of the whole lattice read whole arrays
        counted = count_on_lattice(cost, *(_whole(edges) for edges in (north, west)))
    count, moves = counted
    first = lexicographic_paths(moves, cols, rows * cols - 1, tie_cap) if count else []
    return Optimum(best, first, count, None, edges)


def _whole(edges: Edges) -> np.ndarray:
    return edges.whole() if isinstance(edges, ScalarCosts) else edges


def band_budget(*sizes: int) -> int:
    """How many band nodes :func:`optimum` lets :func:`count_on_band` visit on a window of
    ``sizes`` (``rows, cols``; ``layers, rows, cols`` for a stack) before it sweeps the whole
    lattice instead.

    A band node costs about 0.5 us of Python; the sweeps about 16 ns a node plus 10 us a row
    (measured from 100 x 100 to 1000 x 1000). The budget, four path lengths plus one node in 64,
    costs under half the sweeps, so a band that turns out too wide costs at most 1.5 times them;
    windows up to 8 x 8, and thin ones, always take the band.
    """
    return 4 * sum(sizes) + math.prod(sizes) // 64
