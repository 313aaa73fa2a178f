"""permutation == DP == Dijkstra == brute force == networkx, ties and their exact count, and an
exact message for every bad argument of solve()."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import (
    DIRECTION_ORDER,
    DIRECTIONS,
    MOVE_SETS,
    Grid,
    GridError,
    PlannerError,
    UnreachableError,
    lattice,
    solve,
)

from .conftest import RawEdges, codes_of

NAMES = ("distance", "time", "fuel")
# Totals compare exactly where the weights are whole numbers (raw_grids draws integers) and the
# objective weighs them by 1, 0.5 or 2: every term and partial sum is then a small binary
# fraction, exact in float64 in any order, and Path totals are math.fsum, exactly rounded
# (planner.paths). Where sums round (the tenths below) the code promises fsum's bits.


@dataclass(frozen=True)
class RawGrid(RawEdges):
    """A raw grid (:class:`RawEdges`): rows x cols nodes."""

    lattice = Grid
    rows: int
    cols: int

    @property
    def shape(self) -> tuple[int, int]:
        return self.rows, self.cols

    def moves_of(self, nodes: list[int]) -> tuple[int, ...]:
        """A node sequence as direction codes (the planner's listing order)."""
        return codes_of(nodes, self.cols)


@st.composite
def raw_grids(draw: st.DrawFn, moves: str, max_side: int = 7, min_weight: int = 0) -> RawGrid:
    rows = draw(st.integers(1, max_side))
    cols = draw(st.integers(2 if rows == 1 else 1, max_side))
    objectives = NAMES[: draw(st.integers(1, 3))]
    absent = draw(st.sampled_from([0.0, 0.1, 0.3]))
    block = draw(st.sampled_from([0.0, 0.1, 0.25]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    edges = {}
    for r, c in itertools.product(range(rows), range(cols)):
        for direction in MOVE_SETS[moves]:
            dr, dc = DIRECTIONS[direction]
            if 0 <= r + dr < rows and 0 <= c + dc < cols and rng.random() >= absent:
                edges[r * cols + c + 1, (r + dr) * cols + c + dc + 1] = {
                    name: int(rng.integers(min_weight, 10)) for name in objectives}
    if not edges:
        edges[1, 2 if cols > 1 else 1 + cols] = dict.fromkeys(objectives, 1)
    n = rows * cols
    blocked = tuple(int(i) for i in np.flatnonzero(rng.random(n) < block) + 1 if i not in (1, n))
    return RawGrid(edges, blocked, objectives, moves, rows=rows, cols=cols)


def objectives_for(raw: RawGrid) -> list[object]:
    return ["combined", *raw.objectives, {raw.objectives[0]: 0.5, raw.objectives[-1]: 2}]


def brute_force_monotone(raw: RawGrid, objective: object) -> tuple[float, list[tuple[int, ...]]]:
    """(optimum, every optimal path as codes, sorted) over every monotone move string."""
    totals = {}
    for codes in itertools.product((0, 1), repeat=raw.rows + raw.cols - 2):
        if codes.count(0) != raw.rows - 1:
            continue
        node, total = 1, 0.0
        for code in codes:
            following = node + (raw.cols if code == 0 else 1)
            cost = raw.edges.get((node, following))
            if cost is None or following in raw.blocked:
                total = math.inf
                break
            total += raw.weight(cost, objective)
            node = following
        totals[codes] = total
    best = min(totals.values())
    # Exact: sums of binary fractions (see NAMES).
    return best, sorted(c for c, t in totals.items() if t == best and math.isfinite(t))


def tie_codes(raw: RawGrid, solution_paths: tuple) -> list[tuple[int, ...]]:
    return [raw.moves_of(list(p.nodes)) for p in solution_paths]


# ----------------------------------------------------------------------------- NW: all agree

@settings(derandomize=True, deadline=None, max_examples=60)
@given(raw=raw_grids("NW"))
def test_permutation_dp_dijkstra_and_brute_force_agree_on_monotone_grids(raw: RawGrid) -> None:
    grid = raw.grid()
    for objective in objectives_for(raw):
        best, optimal = brute_force_monotone(raw, objective)
        if not math.isfinite(best):
            for method in ("permutation", "dp", "dijkstra"):
                with pytest.raises(UnreachableError):
                    solve(grid, objective, method)
            continue
        answers = {method: solve(grid, objective, method, tie_cap=5)
                   for method in ("permutation", "dp", "dijkstra")}
        for method, solution in answers.items():
            assert solution.path.scalar == best, method  # exact: see NAMES
            assert solution.tie_count == len(optimal), method
            assert tie_codes(raw, solution.ties) == optimal[:5], method
            assert solution.ties_capped == (len(optimal) > 5)
        # Exact: make_path's totals come from the grid's weights, not from the solver.
        assert answers["dp"].ties == answers["permutation"].ties == answers["dijkstra"].ties


@settings(derandomize=True, deadline=None, max_examples=40)
@given(raw=raw_grids("NW", min_weight=1))
def test_monotone_optimum_and_ties_match_networkx(raw: RawGrid) -> None:
    grid = raw.grid()
    graph = raw.digraph("combined")
    n = raw.rows * raw.cols
    if not nx.has_path(graph, 1, n):
        return
    expected = sorted(raw.moves_of(p) for p in nx.all_shortest_paths(graph, 1, n, weight="weight"))
    solution = solve(grid, "combined", tie_cap=1000)
    assert solution.path.scalar == nx.dijkstra_path_length(graph, 1, n)  # exact: whole numbers
    assert solution.tie_count == len(expected)
    assert tie_codes(raw, solution.ties) == expected


# ----------------------------------------------------------------------------- 4 and 8 moves

@settings(derandomize=True, deadline=None, max_examples=80)
@given(raw=st.sampled_from(["4", "8"]).flatmap(lambda m: raw_grids(m, max_side=6, min_weight=1)),
       data=st.data())
def test_dijkstra_matches_networkx_on_4_and_8_moves(raw: RawGrid, data: st.DataObject) -> None:
    grid = raw.grid()
    free = [i for i in range(1, raw.rows * raw.cols + 1) if i not in raw.blocked]
    start, goal = data.draw(st.permutations(free))[:2]
    for objective in objectives_for(raw):
        graph = raw.digraph(objective)
        if not nx.has_path(graph, start, goal):
            with pytest.raises(UnreachableError, match=rf"^goal: node {goal} is unreachable "):
                solve(grid, objective, start=start, goal=goal, moves=raw.moves)
            continue
        solution = solve(grid, objective, start=start, goal=goal, moves=raw.moves, tie_cap=8)
        assert solution.method == "dijkstra"
        assert solution.path.nodes[0] == start
        assert solution.path.nodes[-1] == goal
        assert solution.path.scalar == pytest.approx(
            nx.dijkstra_path_length(graph, start, goal), rel=1e-12)
        if isinstance(objective, dict):
            continue  # float totals: networkx compares them exactly, the planner with a tolerance
        expected = sorted(raw.moves_of(p)
                          for p in nx.all_shortest_paths(graph, start, goal, weight="weight"))
        assert solution.tie_count == len(expected)
        assert tie_codes(raw, solution.ties) == expected[:8]


@settings(derandomize=True, deadline=None, max_examples=30)
@given(raw=raw_grids("4", max_side=3, min_weight=0))
def test_zero_cost_edges_give_finite_simple_optimal_ties(raw: RawGrid) -> None:
    """With zero-cost edges (possible zero-cost loops) the tie set is every optimal path whose
    zero-cost moves go one move further from the start: finite, simple, optimal, and holding a
    path with the fewest moves among the optimal ones."""
    grid = raw.grid()
    graph = raw.digraph("combined")
    n = raw.rows * raw.cols
    if not nx.has_path(graph, 1, n):
        return
    best = nx.dijkstra_path_length(graph, 1, n)
    optimal = [p for p in nx.all_simple_paths(graph, 1, n)  # exact: integer weights
               if nx.path_weight(graph, p, "weight") == best]
    solution = solve(grid, "combined", moves="4", tie_cap=10_000)
    assert 1 <= solution.tie_count == len(solution.ties) <= len(optimal)
    for path in solution.ties:
        assert len(set(path.nodes)) == len(path.nodes)
        assert list(path.nodes) in optimal
    assert min(len(p.nodes) for p in solution.ties) == min(len(p) for p in optimal)


def test_zero_cost_edges_survive_the_sparse_matrix() -> None:
    # The only way north costs nothing; scipy's csgraph must see those explicit zeros as edges.
    edges = {(1, 3): {"time": 0}, (3, 5): {"time": 0}, (1, 2): {"time": 0}, (2, 4): {"time": 0},
             (4, 3): {"time": 0}, (3, 4): {"time": 0}, (4, 6): {"time": 0}, (5, 6): {"time": 0}}
    grid = Grid.from_edges(3, 2, edges)
    solution = solve(grid, "time", moves="4")
    assert solution.path.scalar == 0.0  # exact: fsum of zeros
    # Simple, loop-free ties; W then E along row 1 is a zero-cost detour and is excluded.
    assert sorted(p.moves for p in solution.ties) == sorted(
        ["NNW", "NWN", "WNN"])
    assert solution.tie_count == 3


# ----------------------------------------------------------------------------- known answers

def test_combined_objective_can_tie_a_distance_path_and_a_time_path() -> None:
    """The paper's Figure 5: same combined total, one path shorter, the other quicker."""
    edges = {
        (1, 2): {"distance": 1, "time": 5}, (2, 4): {"distance": 1, "time": 5},   # W then N
        (1, 3): {"distance": 5, "time": 1}, (3, 4): {"distance": 5, "time": 1},   # N then W
    }
    grid = Grid.from_edges(2, 2, edges)
    solution = solve(grid, "combined")
    assert [p.moves for p in solution.ties] == ["NW", "WN"]
    # Exact: fsum of whole numbers.
    assert [p.costs for p in solution.ties] == [{"distance": 10, "time": 2},
                                                {"distance": 2, "time": 10}]
    assert solution.tie_count == 2
    assert solution.path.scalar == 12
    assert solve(grid, "distance").path.moves == "WN"
    assert solve(grid, "time").path.moves == "NW"
    assert solve(grid, {"distance": 1, "time": 0.5}).path.moves == "WN"


def test_diagonal_moves_are_written_in_brackets() -> None:
    grid = Grid.from_edges(2, 3, {(1, 5): {"time": 1}, (5, 6): {"time": 1},
                                  (1, 2): {"time": 5}, (2, 3): {"time": 5}, (3, 6): {"time": 5}})
    solution = solve(grid, "time", moves="8")
    assert solution.path.moves == "[NW]W"
    assert solution.path.nodes == (1, 5, 6)


@pytest.mark.parametrize(("side", "dtype"), [(12, "float"), (30, "uint64"), (60, "object")])
@pytest.mark.parametrize("method", ["dp", "dijkstra"])
def test_uniform_grids_count_every_monotone_path_exactly(side: int, dtype: str,
                                                         method: str) -> None:
    ones = np.ones((side, side))
    arrays = {"time": dict.fromkeys(("N", "W", "S", "E"), ones)}
    grid = Grid.from_arrays(side, side, arrays)
    moves = "NW" if method == "dp" else "4"
    solution = solve(grid, "time", method, moves=moves, tie_cap=3)
    assert type(solution.tie_count) is int
    assert solution.tie_count == math.comb(2 * side - 2, side - 1)
    assert [p.moves for p in solution.ties] == [
        "N" * (side - 1) + "W" * (side - 1),
        "N" * (side - 2) + "WNW" + "W" * (side - 3),
        "N" * (side - 2) + "WWNW" + "W" * (side - 4),
    ]
    assert solution.ties_capped


# ----------------------------------------------------------------------------- the DP's counts

def monotone_window(grid: Grid, objective: object) -> tuple[np.ndarray, np.ndarray]:
    """(north, west) scalar costs of the whole grid as a monotone window, start to goal."""
    names = grid.objectives
    if objective == "combined":
        weights = np.ones(len(names))
    elif isinstance(objective, dict):
        weights = np.array([objective.get(name, 0.0) for name in names], dtype=float)
    else:
        weights = np.array([name == objective for name in names], dtype=float)
    return (grid.scalar_costs("N", weights, slice(0, grid.rows - 1)),
            grid.scalar_costs("W", weights, slice(None), slice(0, grid.cols - 1)))


@settings(derandomize=True, deadline=None, max_examples=60)
@given(raw=raw_grids("NW", max_side=9))
def test_band_count_equals_the_whole_lattice_count(raw: RawGrid) -> None:
    """Walking only the nodes on an optimal path gives the count, the tight moves and the tied
    paths that the sweeps of the whole lattice give, and gives up just past its node budget."""
    grid = raw.grid()
    goal = raw.rows * raw.cols - 1
    for objective in objectives_for(raw):
        north, west = monotone_window(grid, objective)
        cost = lattice.monotone_costs(north, west)
        if not np.isfinite(cost[-1, -1]):
            continue
        count, moves = lattice.count_on_lattice(cost, north, west)
        band = lattice.count_on_band(cost, north, west, max_nodes=raw.rows * raw.cols)
        assert band is not None
        assert band[0] == count
        assert [band[1].get(node, 0) for node in range(goal + 1)] == list(moves)
        assert (lattice.lexicographic_paths(band[1], raw.cols, goal, 7)
                == lattice.lexicographic_paths(moves, raw.cols, goal, 7))
        band_nodes = len(band[1]) + 1  # the goal has no moves
        assert lattice.count_on_band(cost, north, west, max_nodes=band_nodes) == band
        assert lattice.count_on_band(cost, north, west, max_nodes=band_nodes - 1) is None


def test_band_count_is_exact_past_2_to_the_64() -> None:
    side = 60
    ones = np.ones((side, side))
    grid = Grid.from_arrays(side, side, {"time": {"N": ones, "W": ones}})
    north, west = monotone_window(grid, "time")
    cost = lattice.monotone_costs(north, west)
    count, moves = lattice.count_on_band(cost, north, west, max_nodes=side * side)
    assert type(count) is int
    assert count == math.comb(2 * side - 2, side - 1) > 2**64
    assert len(moves) == side * side - 1  # every node but the goal lies on an optimal path


@pytest.mark.parametrize("objective", ["distance", "combined", {"distance": 0.3, "time": 0.7}])
def test_dp_on_a_large_grid_matches_dijkstra_with_the_band_or_the_whole_lattice(
        objective: object, monkeypatch: pytest.MonkeyPatch) -> None:
    """Weights 1 or 2 on a 150 x 150 grid: up to 3.8e17 tied optima (past 2**53) on a band of a
    few hundred nodes. The band and the sweeps of the whole lattice (forced by a zero band
    budget) give the same solution as Dijkstra's."""
    grid = Grid.random(150, 150, seed=7, high=2)
    north, west = monotone_window(grid, objective)
    counted = lattice.count_on_band(lattice.monotone_costs(north, west), north, west,
                                    lattice.band_budget(150, 150))
    assert counted is not None  # solve() takes the band
    on_band = solve(grid, objective, "dp")
    by_dijkstra = solve(grid, objective, "dijkstra")
    monkeypatch.setattr(lattice, "band_budget", lambda rows, cols: 0)
    on_lattice = solve(grid, objective, "dp")
    assert on_band.tie_count == counted[0] > 16
    for solution in (by_dijkstra, on_lattice):
        assert solution.tie_count == on_band.tie_count
        assert solution.ties == on_band.ties  # exact: make_path's totals ignore the solver
        assert solution.ties_capped


@settings(derandomize=True, deadline=None, max_examples=40)
@given(raw=raw_grids("8", max_side=5, min_weight=1), tenths=st.booleans())
def test_path_totals_are_exactly_rounded_sums_of_the_grid_weights(raw: RawGrid,
                                                                  tenths: bool) -> None:
    """Each objective's total is math.fsum of the edge weights along the nodes, and the moves
    spell the node steps, for whole and for fractional weights."""
    edges = raw.edges
    if tenths:  # not binary fractions: float sums of them round, fsum's exactly
        edges = {key: {name: value / 10 for name, value in cost.items()}
                 for key, cost in edges.items()}
    grid = Grid.from_edges(raw.rows, raw.cols, edges, blocked=raw.blocked)
    if not nx.has_path(raw.digraph("combined"), 1, raw.rows * raw.cols):
        return
    for path in solve(grid, "combined", moves="8", tie_cap=4).ties:
        steps = list(itertools.pairwise(path.nodes))
        # Exact: Path.costs are documented as math.fsum of the edge weights, and scalar as
        # fsum of the weights (here 1.0) times them.
        for name in raw.objectives:
            assert path.costs[name] == math.fsum(edges[step][name] for step in steps)
        assert path.scalar == math.fsum(path.costs.values())
        tokens = [DIRECTION_ORDER[code] for code in raw.moves_of(list(path.nodes))]
        assert path.moves == "".join(t if len(t) == 1 else f"[{t}]" for t in tokens)


def test_start_and_goal_anywhere_with_4_moves() -> None:
    grid = Grid.random(5, 5, moves="4", seed=3)
    there = solve(grid, "distance", start=19, goal=2, moves="4")
    assert there.path.nodes[0] == 19
    assert there.path.nodes[-1] == 2


# ----------------------------------------------------------------------------- bad arguments

@pytest.mark.parametrize(("kwargs", "error", "message"), [
    ({"start": 5, "goal": 5}, PlannerError,
     r"^goal: equals start \(node 5\); a path needs two different nodes$"),
    ({"start": 0}, PlannerError,
     r"^start: must be a node id of the 4 x 4 grid \(1\.\.16\), got 0$"),
    ({"goal": 17}, PlannerError,
     r"^goal: must be a node id of the 4 x 4 grid \(1\.\.16\), got 17$"),
    ({"goal": "16"}, PlannerError, r"^goal: must be a node id .* got '16'$"),
    ({"start": True}, PlannerError, r"^start: must be a node id .* got True$"),
    ({"start": 6, "goal": 3}, PlannerError,
     r"^goal: node 3 is not north-west of start node 6 \(row and column at least the start's\); "
     r"moves 'NW' only go north and west, use moves '4' or '8'$"),
    ({"objective": "cost"}, PlannerError,
     r"^objective: unknown objective 'cost'; expected one of 'distance', 'time', 'combined', "
     r"'pareto' or a mapping \{objective: weight\}$"),
    ({"objective": {"fuel": 1}}, PlannerError,
     r"^objective\.fuel: unknown objective; expected one of 'distance', 'time'$"),
    ({"objective": {"time": -1}}, PlannerError,
     r"^objective\.time: weight must be finite and >= 0, got -1$"),
    ({"objective": {"time": math.nan}}, PlannerError,
     r"^objective\.time: weight must be finite and >= 0, got nan$"),
    ({"objective": {"time": 0, "distance": 0}}, PlannerError,
     r"^objective: weights must not all be zero"),
    ({"objective": 3}, PlannerError,
     r"^objective: must be an objective name or a non-empty mapping"),
    ({"method": "fast"}, PlannerError,
     r"^method: unknown method 'fast'; expected one of 'auto', 'permutation', 'dp', 'dijkstra'$"),
    ({"method": "permutation", "moves": "4"}, PlannerError,
     r"^method: 'permutation' works only with moves 'NW' \(the paper's monotone moves\), got "
     r"moves '4'; use method 'dijkstra' or 'auto'$"),
    ({"method": "dp", "moves": "8"}, PlannerError, r"^method: 'dp' works only with moves 'NW'"),
    ({"moves": "NE"}, PlannerError,
     r"^moves: unknown move set 'NE'; expected one of 'NW', '4', '8'$"),
    ({"tie_cap": 0}, PlannerError, r"^tie_cap: must be an integer >= 1, got 0$"),
    ({"max_permutation_paths": -5}, PlannerError,
     r"^max_permutation_paths: must be an integer >= 1, got -5$"),
])
def test_bad_arguments_are_named(kwargs: dict, error: type, message: str) -> None:
    grid = Grid.random(4, 4, moves="8")
    with pytest.raises(error, match=message):
        solve(grid, **kwargs)


def test_a_blocked_start_or_goal_is_named() -> None:
    grid = Grid.random(4, 4, blocked=(1, 16))
    with pytest.raises(PlannerError, match=r"^start: node 1 is blocked$"):
        solve(grid)
    with pytest.raises(PlannerError, match=r"^goal: node 16 is blocked$"):
        solve(grid, start=2)


def test_an_unreachable_goal_names_start_goal_and_moves() -> None:
    grid = Grid.random(4, 4, moves="4", blocked=(2, 5, 6))
    for method in ("dp", "dijkstra", "permutation"):
        with pytest.raises(UnreachableError, match=r"^goal: node 16 is unreachable from start "
                                                   r"node 1 with moves 'NW'$"):
            solve(grid, method=method)
    with pytest.raises(UnreachableError, match=r"with moves '4'$"):
        solve(grid, moves="4")


@pytest.mark.parametrize("method", ["dp", "dijkstra", "permutation"])
def test_costs_beyond_the_largest_float_are_named_as_such_not_as_unreachable(method) -> None:
    huge = np.full((4, 4), 1e308).tolist()
    grid = Grid.from_arrays(4, 4, {"distance": {"N": huge, "W": huge}})
    overflow = r"^weights: every path from node 1 to node 16 costs more than the largest float"
    with pytest.raises(GridError, match=overflow):
        solve(grid, "distance", method)
    # Paths that do exist but would overflow, beside blocked nodes that cut them all: unreachable.
    cut = Grid.from_arrays(4, 4, {"distance": {"N": huge, "W": huge}}, blocked=(2, 5, 6))
    with pytest.raises(UnreachableError):
        solve(cut, "distance", method)
    # Small weights times huge multipliers overflow the same way.
    small = Grid.random(4, 4, ("distance", "time"), seed=1)
    with pytest.raises(GridError, match=overflow):
        solve(small, {"distance": 1e308, "time": 1e308}, method)


def test_solve_wants_a_grid() -> None:
    with pytest.raises(PlannerError, match=r"^grid: must be a planner\.Grid, got dict$"):
        solve({"rows": 4})
