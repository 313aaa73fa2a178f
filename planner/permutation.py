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

Small windows (the paper's 4 x 4 has 20 paths) spend nearly all that time in the per-level numpy
calls of growing the trees, not in costing. Up to :data:`SMALL_TABLE_ENTRIES` path edges, the
trees' shape, which depends only on the window's size, is therefore kept in a table
(:func:`_small_table`): each path's edges as indices into the window's costs, in lexicographic
order. Costing is then one gather and one addition per move, in the same order the trees add
(each half from the left, then the two halves), so every sum, hence the optimum, the ties and
their order, is bit for bit what the trees give; so are ``paths_examined`` and ``edges_relaxed``,
the table's tree-node count coming from the trees themselves.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from planner.checks import check_integer
from planner.errors import TooManyPathsError
from planner.paths import TIE_RTOL, Optimum, monotone_children, trace_back

#: Leaves costed per block: 2 MiB of float64, small enough to stay in cache, large enough that
#: numpy's per-call overhead is negligible.
BLOCK_LEAVES = 1 << 18
#: Windows whose paths hold at most this many edges in all (paths x moves) are costed from a
#: table (:func:`_small_table`): up to 9 x 9 windows (12,870 paths of 16 moves) and thin ones.
#: Growing the trees is a fixed cost that dwarfs costing a small window's few paths: with the
#: table the paper's 4 x 4 plan is solved in an eighth of the time. Past this size the table's
#: gather outgrows the cache and the trees are the quicker. Both give the same Optimum, bit for
#: bit (tests/planner/test_permutation.py).
SMALL_TABLE_ENTRIES = 1 << 18
#: Tables kept, one per window size, least recently used dropped: each at most 1.25 MiB (int32
#: indices and int8 codes), so 20 MiB at most.
SMALL_TABLES_KEPT = 16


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
    n_north = check_integer("n_north", n_north, 0)
    n_west = check_integer("n_west", n_west, 0)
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


def _trees(north: np.ndarray, west: np.ndarray) -> tuple[_Tree, list[tuple[np.ndarray, _Tree]]]:
    """The prefix tree to the split depth and, per north count ``k`` of its last level, the
    group ``(prefix indices in lexicographic order, suffix tree)``."""
    rows, cols = north.shape
    n_north, n_west = rows - 1, cols - 1
    length = n_north + n_west
    split = length // 2
    prefixes = _expand(north, west, 0, 0, n_north, n_west, split)
    groups = []
    for k in np.unique(prefixes.north_used).tolist():
        members = np.flatnonzero(prefixes.north_used == k)
        suffixes = _expand(north, west, k, split - k, n_north - k, n_west - (split - k),
                           length - split)
        groups.append((members, suffixes))
    return prefixes, groups


@dataclass(frozen=True)
class _Block:
    """Leaves ``members[lo:hi] x suffixes[first:last]`` of one group, and their least cost."""

    group: int
    lo: int
    hi: int
    first: int
    last: int
    least: float


@dataclass(frozen=True)
class Leaves:
    """What :func:`cost_leaves` found: the least cost, the number of leaves within
    :data:`~planner.paths.TIE_RTOL` of it, the first ``tie_cap`` of those and the leaves costed."""

    best: float
    count: int
    ties: list[tuple[int, int, int]]  # (prefix, group, suffix in the group), lexicographic
    examined: int


def cost_leaves(prefix_cost: np.ndarray, groups: Sequence[tuple[np.ndarray, np.ndarray]],
                tie_cap: int) -> Leaves:
    """Cost every leaf (prefix, suffix) of the trees, in blocks of at most :data:`BLOCK_LEAVES`,
    and find the least and its ties: the shared step of the plane's and the lattice's methods,
    whatever the moves.

    ``prefix_cost`` is float64 ``(P,)``, the cost of each prefix; ``groups`` lists, per end node
    of the prefixes, ``(members, suffix_cost)``: the indices of the prefixes ending there, in
    lexicographic order, and the costs of the suffixes from there, in lexicographic order. Leaf
    ``(p, q)`` costs ``prefix_cost[p] + suffix_cost[q]``. The ties are those of the least
    prefix indices, then suffix indices: lexicographic order of the whole paths, a prefix being
    in one group. No ties when the least is not finite.
    """
    buffer = np.empty(BLOCK_LEAVES)
    blocks: list[_Block] = []
    examined = 0
    for g, (members, suffix_cost) in enumerate(groups):
        member_cost = prefix_cost[members]
        width = min(len(suffix_cost), BLOCK_LEAVES)
        height = BLOCK_LEAVES // width
        for lo in range(0, len(members), height):
            hi = min(lo + height, len(members))
            for first in range(0, len(suffix_cost), width):
                last = min(first + width, len(suffix_cost))
                leaves = buffer[: (hi - lo) * (last - first)].reshape(hi - lo, last - first)
                np.add(member_cost[lo:hi, None], suffix_cost[None, first:last], out=leaves)
                blocks.append(_Block(g, lo, hi, first, last, float(leaves.min())))
                examined += leaves.size
    best = min(block.least for block in blocks)
    if not np.isfinite(best):
        return Leaves(best, 0, [], examined)

    # Second look at the blocks that hold an optimum: count the ties and keep the first tie_cap
    # of each block (row-major order within a block is lexicographic), then the first overall.
    threshold = best + TIE_RTOL * best
    count = 0
    candidates: list[tuple[int, int, int]] = []
    for block in blocks:
        if block.least > threshold:
            continue
        members, suffix_cost = groups[block.group]
        tied = (prefix_cost[members[block.lo:block.hi], None]
                + suffix_cost[None, block.first:block.last]) <= threshold
        count += int(np.count_nonzero(tied))
        rows_at, columns_at = np.nonzero(tied)
        rows_at, columns_at = rows_at[:tie_cap], columns_at[:tie_cap]
        candidates.extend(zip(members[block.lo + rows_at].tolist(),
                              [block.group] * len(rows_at),
                              (block.first + columns_at).tolist(), strict=True))
    candidates.sort()
    return Leaves(best, count, candidates[:tie_cap], examined)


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
            "method", f"the permutation method would examine {total} paths "
            f"(C({length}, {n_north}) = {length}! / ({n_north}! {n_west}!)), more than "
            f"max_permutation_paths = {max_paths}; use method=\"dp\", which finds the same optimum "
            "exactly in linear time, or raise max_permutation_paths",
            count=total, limit=max_paths,
        )
    if total * length <= SMALL_TABLE_ENTRIES:
        return _small_optimum(north, west, tie_cap)
    prefixes, groups = _trees(north, west)
    found = cost_leaves(prefixes.cost, [(members, suffixes.cost) for members, suffixes in groups],
                        tie_cap)
    work = prefixes.nodes + sum(suffixes.nodes for _, suffixes in groups) + found.examined
    first = []
    for prefix, group, suffix in found.ties:
        head = prefixes.codes_of(np.array([prefix]))[0]
        tail = groups[group][1].codes_of(np.array([suffix]))[0]
        first.append([*head.tolist(), *tail.tolist()])
    return Optimum(found.best, first, found.count, found.examined, work)


@dataclass(frozen=True)
class _Table:
    """Every monotone path of an ``R x C`` window, in lexicographic order, as :func:`optimum`'s
    trees would cost them (read-only arrays: a table is shared)."""

    edges: np.ndarray  # int32 (L, P): move j of path p reads entry edges[j, p] of [north, west]
    codes: np.ndarray  # int8 (P, L): the moves of each path, 0 = N, 1 = W
    split: int         # the trees' split depth: moves [0, split) are the prefix
    tree_nodes: int    # tree nodes the trees create (one addition each)


@functools.lru_cache(maxsize=SMALL_TABLES_KEPT)
def _small_table(rows: int, cols: int) -> _Table:
    """The :class:`_Table` of an ``rows x cols`` window, grown once with the trees themselves (on
    zero costs: the shape does not depend on them)."""
    n_north, n_west = rows - 1, cols - 1
    length = n_north + n_west
    zeros = np.zeros((rows, cols))
    full = _expand(zeros, zeros, 0, 0, n_north, n_west, length)
    codes = full.codes_of(np.arange(len(full.cost)))  # (P, L), lexicographic
    is_north = codes == 0
    row = np.cumsum(is_north, axis=1) - is_north  # the row each move leaves
    col = np.arange(length) - row
    edges = ((codes * rows + row) * cols + col).T.astype(np.int32)  # C-contiguous (L, P)
    prefixes, groups = _trees(zeros, zeros)
    tree_nodes = prefixes.nodes + sum(suffixes.nodes for _, suffixes in groups)
    codes = codes.astype(np.int8)
    for array in (edges, codes):
        array.setflags(write=False)
    return _Table(edges, codes, length // 2, tree_nodes)


def _small_optimum(north: np.ndarray, west: np.ndarray, tie_cap: int) -> Optimum:
    """:func:`optimum` of a window with a :func:`_small_table`: each path costed as
    :math:`(\\ldots(0 + e_1) + \\ldots + e_s) + (\\ldots(0 + e_{s+1}) + \\ldots + e_L)`,
    the trees' sums in the trees' order."""
    table = _small_table(*north.shape)
    steps = np.concatenate((north, west), axis=None).take(table.edges)  # (L, P)
    prefix = np.zeros(steps.shape[1])
    for step in steps[:table.split]:
        prefix += step
    leaves = np.zeros(steps.shape[1])
    for step in steps[table.split:]:
        leaves += step
    leaves += prefix  # cost(p || q) = cost(q) + cost(p): IEEE addition commutes
    examined = len(leaves)
    work = table.tree_nodes + examined
    best = float(leaves.min())
    if not math.isfinite(best):
        return Optimum(best, [], 0, examined, work)
    tied = np.flatnonzero(leaves <= best + TIE_RTOL * best)
    return Optimum(best, table.codes[tied[:tie_cap]].tolist(), len(tied), examined, work)
