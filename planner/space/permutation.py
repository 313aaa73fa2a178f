"""The paper's permutation method on the voxel lattice: cost every monotone path, keep the least.

A goal ``a`` rows north, ``b`` columns west and ``c`` layers above the start is reached by every
distinct arrangement of the multiset ``{N^a, W^b, U^c}``; there are

.. math:: \\binom{a + b + c}{a,\\, b,\\, c} = \\frac{(a + b + c)!}{a!\\, b!\\, c!}

of them (:func:`path_count`; 756,756 for ``a = b = c = 5``). :func:`arrangements` lists them
plainly, in lexicographic order (``N < W < U``), for tests and teaching.

:func:`optimum` examines exactly those paths as the plane's method does
(:mod:`planner.permutation`), with three moves instead of two. The arrangements form a prefix
tree: a node at depth ``d`` is a distinct prefix, its children append ``N``, ``W`` or ``U`` while
that move is still available (:func:`planner.paths.monotone_children`). The tree is expanded
breadth-first, with the running cost of each prefix, to the split depth
``s = (a + b + c) // 2``. The prefixes with the same numbers of each move end at the same voxel,
so one suffix tree, expanded from that voxel to depth ``a + b + c - s``, completes all of them
(the suffix trees of all end voxels are grown together, as one forest, a few numpy calls a level
for all of them): each leaf of the full tree is one (prefix, suffix) pair, costed as

.. math:: \\mathrm{cost}(p \\Vert q) = \\mathrm{cost}(p) + \\mathrm{cost}(q),

in blocks of at most :data:`planner.permutation.BLOCK_LEAVES` leaves (by
:func:`planner.permutation.cost_leaves`, the plane's code), so memory stays bounded
whatever the count. Every leaf is a distinct path and every one is costed and compared. Paths
through closed voxels or missing edges cost ``inf``; they are examined all the same. A window of
one layer (``c = 0``) grows the plane's trees and adds the same numbers in the same order, so it
gives the plane's :class:`~planner.paths.Optimum` bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from planner.checks import check_integer
from planner.errors import TooManyPathsError
from planner.paths import Optimum, monotone_children, trace_back
from planner.permutation import cost_leaves
from planner.space.moves import DIRECTION_ORDER_3D

_LETTERS = "NWU"  # the moves in code order: move k is _LETTERS[k]
_VOXEL = [2, 0, 1]  # (layer, row, col) of a voxel from the moves made to it (N, W, U)
_CODES = np.array([DIRECTION_ORDER_3D.index(name) for name in _LETTERS])  # N=0, W=1, U=8


def path_count(n_north: int, n_west: int, n_up: int) -> int:
    """The number of distinct arrangements of ``{N^n_north, W^n_west, U^n_up}``, the multinomial
    :math:`(a + b + c)! / (a!\\, b!\\, c!)`.

    >>> path_count(5, 5, 5)
    756756
    """
    return math.comb(n_north + n_west + n_up, n_up) * math.comb(n_north + n_west, n_north)


def arrangements(n_north: int, n_west: int, n_up: int) -> Iterator[str]:
    """Every distinct arrangement of ``{N^n_north, W^n_west, U^n_up}``, in lexicographic order
    (``N < W < U``).

    Knuth's Algorithm L (TAOCP 7.2.1.2): each step goes from one arrangement to the next in
    lexicographic order, so each is generated exactly once, never by permuting and discarding
    duplicates.

    >>> list(arrangements(1, 1, 1))
    ['NWU', 'NUW', 'WNU', 'WUN', 'UNW', 'UWN']
    >>> list(arrangements(2, 0, 1))
    ['NNU', 'NUN', 'UNN']
    """
    counts = [check_integer(f"n_{name}", value, 0)
              for name, value in zip(("north", "west", "up"), (n_north, n_west, n_up),
                                     strict=True)]
    moves = [k for k, count in enumerate(counts) for _ in range(count)]  # the least arrangement
    while True:
        yield "".join(_LETTERS[k] for k in moves)
        # The longest non-increasing tail is the last arrangement of its letters: raise the move
        # before it to the least larger letter of the tail, then put the tail in increasing order.
        j = len(moves) - 2
        while j >= 0 and moves[j] >= moves[j + 1]:
            j -= 1
        if j < 0:
            return
        larger = len(moves) - 1
        while moves[larger] <= moves[j]:
            larger -= 1
        moves[j], moves[larger] = moves[larger], moves[j]
        moves[j + 1:] = reversed(moves[j + 1:])


@dataclass(frozen=True)
class _Forest:
    """Prefix trees expanded breadth-first together: the costed nodes of their last level, tree
    by tree, each tree's in lexicographic order."""

    cost: np.ndarray              # float64 (P,): cost of each node's path from its tree's root
    used: np.ndarray              # int64 (3, P): N, W and U moves in that path
    tree: np.ndarray              # int64 (P,): the tree of each node, non-decreasing
    parents: list[np.ndarray]     # per level: index of each node's parent in the level above
    moves: list[np.ndarray]       # per level: the move into each node, 0 = N, 1 = W, 2 = U
    nodes: int                    # tree nodes created (one addition each)

    def codes_of(self, leaves: np.ndarray) -> np.ndarray:
        """Int64 ``(len(leaves), depth)``: the direction codes from the root to each leaf."""
        return _CODES[trace_back(self.parents, self.moves, leaves)]


def _expand(edges: np.ndarray, roots: np.ndarray, limits: np.ndarray, depth: int) -> _Forest:
    """Expand one prefix tree per column of ``roots`` (int64 ``(3, T)``: the N, W and U moves
    from the start to the tree's root voxel) to ``depth`` moves, tree ``t`` using at most
    ``limits[k, t]`` more moves ``k``. ``edges`` is float64 ``(3, L, R, C)``: the cost of leaving
    each voxel by each move. Children of a node come in move order and nodes in their parents'
    order, so each tree's part of each level stays in lexicographic order."""
    layers, rows, cols = edges.shape[1:]
    flat = edges.reshape(-1)
    cost = np.zeros(roots.shape[1])
    used = np.zeros(roots.shape, dtype=np.int64)
    tree = np.arange(roots.shape[1])
    parents: list[np.ndarray] = []
    moves: list[np.ndarray] = []
    nodes = 0
    for _ in range(depth):
        parent, move = monotone_children(*(used < limits[:, tree]))
        used, tree = used[:, parent], tree[parent]
        layer, row, col = (roots[:, tree] + used)[_VOXEL]  # the voxel each move leaves
        cost = cost[parent] + flat[((move * layers + layer) * rows + row) * cols + col]
        used[move, np.arange(len(move))] += 1
        parents.append(parent)
        moves.append(move)
        nodes += len(parent)
    return _Forest(cost, used, tree, parents, moves, nodes)


def _trees(edges: np.ndarray) -> tuple[_Forest, _Forest, list[tuple[np.ndarray, int, int]]]:
    """The prefix tree to the split depth, the suffix trees (one per end voxel of its last
    level) and the groups ``(prefix indices in lexicographic order, first suffix, end of the
    suffixes)``: each prefix is completed by the suffixes of the tree from its end voxel."""
    layers, rows, cols = edges.shape[1:]
    limits = np.array([rows - 1, cols - 1, layers - 1])
    length = int(limits.sum())
    split = length // 2
    prefixes = _expand(edges, np.zeros((3, 1), dtype=np.int64), limits[:, None], split)
    ends, group = np.unique(np.ravel_multi_index(tuple(prefixes.used), limits + 1),
                            return_inverse=True)  # the moves made, as one key per prefix
    made = np.array(np.unravel_index(ends, limits + 1))
    suffixes = _expand(edges, made, limits[:, None] - made, length - split)
    bounds = np.searchsorted(suffixes.tree, np.arange(len(ends) + 1)).tolist()
    groups = [(np.flatnonzero(group == g), bounds[g], bounds[g + 1]) for g in range(len(ends))]
    return prefixes, suffixes, groups


def optimum(north: np.ndarray, west: np.ndarray, up: np.ndarray, tie_cap: int,
            max_paths: int) -> Optimum:
    """Cost every monotone path of the window; return the optimum, its ties and their count.

    ``north``, ``west`` and ``up`` are float64 ``(L, R, C)``: the cost of the N (W, U) edge
    leaving each window voxel, ``inf`` where it cannot be travelled (entries leaving the window
    are never read). Codes are those of DIRECTION_ORDER_3D (N=0, W=1, U=8), tied paths in
    lexicographic order. Raises :class:`TooManyPathsError` when there are more than
    ``max_paths`` paths. ``paths_examined`` is the number of leaves costed; ``edges_relaxed``
    counts additions: one per tree node and one per leaf.

    >>> ones = np.ones((2, 2, 2))
    >>> found = optimum(ones, ones, ones, tie_cap=2, max_paths=10)
    >>> found.value, found.count, found.first, found.paths_examined
    (3.0, 6, [[0, 1, 8], [0, 8, 1]], 6)
    """
    layers, rows, cols = north.shape
    n_north, n_west, n_up = rows - 1, cols - 1, layers - 1
    length = n_north + n_west + n_up
    total = path_count(n_north, n_west, n_up)
    if total > max_paths:
        raise TooManyPathsError(
            "method", f"the permutation method would examine {total} paths "
            f"({length}! / ({n_north}! {n_west}! {n_up}!), the arrangements of N x {n_north}, "
            f"W x {n_west}, U x {n_up}), more than max_permutation_paths = {max_paths}; use "
            "method=\"dp\", which finds the same optimum exactly in linear time, or raise "
            "max_permutation_paths",
            count=total, limit=max_paths,
        )
    prefixes, suffixes, groups = _trees(np.stack([north, west, up]))
    found = cost_leaves(prefixes.cost,
                        [(members, suffixes.cost[start:end]) for members, start, end in groups],
                        tie_cap)
    work = prefixes.nodes + suffixes.nodes + found.examined
    chosen = np.array([(prefix, groups[group][1] + suffix) for prefix, group, suffix in found.ties],
                      dtype=np.int64).reshape(-1, 2)
    first = np.hstack([prefixes.codes_of(chosen[:, 0]), suffixes.codes_of(chosen[:, 1])])
    return Optimum(found.best, first.tolist(), found.count, found.examined, work)
