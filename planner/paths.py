"""Optimal paths: the :class:`Path` record, the tie tolerance, and listing tied paths in order.

Every solver describes a path as its start node plus a sequence of *direction codes*, indices
into :data:`planner.moves.DIRECTION_ORDER` (``N=0, W=1, S=2, E=3, NW=4, NE=5, SW=6, SE=7``).
Paths are listed in lexicographic order of those codes, so ``"NNW" < "NWN" < "WNN"`` and, for
the 4- and 8-neighbourhoods, a path goes before every other path that agrees with it up to a move
where it moves earlier in that order. :func:`make_path` turns codes into a :class:`Path` with its
nodes, its move string and its totals, computed the same way whichever solver found it.
:func:`monotone_children` and :func:`trace_back` build and read the monotone prefix trees that
the permutation method and the monotone Pareto sweep both grow level by level.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from planner.grid import Grid
from planner.moves import DIRECTION_ORDER, DIRECTIONS

#: Relative tolerance under which two path totals count as equal (a tie). Totals are float64
#: sums: a weighted sum such as 0.1 * distance + 0.2 * time, or the same edges added in another
#: order by another solver, differs from the exact value by a few ulps, i.e. about 1e-16 times
#: the number of edges. 1e-9 absorbs that rounding on paths of a million edges while staying far
#: below any difference a user means (integer weights differ by at least 1 in ~1e6).
TIE_RTOL = 1e-9

_DELTAS = np.array([DIRECTIONS[name] for name in DIRECTION_ORDER], dtype=np.int64)
_DELTA_PAIRS = tuple(DIRECTIONS[name] for name in DIRECTION_ORDER)
#: Paths of at most this many moves are walked in plain Python (:func:`_make_short_path`), longer
#: ones with numpy. Walked with numpy, a small grid's tied paths (the paper's 4 x 4) would take
#: nearly half its solving time, the fixed cost of a dozen numpy calls each; walked in Python, a
#: long path would cost more than those calls. Both give the same Path (see test_paths.py).
SHORT_PATH = 40
_TOKENS = tuple(name if len(name) == 1 else f"[{name}]" for name in DIRECTION_ORDER)
#: Spells codes written as the characters chr(code): str.translate maps each to its token.
_TOKEN_TABLE = str.maketrans({chr(code): token for code, token in enumerate(_TOKENS)})


@dataclass(frozen=True)
class Path:
    """One path from start to goal.

    ``nodes`` are the paper's 1-based ids, start first. ``moves`` spells the moves, a diagonal in
    brackets (``"N[NW]W"``). ``costs`` holds the total of each objective in ``grid.objectives``
    order, each an exactly rounded sum (:func:`math.fsum`) of the edge weights. ``scalar`` is the
    value of the objective that was optimised, :math:`\\sum_k w_k \\cdot \\mathrm{costs}_k`.
    """

    nodes: tuple[int, ...]
    moves: str
    costs: dict[str, float]
    scalar: float


@dataclass(frozen=True)
class Optimum:
    """What a scalar solver hands back: the optimum and the tied paths as direction codes."""

    value: float                   # the optimal total (inf: the goal is unreachable)
    first: list[list[int]]         # codes of the first tie_cap optimal paths, in listing order
    count: int                     # the exact number of optimal paths
    paths_examined: int | None     # the permutation method: complete paths costed
    edges_relaxed: int             # work measure, see each solver


def make_path(grid: Grid, start_rc: tuple[int, int], codes: Sequence[int],
              weights: np.ndarray) -> Path:
    """The :class:`Path` that leaves ``start_rc`` with the moves ``codes``.

    ``weights`` (float64 ``(n_objectives,)``) defines ``scalar``. Totals are summed from the
    grid's own weights, exactly rounded (:func:`math.fsum`), so they do not depend on the solver.
    Node ids come from one cumulative sum of id steps: a move ``(dr, dc)`` adds
    :math:`dr \\cdot \\mathrm{cols} + dc` to the id. Paths of at most :data:`SHORT_PATH` moves
    take :func:`_make_short_path`, the same values from a plain Python walk.
    """
    if len(codes) <= SHORT_PATH:
        return _make_short_path(grid, start_rc, codes, weights)
    code_array = np.fromiter(codes, dtype=np.uint8, count=len(codes))
    steps = np.empty(len(code_array) + 1, dtype=np.int64)
    steps[0] = start_rc[0] * grid.cols + start_rc[1] + 1
    np.take(_DELTAS.dot((grid.cols, 1)), code_array, out=steps[1:])
    ids = np.cumsum(steps)
    sources = ids[:-1] - 1  # flat (row, col) index of the node each move leaves
    n_objectives = len(grid.objectives)
    values = np.empty((n_objectives, len(code_array)))
    used = np.flatnonzero(np.bincount(code_array, minlength=len(DIRECTION_ORDER))).tolist()
    for code in used:
        costs = grid.edge_costs[DIRECTION_ORDER[code]].reshape(n_objectives, -1)
        if code == used[0]:  # every move takes the first direction's weight, then the moves
            costs.take(sources, axis=1, out=values)  # of each other direction take theirs
        else:
            step = np.flatnonzero(code_array == code)
            values[:, step] = costs.take(sources[step], axis=1)
    totals = [math.fsum(row) for row in values.tolist()]
    return Path(
        nodes=tuple(ids.tolist()),
        moves=code_array.tobytes().decode("ascii").translate(_TOKEN_TABLE),
        costs=dict(zip(grid.objectives, totals, strict=True)),
        scalar=math.fsum(w * total for w, total in zip(weights.tolist(), totals, strict=True)),
    )


def _make_short_path(grid: Grid, start_rc: tuple[int, int], codes: Sequence[int],
                     weights: np.ndarray) -> Path:
    """:func:`make_path` of a short path (see :data:`SHORT_PATH`), walked move by move in
    Python over the grid's weights as Python floats; the same nodes, moves and totals."""
    if isinstance(codes, np.ndarray):
        codes = codes.tolist()
    cols, plane = grid.cols, grid.rows * grid.cols
    flat = grid._flat_costs
    node = start_rc[0] * cols + start_rc[1]  # 0-based: the id less one
    ids = [node + 1]
    per_objective: list[list[float]] = [[] for _ in grid.objectives]
    for code in codes:
        costs = flat[code]
        for k, values in enumerate(per_objective):
            values.append(costs[k * plane + node])
        drow, dcol = _DELTA_PAIRS[code]
        node += drow * cols + dcol
        ids.append(node + 1)
    totals = [math.fsum(values) for values in per_objective]
    return Path(
        nodes=tuple(ids),
        moves=bytes(codes).decode("ascii").translate(_TOKEN_TABLE),
        costs=dict(zip(grid.objectives, totals, strict=True)),
        scalar=math.fsum(w * total for w, total in zip(weights.tolist(), totals, strict=True)),
    )


def first_paths(start: Hashable, goal: Hashable,
                successors: Callable[[Hashable], Iterable[tuple[int, Hashable]]],
                limit: int) -> list[list[int]]:
    """The first ``limit`` start-to-goal paths of a DAG, in lexicographic order of their codes.

    ``successors(node)`` yields ``(code, next_node)`` in increasing code order, and only nodes
    from which the goal can be reached: then the depth-first walk never backtracks in vain and
    costs O(limit * path length).
    """
    found: list[list[int]] = []
    codes: list[int] = []
    stack = [iter(successors(start))]
    while stack:
        step = next(stack[-1], None)
        if step is None:
            stack.pop()
            if stack:
                codes.pop()
            continue
        code, node = step
        if node == goal:
            found.append([*codes, code])
            if len(found) == limit:
                break
            continue
        codes.append(code)
        stack.append(iter(successors(node)))
    return found


def monotone_children(can_north: np.ndarray,
                      can_west: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One level of a monotone prefix tree: ``(parent, code)`` int64 arrays of the children.

    ``can_north`` / ``can_west`` (bool ``(P,)``) say which of the ``P`` nodes of a level have an
    ``N`` / ``W`` child. The children come node by node, the ``N`` child (code 0) before the ``W``
    child (code 1), so a level listed in lexicographic order begets one in lexicographic order.
    """
    width = can_north.astype(np.int64) + can_west
    first_child = np.cumsum(width) - width
    size = int(first_child[-1] + width[-1]) if len(width) else 0
    parent = np.empty(size, dtype=np.int64)
    code = np.empty(size, dtype=np.int64)
    north_at = first_child[can_north]
    west_at = first_child[can_west] + can_north[can_west]
    parent[north_at] = np.flatnonzero(can_north)
    parent[west_at] = np.flatnonzero(can_west)
    code[north_at] = 0
    code[west_at] = 1
    return parent, code


def trace_back(parents: Sequence[np.ndarray], codes: Sequence[np.ndarray],
               leaves: np.ndarray) -> np.ndarray:
    """Int64 ``(len(leaves), depth)``: the codes from the root to each leaf of a prefix tree
    stored level by level as ``parents[level]`` and ``codes[level]`` (index into the level above,
    and the move into each node)."""
    out = np.empty((len(leaves), len(codes)), dtype=np.int64)
    index = np.asarray(leaves, dtype=np.int64)
    for level in range(len(codes) - 1, -1, -1):
        out[:, level] = codes[level][index]
        index = parents[level][index]
    return out
