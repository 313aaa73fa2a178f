"""Optimal paths: the :class:`Path` record, the tie tolerance, and listing tied paths in order.

Every solver describes a path as its start node plus a sequence of *direction codes*: the code of
a move is its index in ``list(lattice.deltas)``, the lattice's listing order. On the plane that is
:data:`planner.moves.DIRECTION_ORDER` (``N=0, W=1, S=2, E=3, NW=4, NE=5, SW=6, SE=7``); on the
voxel lattice :data:`planner.space.moves.DIRECTION_ORDER_3D`, whose first eight codes are the
plane's. Paths are listed in lexicographic order of those codes, so ``"NNW" < "NWN" < "WNN"`` and,
for the 4- and 8-neighbourhoods, a path goes before every other path that agrees with it up to a
move where it moves earlier in that order. :func:`make_path` turns codes into a :class:`Path` with
its nodes, its move string and its totals, computed the same way whichever solver found it.
:func:`monotone_children` and :func:`trace_back` build and read the monotone prefix trees that
the permutation method and the monotone Pareto sweep both grow level by level.

A *lattice* is what the solvers read, :class:`planner.Grid` (axes ``(rows, cols)``) and
:class:`planner.space.grid.SpaceGrid` (axes ``(layers, rows, cols)``) alike: ``shape`` (its axes),
the class attribute ``deltas`` (direction name -> step over those axes, in listing order),
``objectives``, ``edge_costs[direction]`` (``(K, *shape)``), ``travel_costs(direction)`` and
``scalar_costs(direction, weights)`` (the whole lattice) and ``_flat_costs`` (per code a flat
memoryview of ``edge_costs``, or ``None``). Nodes are numbered row-major over ``shape``: the
0-based index of the node at ``(i_0, ..., i_{d-1})`` is :math:`\\sum_a i_a s_a` with strides
:math:`s_a = \\prod_{b > a} \\mathrm{shape}_b` (:func:`strides`), its id that plus one.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple, Protocol

import numpy as np

#: Relative tolerance under which two path totals count as equal (a tie). Totals are float64
#: sums: a weighted sum such as 0.1 * distance + 0.2 * time, or the same edges added in another
#: order by another solver, differs from the exact value by a few ulps, i.e. about 1e-16 times
#: the number of edges. 1e-9 absorbs that rounding on paths of a million edges while staying far
#: below any difference a user means (integer weights differ by at least 1 in ~1e6).
TIE_RTOL = 1e-9

#: Paths of at most this many moves are walked in plain Python (:func:`_make_short_path`), longer
#: ones with numpy. Walked with numpy, a small grid's tied paths (the paper's 4 x 4) would take
#: nearly half its solving time, the fixed cost of a dozen numpy calls each; walked in Python, a
#: long path would cost more than those calls. Both give the same Path (see test_paths.py).
SHORT_PATH = 40

#: Sums of whole float64 numbers below this are exact (see :func:`_exact_totals`).
_EXACT_WHOLE = 2.0**53


class Lattice(Protocol):
    """What the solvers read of a lattice (module docstring): planner.Grid or SpaceGrid."""

    deltas: Mapping[str, tuple[int, ...]]
    objectives: tuple[str, ...]
    edge_costs: Mapping[str, np.ndarray]
    blocked: np.ndarray  # bool shape; with node_id, read by the entry points' checks

    @property
    def shape(self) -> tuple[int, ...]: ...

    @property
    def _flat_costs(self) -> tuple[memoryview | None, ...]: ...

    def travel_costs(self, direction: str) -> np.ndarray: ...

    def scalar_costs(self, direction: str, weights: np.ndarray) -> np.ndarray: ...

    def node_id(self, *index: int) -> int: ...


def strides(shape: Sequence[int]) -> tuple[int, ...]:
    """Row-major node strides of a lattice of axes ``shape``: ``(cols, 1)`` on the plane,
    ``(rows * cols, cols, 1)`` in space."""
    out = [1]
    for size in reversed(shape[1:]):
        out.append(out[-1] * size)
    return tuple(reversed(out))


def flat_index(shape: Sequence[int], index: Sequence[int]) -> int:
    """The 0-based node index of lattice position ``index`` (the node's id less one)."""
    return sum(i * s for i, s in zip(index, strides(shape), strict=True))


class _Walk(NamedTuple):
    """What walking codes over one lattice class and shape needs, derived once (see _walk)."""

    strides: tuple[int, ...]      # strides(shape)
    n_nodes: int                  # prod(shape)
    names: tuple[str, ...]        # direction of each code
    id_steps: tuple[int, ...]     # node index change of each code's move
    id_step_array: np.ndarray     # the same, int64
    spelling: dict[int, str]      # str.translate table: chr(code) -> its token in Path.moves


@lru_cache(maxsize=64)
def _walk(lattice_class: type, shape: tuple[int, ...]) -> _Walk:
    """The walk tables of a lattice class (its ``deltas`` are a class attribute) and shape.
    Cached: building them costs about as much as walking a short path."""
    deltas = lattice_class.deltas
    names = tuple(deltas)
    along = strides(shape)
    steps = np.array([deltas[name] for name in names], dtype=np.int64) @ np.array(along)
    tokens = {code: name if len(name) == 1 else f"[{name}]" for code, name in enumerate(names)}
    return _Walk(along, math.prod(shape), names, tuple(steps.tolist()), steps, str.maketrans(
        {chr(code): token for code, token in tokens.items()}))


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


def make_path(grid: Lattice, start: Sequence[int], codes: Sequence[int],
              weights: np.ndarray) -> Path:
    """The :class:`Path` that leaves lattice position ``start`` (``(row, col)`` on the plane,
    ``(layer, row, col)`` in space) with the moves ``codes``.

    ``weights`` (float64 ``(n_objectives,)``) defines ``scalar``. Totals are summed from the
    grid's own weights, exactly rounded (:func:`math.fsum`), so they do not depend on the solver.
    Node ids come from one cumulative sum of id steps: a move ``delta`` adds
    :math:`\\sum_a \\delta_a s_a` to the id (strides ``s``: ``(cols, 1)`` on the plane).
    Paths of at most :data:`SHORT_PATH` moves take :func:`_make_short_path`, the same values
    from a plain Python walk.
    """
    if len(codes) <= SHORT_PATH:
        return _make_short_path(grid, start, codes, weights)
    walk = _walk(type(grid), grid.shape)
    # A list of codes becomes bytes twice as fast through a bytearray as by np.fromiter.
    code_array = (codes.astype(np.uint8) if isinstance(codes, np.ndarray)
                  else np.frombuffer(bytearray(codes), dtype=np.uint8))
    steps = np.empty(len(code_array) + 1, dtype=np.int64)
    steps[0] = sum(map(operator.mul, start, walk.strides)) + 1
    np.take(walk.id_step_array, code_array, out=steps[1:])
    ids = np.cumsum(steps)
    sources = ids[:-1] - 1  # flat index of the node each move leaves
    n_objectives = len(grid.objectives)
    # math.fsum is exactly rounded, so a total does not depend on the order of its terms: the
    # weights are taken direction by direction, each in one block, not put back in path order.
    used = np.flatnonzero(np.bincount(code_array, minlength=len(walk.names))).tolist()
    blocks = [grid.edge_costs[walk.names[code]].reshape(n_objectives, -1).take(
        sources if len(used) == 1 else sources[code_array == code], axis=1) for code in used]
    values = blocks[0] if len(blocks) == 1 else np.concatenate(blocks, axis=1)
    totals = _exact_totals(values)
    return Path(
        nodes=tuple(ids.tolist()),
        moves=code_array.tobytes().decode("ascii").translate(walk.spelling),
        costs=dict(zip(grid.objectives, totals, strict=True)),
        scalar=math.fsum(w * total for w, total in zip(weights.tolist(), totals, strict=True)),
    )


def _exact_totals(values: np.ndarray) -> list[float]:
    """The exactly rounded sum (:func:`math.fsum`'s) of each row of ``values``, float64
    ``(n_objectives, n_moves)`` weights of a path's edges (finite and >= 0).

    Whole numbers (the paper's integer weights) take numpy's sum, seven times faster and then
    exact: every partial sum of non-negative whole numbers is a whole number no greater than the
    total, so while the total stays below 2**53 no addition rounds; and a sum that reaches 2**53
    anywhere stays at or above it, so a computed total below 2**53 was never rounded. The
    ``+ 0.0`` gives fsum's +0.0 for a total of -0.0 weights. Other weights take fsum, over a
    memoryview, whose items are Python floats made one by one as fsum reads them: no list.
    """
    if np.array_equal(values, np.floor(values)):
        sums = values.sum(axis=1)
        if sums.max() < _EXACT_WHOLE:
            return (sums + 0.0).tolist()
    return [math.fsum(memoryview(row)) for row in values]


def _make_short_path(grid: Lattice, start: Sequence[int], codes: Sequence[int],
                     weights: np.ndarray) -> Path:
    """:func:`make_path` of a short path (see :data:`SHORT_PATH`), walked move by move in
    Python over the grid's weights as Python floats; the same nodes, moves and totals."""
    if isinstance(codes, np.ndarray):
        codes = codes.tolist()
    walk = _walk(type(grid), grid.shape)
    id_steps, n = walk.id_steps, walk.n_nodes
    flat = grid._flat_costs
    node = sum(map(operator.mul, start, walk.strides))  # 0-based: the id less one
    ids = [node + 1]
    per_objective: list[list[float]] = [[] for _ in grid.objectives]
    for code in codes:
        costs = flat[code]
        for k, values in enumerate(per_objective):
            values.append(costs[k * n + node])
        node += id_steps[code]
        ids.append(node + 1)
    totals = [math.fsum(values) for values in per_objective]
    return Path(
        nodes=tuple(ids),
        moves=bytes(codes).decode("ascii").translate(walk.spelling),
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


def monotone_children(can_north: np.ndarray, can_west: np.ndarray,
                      *can_more: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One level of a monotone prefix tree: ``(parent, code)`` int64 arrays of the children.

    ``can_north`` / ``can_west`` (bool ``(P,)``) say which of the ``P`` nodes of a level have an
    ``N`` / ``W`` child; ``can_more`` the same for further moves (``U`` in a stack of layers).
    The children come node by node, in the order the moves are given, and ``code`` is the
    move's position in that order: the ``N`` child (code 0) before the ``W`` child (code 1), and
    so on. So a level listed in lexicographic order begets one in lexicographic order.
    """
    can = (can_north, can_west, *can_more)
    width = can_north.astype(np.int64)
    for move in can[1:]:
        width += move
    first_child = np.cumsum(width) - width
    size = int(first_child[-1] + width[-1]) if len(width) else 0
    parent = np.empty(size, dtype=np.int64)
    code = np.empty(size, dtype=np.int64)
    for k, move in enumerate(can):
        if k:
            first_child += can[k - 1]  # past the node's children by the moves before this one
        at = first_child[move]
        parent[at] = np.flatnonzero(move)
        code[at] = k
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
