"""Planned paths for the curve tests, as the planner lays them out: node 1 at the origin,
east = -col * cell, north = row * cell (DESIGN.md's numbering); and what the solver tests of
the plane and of the voxel lattice share: the networkx oracle of a raw lattice, Path walked in
Python or numpy, and one-layer windows that must give the plane's Optimum bit for bit."""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import networkx as nx
import numpy as np
import pytest
from hypothesis import strategies as st

from planner import DIRECTION_ORDER, paths
from planner.paths import Optimum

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


# ----------------------------------------------------------------------------- solver oracles

@dataclass(frozen=True)
class RawEdges:
    """What a user sends, on any lattice (test_solvers.RawGrid, test_space_graph.RawLattice):
    edges in the paper's matrix form (``(from_id, to_id) -> costs``), blocked ids, the
    objectives and the move set; the subclass adds its axes as fields, gives them as ``shape``
    and names its lattice class (``lattice``). With the networkx oracle of those edges."""

    lattice: ClassVar[type]
    edges: dict[tuple[int, int], dict[str, float]]
    blocked: tuple[int, ...]
    objectives: tuple[str, ...]
    moves: str

    @property
    def shape(self) -> tuple[int, ...]:
        raise NotImplementedError

    @property
    def n(self) -> int:
        return math.prod(self.shape)

    def grid(self) -> Any:
        return self.lattice.from_edges(*self.shape, self.edges, blocked=self.blocked)

    def weight(self, cost: dict[str, float], objective: object) -> float:
        if objective == "combined":
            return sum(cost.values())
        if isinstance(objective, dict):
            return sum(w * cost[name] for name, w in objective.items())
        return cost[objective]

    def digraph(self, objective: object) -> nx.DiGraph:
        """The oracle graph, built from the raw edges: blocked nodes have no edges at all."""
        graph = nx.DiGraph()
        graph.add_nodes_from(range(1, self.n + 1))
        for (u, v), cost in self.edges.items():
            if u not in self.blocked and v not in self.blocked:
                graph.add_edge(u, v, weight=self.weight(cost, objective))
        return graph


def walked(grid: object, start: tuple[int, ...], codes: Sequence[int], weights: np.ndarray,
           short_path: int) -> paths.Path:
    """make_path with paths of up to ``short_path`` moves walked in Python (any lattice)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(paths, "SHORT_PATH", short_path)
        return paths.make_path(grid, start, codes, weights)


#: Weights that stress the float sums: ties among whole numbers, sums that round, signed zeros,
#: and inf (an edge that cannot be travelled).
TIE_WEIGHTS = st.sampled_from([0.0, -0.0, 1.0, 2.0, 3.0, 0.1, 0.2, 0.3, 1e-9, 0.7, math.inf])


def one_layer_window(data: st.DataObject, rows: int, cols: int) -> np.ndarray:
    """Float64 ``(3, 1, rows, cols)`` of :data:`TIE_WEIGHTS`: the north, west and up costs of
    a window of one layer."""
    values = data.draw(st.lists(TIE_WEIGHTS, min_size=3 * rows * cols, max_size=3 * rows * cols))
    return np.array(values).reshape(3, 1, rows, cols)


def assert_bit_for_bit(found: Optimum, plane: Optimum) -> None:
    """The same Optimum, the sign of a zero optimum included."""
    assert found == plane
    assert math.copysign(1.0, found.value) == math.copysign(1.0, plane.value)
