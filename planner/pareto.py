"""The exact Pareto front: every non-dominated path from start to goal, by label-setting.

A path's cost vector :math:`c \\in \\mathbb{R}^K` (one total per objective) *dominates* another,
:math:`c'`, when :math:`c_k \\le c'_k` for every ``k`` and :math:`c \\ne c'`. The front is the
set of paths no other path dominates, with their cost vectors. Several paths can share a cost
vector; the front keeps **one representative per cost vector**: the lexicographically first by moves
(the listing order of :mod:`planner.paths`). For the 4- and 8-neighbourhoods and every move set
of the voxel lattice that holds when no edge costs zero in every objective; with such edges the
representative is still a simple path with that vector, the first one the search settles. Cost
vectors compare exactly in float64.

``"NW"`` moves (:func:`front` dispatches on the move set). The window is a DAG whose
anti-diagonals ``r + c = d`` are topological layers. The labels (cost vector, parent label, last
move) of diagonal ``d + 1`` are the labels of diagonal ``d`` extended by one ``N`` or ``W`` move,
then filtered per node to the non-dominated ones, a whole diagonal at a time. Keeping each
diagonal's labels in the lexicographic order of their paths (children in parent order, ``N``
before ``W``) makes "first among equal vectors" the lexicographic representative. For one or two
objectives the filter is a sort and a running minimum (a label survives when its second cost is
below every earlier label of its node, sorted by first cost); for three or more it compares the
labels of each node pairwise.

Every other move set (``"4"`` / ``"8"``, and any on the voxel lattice, where the plane's ``"NW"``
sweep does not apply): Martins' multi-objective label-setting. Labels are settled in
lexicographic order of their cost vectors from a heap; a new label is dropped when a label of its
node dominates or equals it, and it drops the unsettled labels it dominates. Every settled label
is Pareto-optimal for its node, so the settled labels of the goal are the front.

Both searches stop with a :class:`~planner.errors.PlannerError` naming ``max_labels`` when they
hold more labels than allowed (the front of a large grid with many objectives can be huge).
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np

from planner.errors import PlannerError
from planner.grid import Grid
from planner.paths import Lattice, flat_index, monotone_children, trace_back

DEFAULT_MAX_LABELS = 5_000_000


@dataclass(frozen=True)
class Front:
    """The front as direction codes, sorted by cost vector, with the labels created on the way."""

    codes: list[list[int]]
    costs: np.ndarray  # float64 (n_front, n_objectives), rows match codes
    labels_created: int


def front(grid: Lattice, start: tuple[int, ...], goal: tuple[int, ...],
          directions: tuple[str, ...], max_labels: int) -> Front:
    """The Pareto front from lattice position ``start`` to ``goal`` (``(row, col)`` on the
    plane, ``(layer, row, col)`` in space) with moves ``directions``; empty when the goal cannot
    be reached. Codes index ``list(grid.deltas)``."""
    if isinstance(grid, Grid) and directions == ("N", "W"):
        return _monotone_front(grid, start, goal, max_labels)
    return _label_setting_front(grid, start, goal, directions, max_labels)


def _too_many(max_labels: int) -> PlannerError:
    return PlannerError(
        "max_labels", f"the Pareto search holds more than {max_labels} labels; the front is too "
        "large for this grid and number of objectives; raise max_labels or plan a smaller window"
    )


def _sorted_front(codes: list[list[int]], costs: np.ndarray, created: int) -> Front:
    order = np.lexsort(costs.T[::-1]) if len(costs) else np.arange(0)
    return Front([codes[i] for i in order.tolist()], costs[order], created)


# ------------------------------------------------------------------ "NW": diagonal sweeps

def non_dominated(node: np.ndarray, side: np.ndarray, cost: np.ndarray) -> np.ndarray:
    """Bool ``(m,)``: which candidate labels survive, per node; candidates in listing order.

    ``node`` int ``(m,)`` groups the candidates, ``side`` int ``(m,)`` is their last move (0 = N,
    1 = W), ``cost`` float64 ``(m, K)``. A candidate survives when no candidate of its node
    dominates it and no earlier candidate of its node has the same vector. Candidates of one node
    and side extend the labels of one predecessor by the same edge, so they are already distinct
    and mutually non-dominated: for three or more objectives only the two sides are compared.
    """
    m, n_objectives = cost.shape
    if m == 0:
        return np.zeros(0, dtype=bool)
    if n_objectives <= 2:
        first = cost[:, 0]
        second = cost[:, 1] if n_objectives == 2 else np.zeros(m)
        order = np.lexsort((np.arange(m), second, first, node))
        # Exact segmented running minimum of `second`: integer keys, earlier nodes larger.
        rank = np.unique(second, return_inverse=True)[1].astype(np.int64)
        node_rank = np.unique(node, return_inverse=True)[1].astype(np.int64)
        key = (node_rank.max() - node_rank[order]) * (rank.max() + 1) + rank[order]
        before = np.minimum.accumulate(key)
        survives_sorted = np.ones(m, dtype=bool)
        survives_sorted[1:] = before[:-1] > key[1:]
        survives = np.empty(m, dtype=bool)
        survives[order] = survives_sorted
        return survives
    survives = np.ones(m, dtype=bool)
    order = np.argsort(node, kind="stable")
    bounds = np.flatnonzero(np.diff(node[order])) + 1
    for members in np.split(order, bounds):
        north, west = members[side[members] == 0], members[side[members] == 1]
        if len(north) == 0 or len(west) == 0:
            continue
        a, b = cost[north], cost[west]
        a_covers_b = np.all(a[:, None, :] <= b[None, :, :], axis=2)  # [i, j]: a_i <= b_j
        b_covers_a = np.all(b[:, None, :] <= a[None, :, :], axis=2)  # [j, i]: b_j <= a_i
        equal = a_covers_b & b_covers_a.T
        a_first = north[:, None] < west[None, :]  # listing order among equal vectors
        survives[west] = ~np.any(a_covers_b & (~equal | a_first), axis=0)
        survives[north] = ~np.any(b_covers_a & (~equal.T | ~a_first.T), axis=0)
    return survives


def _monotone_front(grid: Grid, start_rc: tuple[int, int], goal_rc: tuple[int, int],
                    max_labels: int) -> Front:
    (r0, c0), (r1, c1) = start_rc, goal_rc
    rows, cols = r1 - r0 + 1, c1 - c0 + 1
    north = grid.travel_costs("N", slice(r0, r1 + 1), slice(c0, c1 + 1))  # (K, rows, cols)
    west = grid.travel_costs("W", slice(r0, r1 + 1), slice(c0, c1 + 1))
    n_objectives = north.shape[0]
    north_ok = np.all(np.isfinite(north), axis=0)
    north_ok[-1] = False  # the window's top row has no N move inside the window
    west_ok = np.all(np.isfinite(west), axis=0)
    west_ok[:, -1] = False

    r = np.zeros(1, dtype=np.int64)
    c = np.zeros(1, dtype=np.int64)
    cost = np.zeros((1, n_objectives))
    parents: list[np.ndarray] = []
    moves: list[np.ndarray] = []
    held = created = 1
    for _ in range(rows + cols - 2):
        parent, code = monotone_children(north_ok[r, c], west_ok[r, c])
        pr, pc = r[parent], c[parent]
        step = np.where(code == 0, north[:, pr, pc], west[:, pr, pc]).T
        child_cost = cost[parent] + step
        child_c = pc + code
        keep = non_dominated(child_c, code, child_cost)
        created += len(parent)
        held += int(keep.sum())
        if held > max_labels:
            raise _too_many(max_labels)
        parent, code = parent[keep], code[keep]
        r, c, cost = pr[keep] + (code == 0), child_c[keep], child_cost[keep]
        parents.append(parent)
        moves.append(code)
    # The last diagonal is the goal alone; walk every label back to the start.
    codes = trace_back(parents, moves, np.arange(len(r)))
    return _sorted_front(codes.tolist(), cost, created)


# ------------------------------------------------------------------ Martins

def _label_setting_front(grid: Lattice, start: tuple[int, ...], goal: tuple[int, ...],
                         directions: tuple[str, ...], max_labels: int) -> Front:
    n_objectives = len(grid.objectives)
    n_nodes = math.prod(grid.shape)
    # travel[j, k, u]: objective k of the edge leaving node u by directions[j] (inf: closed),
    # so that one label's moves are read at once.
    travel = np.stack([grid.travel_costs(d).reshape(n_objectives, n_nodes) for d in directions])
    listing = list(grid.deltas)
    # (slot, code, node index step): flat_index is linear, so a delta's index is its step.
    moves_here = [(j, listing.index(d), flat_index(grid.shape, grid.deltas[d]))
                  for j, d in enumerate(directions)]
    start_u, goal_u = flat_index(grid.shape, start), flat_index(grid.shape, goal)
    # Label arrays, indexed by label id.
    vector: list[tuple[float, ...]] = [(0.0,) * n_objectives]
    node_of: list[int] = [start_u]
    parent: list[int] = [-1]
    move: list[int] = [-1]
    settled: list[bool] = [False]
    alive: list[bool] = [True]
    at_node: dict[int, list[int]] = {start_u: [0]}
    heap: list[tuple[tuple[float, ...], int]] = [(vector[0], 0)]

    def moves_of(label: int) -> list[int]:
        out = []
        while parent[label] >= 0:
            out.append(move[label])
            label = parent[label]
        return out[::-1]

    while heap:
        _, label = heapq.heappop(heap)
        if not alive[label]:
            continue
        settled[label] = True
        here = node_of[label]
        if here == goal_u:
            continue  # leaving the goal and coming back can only cost more
        weights = travel[:, :, here]  # (j, K)
        open_moves = np.isfinite(weights).all(axis=1).tolist()
        reached = (weights + vector[label]).tolist()  # the vector after each move
        for j, code, step in moves_here:
            if not open_moves[j]:
                continue
            there = here + step
            new = tuple(reached[j])
            labels_there = at_node.setdefault(there, [])
            beaten = False
            for other in labels_there:
                old = vector[other]
                if all(o <= n for o, n in zip(old, new, strict=True)):
                    if old == new and not settled[other]:
                        candidate = [*moves_of(label), code]
                        if candidate < moves_of(other):
                            parent[other], move[other] = label, code
                    beaten = True
                    break
            if beaten:
                continue
            for other in labels_there:
                # A settled label is never dominated by a later one: settling is in
                # lexicographic order, and a dominating vector is lexicographically smaller.
                if not settled[other] and all(
                        n <= o for n, o in zip(new, vector[other], strict=True)):
                    alive[other] = False
            labels_there[:] = [other for other in labels_there if alive[other]]
            if len(vector) >= max_labels:
                raise _too_many(max_labels)
            vector.append(new)
            node_of.append(there)
            parent.append(label)
            move.append(code)
            settled.append(False)
            alive.append(True)
            labels_there.append(len(vector) - 1)
            heapq.heappush(heap, (new, len(vector) - 1))
    at_goal = at_node.get(goal_u, [])
    costs = np.array([vector[label] for label in at_goal]).reshape(len(at_goal), n_objectives)
    return _sorted_front([moves_of(label) for label in at_goal], costs, len(vector))
