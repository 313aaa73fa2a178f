"""The voxel lattice's solvers against networkx: the optimum, the exact number of optimal paths
and the first tied paths in listing order, for every 3-D move set and every method; zero-cost
edges; exact counts past float64; and Path on the lattice (nodes, spelling, totals)."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import UnreachableError, paths
from planner.space.grid import SpaceGrid
from planner.space.moves import DIRECTION_ORDER_3D, DIRECTIONS_3D, MOVE_SETS_3D
from planner.space.solve import solve_space

from .conftest import RawEdges, walked

NAMES = ("distance", "time", "fuel")
# Totals compare exactly: every lattice here has whole-number weights and every objective weighs
# them by whole numbers, so every sum is an integer, exact in float64 in any order, and Path
# totals are math.fsum (planner.paths).


@dataclass(frozen=True)
class RawLattice(RawEdges):
    """A raw lattice (:class:`RawEdges`): layers x rows x cols voxels, 3-D ids."""

    lattice = SpaceGrid
    layers: int
    rows: int
    cols: int

    @property
    def shape(self) -> tuple[int, int, int]:
        return self.layers, self.rows, self.cols

    def lrc(self, node: int) -> tuple[int, int, int]:
        layer, rest = divmod(node - 1, self.rows * self.cols)
        return (layer, *divmod(rest, self.cols))

    def codes(self, nodes: list[int] | tuple[int, ...]) -> tuple[int, ...]:
        """A voxel sequence as direction codes: the index of each move in DIRECTION_ORDER_3D."""
        out = []
        for u, v in itertools.pairwise(nodes):
            step = tuple(b - a for a, b in zip(self.lrc(u), self.lrc(v), strict=True))
            out.append(next(i for i, name in enumerate(DIRECTION_ORDER_3D)
                            if DIRECTIONS_3D[name] == step))
        return tuple(out)


@st.composite
def raw_lattices(draw: st.DrawFn, moves: str, max_side: int = 3, min_weight: int = 1,
                 min_objectives: int = 1, full: bool = False) -> RawLattice:
    """A lattice of up to ``max_side`` voxels a side (exactly, if ``full``) with integer weights
    from ``min_weight`` up; some edges absent, some voxels blocked (never the corners)."""
    # Two layers or more (one layer is the plane, tested through the 2-D code), and more than a
    # line of voxels, where paths can tie.
    layers = draw(st.integers(max_side if full else 2, max_side))
    rows = draw(st.integers(max_side if full else 1, max_side))
    cols = draw(st.integers(max_side if full else 2, max_side))
    objectives = NAMES[: draw(st.integers(min_objectives, 3))]
    absent = draw(st.sampled_from([0.0, 0.1, 0.3]))
    block = draw(st.sampled_from([0.0, 0.1, 0.25]))
    high = draw(st.sampled_from([9] if full else [1, 2, 9]))  # 1 and 2: many ties
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    edges = {}
    shape = (layers, rows, cols)
    for at in itertools.product(*map(range, shape)):
        for direction in MOVE_SETS_3D[moves]:
            there = tuple(a + d for a, d in zip(at, DIRECTIONS_3D[direction], strict=True))
            if all(0 <= t < s for t, s in zip(there, shape, strict=True)) and \
                    rng.random() >= absent:
                u = (at[0] * rows + at[1]) * cols + at[2] + 1
                v = (there[0] * rows + there[1]) * cols + there[2] + 1
                edges[u, v] = {name: int(rng.integers(min_weight, high + 1))
                               for name in objectives}
    if not edges:  # a lattice needs an edge; along the last axis, which has two voxels
        edges[1, 2] = dict.fromkeys(objectives, 1)
    n = layers * rows * cols
    blocked = tuple(int(i) for i in np.flatnonzero(rng.random(n) < block) + 1 if i not in (1, n))
    return RawLattice(edges, blocked, objectives, moves, layers=layers, rows=rows, cols=cols)


def shortest_paths(raw: RawLattice, graph: nx.DiGraph, start: int,
                   goal: int) -> list[tuple[int, ...]]:
    """Every optimal path as codes, sorted: the listing order."""
    return sorted(raw.codes(p) for p in nx.all_shortest_paths(graph, start, goal, "weight"))


def endpoints(raw: RawLattice, data: st.DataObject) -> tuple[int, int]:
    """A free start and goal; for a monotone move set the goal at or past the start along each
    axis no move goes back on."""
    free = [i for i in range(1, raw.n + 1) if i not in raw.blocked]
    monotone = {"NWU": 3, "NWUD": 2, "6": 0, "26": 0}[raw.moves]  # the last `monotone` axes
    pairs = [(s, g) for s, g in itertools.permutations(free, 2)
             if all(a <= b for a, b in zip(raw.lrc(s)[3 - monotone:], raw.lrc(g)[3 - monotone:],
                                           strict=True))]
    # The corners first (never blocked, and the pair with the most paths between them).
    return data.draw(st.sampled_from([(1, raw.n), *pairs]))


def methods_for(moves: str) -> tuple[str, ...]:
    return ("auto", "dp", "permutation", "dijkstra") if moves == "NWU" else ("auto", "dijkstra")


@settings(derandomize=True, deadline=None, max_examples=120)
@given(raw=st.sampled_from(list(MOVE_SETS_3D)).flatmap(raw_lattices), data=st.data())
def test_every_method_matches_networkx_with_the_exact_tie_count_and_first_ties(
        raw: RawLattice, data: st.DataObject) -> None:
    grid = raw.grid()
    start, goal = endpoints(raw, data)
    weighted = {raw.objectives[0]: 2, raw.objectives[-1]: 3}
    for objective in ("combined", raw.objectives[-1], weighted):
        graph = raw.digraph(objective)
        for method in methods_for(raw.moves):
            kwargs = {"start": start, "goal": goal, "moves": raw.moves, "tie_cap": 8}
            if not nx.has_path(graph, start, goal):
                with pytest.raises(UnreachableError, match=rf"^goal: node {goal} is unreachable "
                                   rf"from start node {start} with moves '{raw.moves}'$"):
                    solve_space(grid, objective, method, **kwargs)
                continue
            solution = solve_space(grid, objective, method, **kwargs)
            # Exact: integer sums (NAMES).
            assert solution.path.scalar == nx.dijkstra_path_length(graph, start, goal)
            expected = shortest_paths(raw, graph, start, goal)
            assert solution.tie_count == len(expected)
            assert [raw.codes(p.nodes) for p in solution.ties] == expected[:8]
            assert solution.ties_capped == (len(expected) > 8)


@settings(derandomize=True, deadline=None, max_examples=40)
@given(raw=st.sampled_from(["NWUD", "6", "26"]).flatmap(
    lambda moves: raw_lattices(moves, max_side=2, min_weight=0)))
def test_zero_cost_edges_give_finite_simple_optimal_ties(raw: RawLattice) -> None:
    """Zero-cost loops (U then D, N then S at no cost) do not make the ties infinite: they are
    optimal, simple, and hold a path with the fewest moves among the optimal ones."""
    grid = raw.grid()
    graph = raw.digraph("combined")
    if not nx.has_path(graph, 1, raw.n):
        return
    best = nx.dijkstra_path_length(graph, 1, raw.n)
    optimal = [p for p in nx.all_simple_paths(graph, 1, raw.n)  # exact: integer weights
               if nx.path_weight(graph, p, "weight") == best]
    solution = solve_space(grid, moves=raw.moves, tie_cap=10_000)
    assert 1 <= solution.tie_count == len(solution.ties) <= len(optimal)
    for path in solution.ties:
        assert len(set(path.nodes)) == len(path.nodes)
        assert list(path.nodes) in optimal
    assert min(len(p.nodes) for p in solution.ties) == min(len(p) for p in optimal)


@pytest.mark.parametrize("moves", ["NWU", "NWUD", "6"])
def test_a_uniform_lattice_counts_every_monotone_path_exactly_past_2_to_the_53(
        moves: str) -> None:
    """Unit weights: the optimal paths from corner to corner are the (a + b + c)! / (a! b! c!)
    arrangements of N^a W^b U^c, about 8.4e16 here, beyond float64's exact integers."""
    side = 14
    grid = SpaceGrid.random(side, side, side, ("distance",), low=1, high=1, moves=moves)
    a = side - 1
    expected = math.factorial(3 * a) // math.factorial(a) ** 3
    assert expected > 2**53
    for method in methods_for(moves):
        if method == "permutation":
            continue  # 8.4e16 paths to cost
        solution = solve_space(grid, "distance", method, moves=moves, tie_cap=3)
        assert solution.tie_count == expected
        assert solution.path.moves == "N" * a + "W" * a + "U" * a
        assert [p.moves for p in solution.ties[1:]] == [
            "N" * a + "W" * (a - 1) + "UW" + "U" * (a - 1),
            "N" * a + "W" * (a - 1) + "U" * 2 + "W" + "U" * (a - 2),
        ]


# ----------------------------------------------------------------------------- Path in space

@settings(derandomize=True, deadline=None, max_examples=40)
@given(seed=st.integers(0, 10**6), length=st.integers(1, 2 * paths.SHORT_PATH),
       objectives=st.integers(1, 3))
def test_both_walks_give_the_path_the_definition_gives(seed: int, length: int,
                                                        objectives: int) -> None:
    """A random walk over the 26 directions (each move one that stays on the lattice), on a
    lattice with every edge and fractional weights (totals that round)."""
    rng = np.random.default_rng(seed)
    shape = (3, 4, 5)
    names = NAMES[:objectives]
    grid = SpaceGrid.random(*shape, names, moves="26", seed=seed)
    grid = SpaceGrid.from_arrays(*shape, {
        name: {d: grid.edge_costs[d][k] * 0.1 for d in DIRECTION_ORDER_3D}
        for k, name in enumerate(names)})
    start = at = tuple(int(i) for i in rng.integers(0, shape))
    codes, nodes, edges = [], [grid.node_id(*at)], []
    while len(codes) < length:
        code = int(rng.integers(0, len(DIRECTION_ORDER_3D)))
        there = tuple(a + d for a, d in zip(at, DIRECTIONS_3D[DIRECTION_ORDER_3D[code]],
                                            strict=True))
        if all(0 <= t < size for t, size in zip(there, shape, strict=True)):
            codes.append(code)
            nodes.append(grid.node_id(*there))
            edges.append(grid.edge_cost(nodes[-2], nodes[-1]))
            at = there
    weights = rng.uniform(0, 2, size=objectives)
    in_python = walked(grid, start, codes, weights, 10**9)
    with_numpy = walked(grid, start, codes, weights, -1)
    assert in_python == with_numpy  # exact: both are math.fsum of the same weights
    assert all(type(node) is int for node in in_python.nodes + with_numpy.nodes)
    assert list(in_python.nodes) == nodes
    totals = {name: math.fsum(edge[name] for edge in edges) for name in names}
    assert in_python.costs == totals  # exact: make_path promises math.fsum of the weights
    assert in_python.scalar == math.fsum(w * totals[n] for w, n in zip(weights, names,
                                                                        strict=True))


def test_moves_spell_one_letter_bare_and_longer_in_brackets() -> None:
    grid = SpaceGrid.random(3, 3, 3, moves="26")
    codes = [DIRECTION_ORDER_3D.index(name) for name in ("U", "N", "NU", "W", "SWD", "D")]
    path = paths.make_path(grid, (0, 0, 0), codes, np.ones(2))
    assert path.moves == "UN[NU]W[SWD]D"
    assert path.nodes == (1, 10, 13, 25, 26, 15, 6)
