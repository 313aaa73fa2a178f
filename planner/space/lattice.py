"""Exact dynamic programming over the monotone voxel lattice (moves ``N``, ``W``, ``U``).

With only ``N`` (+row), ``W`` (+col) and ``U`` (+layer) moves the window between start
``(0, 0, 0)`` and goal ``(L-1, R-1, C-1)`` is a DAG. The cheapest cost of reaching a voxel is

.. math::

    F_{l,r,c} = \\min\\left(F_{l-1,r,c} + u_{l-1,r,c},\\; F_{l,r-1,c} + n_{l,r-1,c},\\;
    F_{l,r,c-1} + w_{l,r,c-1}\\right), \\qquad F_{0,0,0} = 0,

so each layer is the plane's DP (:func:`planner.lattice.monotone_costs`) with a *source*: what
enters it from the layer below, :math:`S_l = F_{l-1} + u_{l-1}`. Layer 0 has none but the
start, so a one-layer window is solved by the plane's code itself, bit for bit.

Ties are counted exactly as on the plane: the number of tight paths from each voxel to the goal,

.. math::

    K_{l,r,c} = [\\text{N tight}]\\, K_{l,r+1,c} + [\\text{W tight}]\\, K_{l,r,c+1}
    + [\\text{U tight}]\\, K_{l+1,r,c}, \\qquad K_{goal} = 1,

walked back from the goal over the planes :math:`l + r + c = d` on the band of optimal paths
(:func:`planner.lattice.count_on_band`), with Python ints; when the band is too wide (uniform
weights: every voxel, and counts past 2**64 within a few dozen voxels a side) the whole lattice is
swept layer by layer from the top, each layer the plane's count with the paths climbing out of it
as its source (:func:`count_to_goal`), made exact by :func:`planner.lattice.exact_count`. The
first tied paths come from a depth-first walk along the band (:func:`planner.paths.first_paths`),
in lexicographic order of their codes, those of
:data:`~planner.space.moves.DIRECTION_ORDER_3D`: ``N`` (0) < ``W`` (1) < ``U`` (8).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence

import numpy as np

from planner import lattice
from planner.paths import Optimum, first_paths
from planner.space.moves import DIRECTION_ORDER_3D

#: The moves in code order, each as (flag in the band's moves, direction code): the flags of
#: :func:`planner.lattice.count_on_band`, the codes of DIRECTION_ORDER_3D.
_MOVES = tuple((1 << k, DIRECTION_ORDER_3D.index(name)) for k, name in enumerate("NWU"))


def monotone_costs(north: np.ndarray, west: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Float64 ``(L, R, C)``: the cheapest cost from ``(0, 0, 0)`` to every voxel of the window.

    ``north``, ``west`` and ``up`` are float64 ``(L, R, C)``, the cost of the ``N``, ``W`` and
    ``U`` edge leaving each voxel, ``inf`` where it cannot be travelled; entries whose edge leaves
    the window are not read. Unreachable voxels get ``inf``. The inputs are not modified.
    """
    cost = np.empty(north.shape)
    source = None  # layer 0 is entered at the start alone
    for layer, plane in enumerate(cost):
        plane[...] = lattice.monotone_costs(north[layer, :-1], west[layer, :, :-1], source)
        if layer + 1 < len(cost):
            source = plane + up[layer]
    return cost


def count_to_goal(tight_north: np.ndarray, tight_west: np.ndarray, tight_up: np.ndarray,
                  dtype: type = np.float64) -> tuple[np.ndarray, object]:
    """The number of tight paths from each voxel to the goal, ``(L, R, C)`` of ``dtype``, and the
    largest row sum of those counts, as :func:`planner.lattice.count_to_goal` for a plane.

    ``tight_*`` as :func:`planner.lattice.tight_edges` returns them: ``(L, R-1, C)``,
    ``(L, R, C-1)`` and ``(L-1, R, C)``. The top layer holds the goal; each layer below counts
    with the source :math:`[\\text{U tight}]\\, K_{l+1}`. Each count is at most the start's (a
    voxel on a tight path to the goal is on a tight path from the start), so the dtypes are exact
    under the same bounds as on the plane.
    """
    layers, rows, cols = tight_north.shape[0], tight_west.shape[1], tight_north.shape[2]
    count = np.empty((layers, rows, cols), dtype=dtype)
    largest_row = None
    source = None  # the top layer holds the goal
    for layer in range(layers - 1, -1, -1):
        count[layer], row_sum = lattice.count_to_goal(tight_north[layer], tight_west[layer],
                                                      dtype, source)
        largest_row = row_sum if largest_row is None else max(largest_row, row_sum)
        if layer:
            source = tight_up[layer - 1] * count[layer]
    return count, largest_row


def count_on_lattice(cost: np.ndarray, north: np.ndarray, west: np.ndarray,
                     up: np.ndarray) -> tuple[int, memoryview]:
    """What :func:`planner.lattice.count_on_band` returns, from sweeps of the whole lattice:
    :func:`count_to_goal` made exact by :func:`planner.lattice.exact_count`; ``moves`` a
    memoryview of uint8 flags, one per voxel (``0`` off the band)."""
    tight = lattice.tight_edges(cost, north, west, up)
    count = lattice.exact_count(lambda dtype: count_to_goal(*tight, dtype))
    return int(count[0, 0, 0]), lattice.band_flags(tight, count)


def lexicographic_paths(moves: Mapping[int, int] | Sequence[int], shape: tuple[int, int, int],
                        limit: int) -> list[list[int]]:
    """The first ``limit`` paths from voxel ``0`` to the goal along ``moves`` (flags as
    :func:`planner.lattice.count_on_band` returns them, the start on the band), in lexicographic
    order of their direction codes. Every move stays on the band, so the walk never backtracks
    in vain: O(limit * path length)."""
    layers, rows, cols = shape
    goal = layers * rows * cols - 1
    if goal == 0:
        return [[]]  # a one-voxel window: the empty path
    steps = tuple(zip(_MOVES, (cols, 1, rows * cols), strict=True))

    def successors(node: int) -> Iterator[tuple[int, int]]:
        open_moves = moves[node]
        for (flag, code), stride in steps:
            if open_moves & flag:
                yield code, node + stride

    return first_paths(0, goal, successors, limit)


def optimum(north: np.ndarray, west: np.ndarray, up: np.ndarray, tie_cap: int) -> Optimum:
    """The optimal cost, the exact number of optimal paths and the first ``tie_cap`` of them.

    ``north``, ``west``, ``up``: float64 ``(L, R, C)`` as in :func:`monotone_costs`. Codes are
    those of DIRECTION_ORDER_3D, ``0`` for N, ``1`` for W, ``8`` for U, and paths come in
    lexicographic order. ``edges_relaxed`` is the number of edges of the window.

    >>> ones = np.ones((2, 2, 2))
    >>> found = optimum(ones, ones, ones, tie_cap=2)
    >>> found.value, found.count, found.first
    (3.0, 6, [[0, 1, 8], [0, 8, 1]])
    """
    layers, rows, cols = north.shape
    edges = layers * ((rows - 1) * cols + rows * (cols - 1)) + (layers - 1) * rows * cols
    cost = monotone_costs(north, west, up)
    best = float(cost[-1, -1, -1])
    if not np.isfinite(best):
        return Optimum(best, [], 0, None, edges)
    counted = lattice.count_on_band(cost, north, west, lattice.band_budget(layers, rows, cols),
                                    up)
    count, moves = counted if counted is not None else count_on_lattice(cost, north, west, up)
    first = lexicographic_paths(moves, north.shape, tie_cap) if count else []
    return Optimum(best, first, count, None, edges)
