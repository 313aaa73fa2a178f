"""The Pareto front against brute force: every non-dominated cost vector, one representative
each (the lexicographically first path for "NW"), sorted by cost vector."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import (
    DIRECTIONS,
    Grid,
    PlannerError,
    UnreachableError,
    pareto_front,
    solve,
)

from .conftest import codes_of

NAMES = ("distance", "time", "fuel")
# Cost vectors compare exactly throughout: every grid here has whole-number weights (Grid.random,
# or from_edges of integers), Path.costs are their exactly rounded sums (math.fsum, planner.paths)
# and so whole numbers exactly, and planner.pareto documents that it compares vectors exactly.


def random_grid(rows: int, cols: int, n_objectives: int, seed: int, moves: str = "NW",
                low: int = 0, high: int = 9, block: float = 0.0) -> Grid:
    rng = np.random.default_rng(seed)
    n = rows * cols
    blocked = [int(i) for i in np.flatnonzero(rng.random(n) < block) + 1 if i not in (1, n)]
    return Grid.random(rows, cols, NAMES[:n_objectives], low=low, high=high, seed=seed,
                       moves=moves, blocked=blocked)


def brute_force_front(codes: np.ndarray, costs: np.ndarray) -> dict:
    """{cost vector: lexicographically first path with it} over the non-dominated vectors.

    ``codes`` (P, L) are the feasible paths in lexicographic order, ``costs`` (P, K) their vectors.
    Pairwise comparison of the distinct vectors: plain and independent of the planner's filter.
    """
    vectors, first = np.unique(costs, axis=0, return_index=True)
    survivors = []
    for lo in range(0, len(vectors), 512):
        chunk = vectors[lo:lo + 512]
        covered = np.all(vectors[None, :, :] <= chunk[:, None, :], axis=2)
        strictly = np.any(vectors[None, :, :] < chunk[:, None, :], axis=2)
        survivors.extend((lo + np.flatnonzero(~np.any(covered & strictly, axis=1))).tolist())
    return {tuple(vectors[i].tolist()): tuple(codes[first[i]].tolist()) for i in survivors}


def monotone_paths(grid: Grid) -> tuple[np.ndarray, np.ndarray]:
    """Every feasible monotone path from node 1 to the last node: codes (P, L) in lexicographic
    order (N = 0 first) and cost vectors (P, K), read straight from the grid's weight arrays."""
    rows, cols = grid.rows, grid.cols
    length = rows + cols - 2
    codes = np.ones((math.comb(length, rows - 1), length), dtype=np.int64)
    for i, norths in enumerate(itertools.combinations(range(length), rows - 1)):
        codes[i, list(norths)] = 0
    r = np.cumsum(codes == 0, axis=1)  # position after each move
    c = np.cumsum(codes == 1, axis=1)
    r_from, c_from = r - (codes == 0), c - (codes == 1)
    north = grid.edge_costs.get("N", np.full((len(grid.objectives), rows, cols), np.nan))
    west = grid.edge_costs.get("W", np.full((len(grid.objectives), rows, cols), np.nan))
    step = np.where(codes == 0, north[:, r_from, c_from], west[:, r_from, c_from])  # (K, P, L)
    feasible = ~np.isnan(step).any(axis=(0, 2)) & ~grid.blocked[r, c].any(axis=1)
    return codes[feasible], step.sum(axis=2).T[feasible]


def vector(grid: Grid, path) -> tuple[float, ...]:
    return tuple(path.costs[name] for name in grid.objectives)


@settings(derandomize=True, deadline=None, max_examples=40)
@given(rows=st.integers(1, 7), cols=st.integers(2, 7), n_objectives=st.integers(1, 3),
       seed=st.integers(0, 10_000), high=st.sampled_from([2, 9]),
       block=st.sampled_from([0.0, 0.2]))
def test_monotone_front_equals_brute_force(rows: int, cols: int, n_objectives: int, seed: int,
                                           high: int, block: float) -> None:
    grid = random_grid(rows, cols, n_objectives, seed, high=high, block=block)
    expected = brute_force_front(*monotone_paths(grid))
    if not expected:
        with pytest.raises(UnreachableError):
            pareto_front(grid)
        return
    front = pareto_front(grid)
    # Exact: whole-number sums (see NAMES), the brute force's and fsum's alike.
    assert {vector(grid, p): codes_of(p.nodes, grid.cols) for p in front} == expected
    assert [vector(grid, p) for p in front] == sorted(expected)
    assert all(p.scalar == sum(p.costs.values()) for p in front)


@pytest.mark.parametrize(("side", "n_objectives", "seed", "high"),
                         [(10, 2, 0, 9), (10, 2, 1, 9), (8, 3, 2, 9), (7, 3, 3, 1), (7, 3, 4, 1)])
def test_monotone_front_equals_brute_force_on_larger_grids(side: int, n_objectives: int,
                                                          seed: int, high: int) -> None:
    grid = random_grid(side, side, n_objectives, seed, high=high)  # high=1: many equal vectors
    expected = brute_force_front(*monotone_paths(grid))  # 10 x 10: C(18, 9) = 48620 paths
    front = pareto_front(grid)
    # Exact: whole-number sums (see NAMES).
    assert {vector(grid, p): codes_of(p.nodes, grid.cols) for p in front} == expected
    assert len(front) > 3


def simple_paths(grid: Grid, moves: str, start: int, goal: int) -> tuple[np.ndarray, np.ndarray]:
    """Every simple path (networkx) in lexicographic order of codes, with its cost vector."""
    graph = nx.DiGraph()
    for direction in Grid.directions(moves):
        costs = grid.edge_costs.get(direction)
        dr, dc = DIRECTIONS[direction]
        for r, c in itertools.product(range(grid.rows), range(grid.cols)):
            if costs is not None and not np.isnan(costs[0, r, c]):
                u, v = grid.node_id(r, c), grid.node_id(r + dr, c + dc)
                if not (grid.is_blocked(u) or grid.is_blocked(v)):
                    graph.add_edge(u, v, cost=tuple(costs[:, r, c].tolist()))
    paths = []
    if start in graph and goal in graph:
        for nodes in nx.all_simple_paths(graph, start, goal):
            total = np.sum([graph.edges[e]["cost"] for e in itertools.pairwise(nodes)], axis=0)
            paths.append((codes_of(nodes, grid.cols), tuple(total.tolist())))
    paths.sort()
    width = max((len(p) for p, _ in paths), default=0)
    # Pad to a rectangle; 99 is no direction (no complete path is a prefix of another).
    codes = np.array([p + (99,) * (width - len(p)) for p, _ in paths]).reshape(len(paths), width)
    costs = np.array([v for _, v in paths]).reshape(len(paths), len(grid.objectives))
    return codes, costs


@settings(derandomize=True, deadline=None, max_examples=30)
@given(rows=st.integers(2, 3), cols=st.integers(2, 3), moves=st.sampled_from(["4", "8"]),
       n_objectives=st.integers(1, 3), seed=st.integers(0, 10_000), low=st.sampled_from([0, 1]),
       ends=st.permutations(range(1, 10)))
def test_label_setting_front_equals_brute_force_over_simple_paths(
        rows: int, cols: int, moves: str, n_objectives: int, seed: int, low: int,
        ends: list[int]) -> None:
    grid = random_grid(rows, cols, n_objectives, seed, moves=moves, low=low, high=low + 2)
    start, goal = [e for e in ends if e <= rows * cols][:2]
    expected = {v: tuple(c for c in p if c != 99)
                for v, p in brute_force_front(*simple_paths(grid, moves, start, goal)).items()}
    if not expected:
        with pytest.raises(UnreachableError):
            pareto_front(grid, start=start, goal=goal, moves=moves)
        return
    front = pareto_front(grid, start=start, goal=goal, moves=moves)
    got = {vector(grid, p): codes_of(p.nodes, grid.cols) for p in front}
    assert got.keys() == expected.keys()  # exact: whole-number sums (see NAMES)
    for path in front:
        assert len(set(path.nodes)) == len(path.nodes)
        assert path.nodes[0] == start
        assert path.nodes[-1] == goal
    if all(grid.edge_costs[d][:, ~np.isnan(grid.edge_costs[d][0])].sum(axis=0).all()
           for d in grid.edge_costs):
        assert got == expected  # no all-zero edge: the lexicographically first representative


def test_a_single_objective_front_is_the_optimum() -> None:
    grid = random_grid(6, 6, 1, seed=4, high=2)
    front = pareto_front(grid)
    best = solve(grid, "distance")
    assert best.tie_count > 1  # several optima share one vector: one representative
    assert len(front) == 1
    assert front[0].nodes == best.path.nodes  # both the lexicographically first optimum


def test_solve_pareto_returns_the_front_and_the_combined_optimum() -> None:
    grid = Grid.random(8, 8, seed=9)
    solution = solve(grid, "pareto")
    assert solution.method == "pareto-labels"
    assert solution.objective == "pareto"
    # Exact: the same front, paths made by the same make_path with the same unit weights, and
    # whole-number totals (see NAMES).
    assert solution.pareto == pareto_front(grid)
    combined = solve(grid, "combined")
    assert solution.path == combined.path
    assert solution.tie_count == combined.tie_count
    assert vector(grid, solution.path) in {vector(grid, p) for p in solution.pareto}


def test_too_many_labels_is_named() -> None:
    grid = Grid.random(12, 12, NAMES)
    with pytest.raises(PlannerError, match=r"^max_labels: the Pareto search holds more than 50 "
                                           r"labels; "):
        pareto_front(grid, max_labels=50)
    with pytest.raises(PlannerError, match=r"^max_labels: the Pareto search holds more than 50 "):
        pareto_front(Grid.random(5, 5, NAMES, moves="4"), moves="4", max_labels=50)
    with pytest.raises(PlannerError, match=r"^max_labels: must be an integer >= 1, got 0$"):
        pareto_front(grid, max_labels=0)


def test_label_setting_keeps_the_lexicographically_first_of_equal_vectors() -> None:
    # W then N is settled first (its first edge is cheaper), N then W ties it and comes first.
    edges = {(1, 3): {"time": 2}, (3, 4): {"time": 1}, (1, 2): {"time": 1}, (2, 4): {"time": 2},
             (2, 1): {"time": 1}, (3, 1): {"time": 1}, (4, 2): {"time": 1}, (4, 3): {"time": 1}}
    front = pareto_front(Grid.from_edges(2, 2, edges), moves="4")
    assert [(p.moves, p.costs) for p in front] == [("NW", {"time": 3.0})]  # exact: fsum of 2, 1
