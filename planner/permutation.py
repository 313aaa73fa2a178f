"""The paper's permutation method (sections 3.2 and 3.3): cost every monotone path, keep the least.

A goal ``dn`` rows north and ``dw`` columns west of the start is reached by every distinct
arrangement of the multiset ``{N x dn, W x dw}``; there are

.. math:: \\binom{dn + dw}{dn} = \\frac{(dn + dw)!}{dn!\\, dw!}

of them (the paper's equation (2)), 20 for ``{n, n, n, w, w, w}`` on its 4 x 4 grid.
:func:`arrangements` lists them plainly, in lexicographic order, for tests and teaching.

:func:`optimum` examines exactly those paths without generating a duplicate and without a Python
loop per path. The arrangements form a prefix tree: a node at depth ``d`` is a distinct prefix,
its children append ``N`` or ``W`` while that move is still available. The tree is expanded
breadth-first, with the running cost of each prefix, to the split depth ``s = (dn + dw) // 2``.
A prefix with ``k`` norths ends at the same node as every other such prefix, so one suffix tree,
expanded from that node to depth ``dn + dw - s``, completes all of them: each leaf of the full
tree is one (prefix, suffix) pair, costed as

.. math:: \\mathrm{cost}(p \\Vert q) = \\mathrm{cost}(p) + \\mathrm{cost}(q),

in blocks of at most :data:`BLOCK_LEAVES` leaves, so memory stays bounded whatever the count.
Every leaf is a distinct path and every one is costed and compared: this is the paper's
enumeration, with the shared prefix and suffix sums a tree gives for free. Paths through blocked
nodes or missing edges cost ``inf``; they are examined all the same.
"""

from __future__ import annotations

import itertools
import math
import numbers
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from planner.errors import PlannerError, TooManyPathsError
from planner.paths import TIE_RTOL, Optimum, monotone_children, trace_back

#: Leaves costed per block: 2 MiB of float64, small enough to stay in cache, large enough that
#: numpy's per-call overhead is negligible.
BLOCK_LEAVES = 1 << 18


def path_count(n_north: int, n_west: int) -> int:
    """The number of distinct arrangements of ``{N x n_north, W x n_west}``."""
    return math.comb(n_north + n_west, n_north)


def arrangements(n_north: int, n_west: int) -> Iterator[str]:
    """Every distinct arrangement of ``{N x n_north, W x n_west}``, in lexicographic order.

    Each arrangement is generated once, from the positions of its norths
    (:func:`itertools.combinations`), never by permuting and discarding duplicates.

    >>> list(arrangements(1, 2))
    ['NWW', 'WNW', 'WWN']
    """
    for name, value in (("n_north", n_north), ("n_west", n_west)):
        if not isinstance(value, numbers.Integral) or isinstance(value, bool) or value < 0:
            raise PlannerError(f"{name}: must be an integer >= 0, got {value!r}")
    length = n_north + n_west
    for norths in itertools.combinations(range(length), n_north):
        moves = ["W"] * length
        for position in norths:
            moves[position] = "N"
        yield "".join(moves)


@dataclass(frozen=True)
class _Tree:
    """A breadth-first expansion: the costed nodes of its last level, in lexicographic order."""

    cost: np.ndarray              # float64 (P,): cost of each node's path from the tree's root
    north_used: np.ndarray        # int64 (P,): norths in each node's path
    parents: list[np.ndarray]     # per level: index of each node's parent in the level above
    codes: list[np.ndarray]       # per level: the move into each node, 0 = N, 1 = W
    nodes: int                    # tree nodes created (one addition each)

    def codes_of(self, leaves: np.ndarray) -> np.ndarray:
        """Int64 ``(len(leaves), depth)``: the moves from the root to each of ``leaves``."""
        return trace_back(self.parents, self.codes, leaves)


def _expand(north: np.ndarray, west: np.ndarray, row: int, col: int, max_north: int,
            max_west: int, depth: int) -> _Tree:
    """Expand the prefix tree rooted at window node ``(row, col)`` to ``depth`` moves, using at
    most ``max_north`` N and ``max_west`` W moves. Children of a node are its N child then its W
    child, so each level stays in lexicographic order."""
    cost = np.zeros(1)
    used = np.zeros(1, dtype=np.int64)
    parents: list[np.ndarray] = []
    codes: list[np.ndarray] = []
    nodes = 0
    for level in range(depth):
        parent, code = monotone_children(used < max_north, level - used < max_west)
        r = row + used[parent]
        c = col + level - used[parent]
        cost = cost[parent] + np.where(code == 0, north[r, c], west[r, c])
        used = used[parent] + (code == 0)
        parents.append(parent)
        codes.append(code)
        nodes += len(parent)
    return _Tree(cost, used, parents, codes, nodes)


@dataclass(frozen=True)
class _Block:
    """Leaves ``prefixes[lo:hi] x suffixes[first:last]`` of one group, and their least cost."""

    group: int
    lo: int
    hi: int
    first: int
    last: int
    least: float


def optimum(north: np.ndarray, west: np.ndarray, tie_cap: int, max_paths: int) -> Optimum:
    """Cost every monotone path of the window; return the optimum, its ties and their count.

    ``north`` and ``west`` are float64 ``(R, C)``: the cost of the N (W) edge leaving each window
    node, ``inf`` where it cannot be travelled (entries leaving the window are never read).
    Raises :class:`TooManyPathsError` when there are more than ``max_paths`` paths.
    ``paths_examined`` is the number of leaves costed; ``edges_relaxed`` counts additions: one
    per tree node and one per leaf.
    """
    rows, cols = north.shape
    n_north, n_west = rows - 1, cols - 1
    length = n_north + n_west
    total = path_count(n_north, n_west)
    if total > max_paths:
        raise TooManyPathsError(
            f"method: the permutation method would examine {total} paths "
            f"(C({length}, {n_north}) = {length}! / ({n_north}! {n_west}!)), more than "
            f"max_permutation_paths = {max_paths}; use method=\"dp\", which finds the same optimum "
            "exactly in linear time, or raise max_permutation_paths",
            count=total, limit=max_paths,
        )
    split = length // 2
    prefixes = _expand(north, west, 0, 0, n_north, n_west, split)
    groups = []  # (prefix indices in lexicographic order, prefix costs, suffix tree)
    for k in np.unique(prefixes.north_used).tolist():
        members = np.flatnonzero(prefixes.north_used == k)
        suffixes = _expand(north, west, k, split - k, n_north - k, n_west - (split - k),
                           length - split)
        groups.append((members, prefixes.cost[members], suffixes))

    buffer = np.empty(BLOCK_LEAVES)
    blocks: list[_Block] = []
    examined = 0
    for g, (members, prefix_cost, suffixes) in enumerate(groups):
        width = min(len(suffixes.cost), BLOCK_LEAVES)
        height = BLOCK_LEAVES // width
        for lo in range(0, len(members), height):
            hi = min(lo + height, len(members))
            for first in range(0, len(suffixes.cost), width):
                last = min(first + width, len(suffixes.cost))
                leaves = buffer[: (hi - lo) * (last - first)].reshape(hi - lo, last - first)
                np.add(prefix_cost[lo:hi, None], suffixes.cost[None, first:last], out=leaves)
                blocks.append(_Block(g, lo, hi, first, last, float(leaves.min())))
                examined += leaves.size
    best = min(block.least for block in blocks)
    work = prefixes.nodes + sum(suffixes.nodes for _, _, suffixes in groups) + examined
    if not np.isfinite(best):
        return Optimum(best, [], 0, examined, work)

    # Second look at the blocks that hold an optimum: count the ties and keep the first tie_cap
    # of each block (row-major order within a block is lexicographic), then the first overall.
    threshold = best + TIE_RTOL * best
    count = 0
    candidates: list[tuple[int, int, int]] = []  # (prefix index, suffix index, group)
    for block in blocks:
        if block.least > threshold:
            continue
        members, prefix_cost, suffixes = groups[block.group]
        tied = (prefix_cost[block.lo:block.hi, None]
                + suffixes.cost[None, block.first:block.last]) <= threshold
        count += int(np.count_nonzero(tied))
        rows_at, columns_at = np.nonzero(tied)
        rows_at, columns_at = rows_at[:tie_cap], columns_at[:tie_cap]
        candidates.extend(zip(members[block.lo + rows_at].tolist(),
                              (block.first + columns_at).tolist(),
                              [block.group] * len(rows_at), strict=True))
    candidates.sort()
    first = []
    for prefix, suffix, group in candidates[:tie_cap]:
        head = prefixes.codes_of(np.array([prefix]))[0]
        tail = groups[group][2].codes_of(np.array([suffix]))[0]
        first.append([*head.tolist(), *tail.tolist()])
    return Optimum(best, first, count, examined, work)
