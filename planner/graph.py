"""Dijkstra over any move set with :mod:`scipy.sparse.csgraph`, on any lattice: the plane
(``"NW"``, ``"4"``, ``"8"``) or the voxel lattice (``"NWU"``, ``"NWUD"``, ``"6"``, ``"26"``).

The lattice (:class:`planner.paths.Lattice`) is laid out *densely by direction*: for the 0-based
row-major node index ``u`` (``r * cols + c`` on the plane, ``(l * rows + r) * cols + c`` in space)
and the ``j``-th direction of the move set, ``cost[u, j]`` is the scalarised edge weight (``inf``
if the edge cannot be travelled) and ``target[u, j]`` the node it leads to. Those two arrays,
flattened, *are* a CSR matrix with one slot per ``(node, direction)``: no selection, no sort. It is
built from ``(data, indices, indptr)`` because csgraph treats every *stored* entry of a sparse
matrix as an edge, explicit zeros included, so zero-cost edges survive (a conversion through
scipy.sparse arithmetic or ``eliminate_zeros`` would drop them; none happens here), and an ``inf``
entry is an edge Dijkstra can never relax, i.e. no edge.

Ties. With ``F`` the Dijkstra costs from the start and ``slack = TIE_RTOL * F(goal)``, an edge
``u -> v`` is tight when

.. math:: F_u \\le F_v \\quad\\text{and}\\quad F_u + c_{uv} \\le F_v + \\mathrm{slack},

which in exact arithmetic means it lies on a cheapest path to ``v``; the optimal paths to the goal
are the tight paths that reach it (every prefix of an optimal path is optimal), so one Dijkstra
run and a backward reachability search replace the backward Dijkstra of
:math:`F_u + c_{uv} + B_v \\le \\mathrm{OPT}(1 + \\mathrm{tol})`.

Zero-cost edges can make the tight edges cyclic (``u -> v -> u`` at no cost), and then "every
optimal path" is an infinite set of walks. The tie set is therefore defined on the DAG of tight
edges that strictly increase the pair :math:`(F_v, H_v)` in lexicographic order, where ``H`` is
the fewest moves among the cheapest ways to reach a node (breadth-first over tight edges). With
positive weights that keeps every optimal path, as every tight edge increases ``F``; with
zero-cost edges it keeps the optimal paths whose zero-cost moves each go one move further from
the start, which excludes every zero-cost loop and always keeps a path with the fewest moves.
"""

from __future__ import annotations

import itertools
import math
import operator

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph

from planner.moves import shifted_nd
from planner.paths import TIE_RTOL, Lattice, Optimum, first_paths, strides

_EXACT_FLOAT_INTEGERS = 2.0**53  # counts below this are exact in float64


def _layout(grid: Lattice, weights: np.ndarray,
            directions: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Dense by-direction layout: cost float64 ``(n, j)`` (``inf``: no edge) and target int32
    ``(n, j)``. The target of an ``inf`` slot is any valid index (it is never followed)."""
    n = math.prod(grid.shape)
    cost = np.empty((n, len(directions)))
    for j, direction in enumerate(directions):
        cost[:, j] = grid.scalar_costs(direction, weights).reshape(n)
    return cost, _neighbours(grid, directions, +1)


def _neighbours(grid: Lattice, directions: tuple[str, ...], sign: int) -> np.ndarray:
    """Int32 ``(n, j)``: node index ``u + sign * (delta . strides)`` for each direction
    (``drow * cols + dcol`` on the plane), clipped into ``[0, n)``; where the move leaves the
    lattice the slot's weight is ``inf``."""
    n = math.prod(grid.shape)
    along = strides(grid.shape)
    steps = np.array([sign * sum(map(operator.mul, grid.deltas[name], along))
                      for name in directions], dtype=np.int32)
    neighbours = np.arange(n, dtype=np.int32)[:, None] + steps
    return np.clip(neighbours, 0, n - 1, out=neighbours)


def _slots(weight: np.ndarray, target: np.ndarray) -> sp.csr_array:
    """CSR with one stored entry per ``(node, direction)`` slot, ``weight[u, j]`` to
    ``target[u, j]``. Every stored entry is an edge to csgraph, explicit zeros included (zero-cost
    edges survive); an ``inf`` weight is an edge that can never be relaxed, i.e. no edge. A fixed
    number of slots per row needs no selection and no sort to be a valid CSR."""
    n, width = weight.shape
    indptr = np.arange(0, n * width + 1, width, dtype=np.int32)
    return sp.csr_array((weight.reshape(-1), target.reshape(-1), indptr), shape=(n, n))


def _ancestors(grid: Lattice, tight: np.ndarray, goal: int,
               directions: tuple[str, ...]) -> np.ndarray:
    """Bool ``(n,)``: the nodes from which ``goal`` can be reached along ``tight`` edges.

    The edges are turned around by shifting each direction's ``shape`` mask one step back, and
    a Dijkstra from the goal over zero weights (``inf`` for non-tight slots) finds the nodes at
    distance 0: csgraph has no reverse search, and a transposed CSR would need a sort.
    """
    n = math.prod(grid.shape)
    ahead = tight.reshape(*grid.shape, len(directions))
    back = np.empty((n, len(directions)), dtype=bool)
    for j, direction in enumerate(directions):
        delta = grid.deltas[direction]
        # back[x, j]: the tight edge into node x from x - delta, if any.
        back[:, j] = shifted_nd(ahead[..., j], tuple(-d for d in delta), fill=False).reshape(n)
    reverse = _slots(np.where(back, 0.0, np.inf), _neighbours(grid, directions, -1))
    return np.isfinite(csgraph.dijkstra(reverse, directed=True, indices=goal, limit=0.0))


def optimum(grid: Lattice, weights: np.ndarray, start: int, goal: int,
            directions: tuple[str, ...], tie_cap: int) -> Optimum:
    """Dijkstra from 0-based node index ``start``; the optimum at ``goal``, its ties and their
    exact count.

    Codes index ``list(grid.deltas)`` (:data:`~planner.moves.DIRECTION_ORDER` on the plane);
    ``edges_relaxed`` is the number of edges leaving a reached node, each of which Dijkstra
    relaxes once.
    """
    cost, target = _layout(grid, weights, directions)
    reach = csgraph.dijkstra(_slots(cost, target), directed=True, indices=start)
    relaxed = int(np.count_nonzero(np.isfinite(cost), axis=1) @ np.isfinite(reach))
    best = float(reach[goal])
    if not np.isfinite(best):
        return Optimum(best, [], 0, None, relaxed)

    # gain[u, j] = F(head) - F(u), by shifting F on the lattice (a move is a shift); NaN off
    # the lattice, NaN or -inf from an unreached node: all compare False below.
    gain = np.empty_like(cost)
    on_grid = reach.reshape(grid.shape)
    with np.errstate(invalid="ignore"):
        for j, direction in enumerate(directions):
            ahead = shifted_nd(on_grid, grid.deltas[direction], fill=np.nan).reshape(-1)
            np.subtract(ahead, reach, out=gain[:, j])
    tight = (gain >= 0) & (cost <= gain + TIE_RTOL * best)
    level = np.zeros(len(reach))
    level_ties = tight & (gain == 0)
    if level_ties.any():
        hops = np.where(tight, 1.0, np.inf)
        level = csgraph.dijkstra(_slots(hops, target), directed=True, indices=start)
        tight &= ~(level_ties & (level[:, None] >= level[target]))
    on_path = _ancestors(grid, tight, goal, directions)
    tight &= on_path[target]

    ancestors = np.flatnonzero(on_path)
    count = _count_paths(reach, level, ancestors, tight, target, goal, np.float64)
    if not count[start] < _EXACT_FLOAT_INTEGERS:
        count = _count_paths(reach, level, ancestors, tight, target, goal, object)

    listing = list(grid.deltas)
    codes = [listing.index(d) for d in directions]

    def successors(u: int) -> list[tuple[int, int]]:
        return [(code, v) for code, v, ok
                in zip(codes, target[u].tolist(), tight[u].tolist(), strict=True) if ok]

    first = first_paths(start, goal, successors, tie_cap)
    return Optimum(best, first, int(count[start]), None, relaxed)


def _count_paths(reach: np.ndarray, level: np.ndarray, nodes: np.ndarray, tight: np.ndarray,
                 target: np.ndarray, goal: int, dtype: type) -> np.ndarray:
    """The number of tight paths from each of ``nodes`` to ``goal`` (``(n,)`` of ``dtype``).

    ``nodes`` are the ancestors of the goal; sorted by ``(reach, level)`` they are in topological
    order, and nodes with equal keys share no edge, so each run of equal keys is summed at once,
    last run first.
    """
    order = nodes[np.lexsort((level[nodes], reach[nodes]))]
    keys = np.stack([reach[order], level[order]], axis=1)
    starts = np.flatnonzero(np.any(keys[1:] != keys[:-1], axis=1)) + 1
    bounds = [0, *starts.tolist(), len(order)]
    runs = list(itertools.pairwise(bounds))
    count = np.zeros(len(reach), dtype=dtype)
    count[goal] = 1
    for lo, hi in reversed(runs[:-1]):  # the last run is the goal alone
        group = order[lo:hi]
        count[group] = np.where(tight[group], count[target[group]], 0).sum(axis=1)
    return count
