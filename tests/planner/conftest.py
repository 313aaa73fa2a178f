"""Planned paths for the curve tests, as the planner lays them out: node 1 at the origin,
east = -col * cell, north = row * cell (DESIGN.md's numbering)."""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from planner import DIRECTION_ORDER

#: The double rounding unit. A computed float is compared within a few of these times the scale
#: of the quantity (another numpy, BLAS or CPU may round differently: FMA, SIMD, pairwise sums)
#: or within the accuracy planner/ documents for it; an exact comparison says why in a comment.
EPS = float(np.finfo(float).eps)

#: (row, col) step of every move: north adds a row, west adds a column.
STEPS_4 = {"N": (1, 0), "S": (-1, 0), "W": (0, 1), "E": (0, -1)}
STEPS_8 = {**STEPS_4, "NW": (1, 1), "NE": (1, -1), "SW": (-1, 1), "SE": (-1, -1)}


def nodes_of(
    moves: Iterable[str], cell: float = 1.0, steps: Mapping[str, tuple[int, int]] = STEPS_8
) -> np.ndarray:
    """Node positions ``(len(moves) + 1, 2)`` of the path that makes ``moves`` from the origin;
    a string of one-letter moves (``"NNWN"``) works too."""
    row = col = 0
    points = [(0.0, 0.0)]
    for move in moves:
        dr, dc = steps[move]
        row, col = row + dr, col + dc
        points.append((-col * cell, row * cell))
    return np.array(points)


def codes_of(nodes: Sequence[int], cols: int) -> tuple[int, ...]:
    """A path's node ids (1-based, rows of ``cols`` nodes) as its moves' direction codes: the
    index of each move in ``planner.DIRECTION_ORDER``, the planner's listing order."""
    by_step = {step: DIRECTION_ORDER.index(name) for name, step in STEPS_8.items()}
    codes = []
    for u, v in itertools.pairwise(nodes):
        (r1, c1), (r2, c2) = divmod(u - 1, cols), divmod(v - 1, cols)
        codes.append(by_step[r2 - r1, c2 - c1])
    return tuple(codes)


def monotone_moves(edges: int, seed: int) -> list[str]:
    """A seeded random path of ``edges`` moves, each N or W: a monotone lattice path."""
    return ["NW"[move] for move in np.random.default_rng(seed).integers(0, 2, edges)]


def monotone_path(edges: int, seed: int, cell: float = 1.0) -> np.ndarray:
    """The node positions of :func:`monotone_moves`."""
    return nodes_of(monotone_moves(edges, seed), cell, STEPS_4)


def de_casteljau(points: np.ndarray, t: float) -> np.ndarray:
    """The textbook recursion, independent of the basis functions under test."""
    work = np.array(points, dtype=float)
    while len(work) > 1:
        work = (1.0 - t) * work[:-1] + t * work[1:]
    return work[0]
