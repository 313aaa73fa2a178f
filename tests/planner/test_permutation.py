"""The paper's permutation method: distinct arrangements, every path costed, the guard."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import Grid, TooManyPathsError, UnreachableError, arrangements, permutation, solve

ALL_ONES = {"distance": 1, "time": 1}
# Totals compare exactly throughout: every grid here has whole-number weights, whose float sums
# are exact in any order (every partial sum is a whole number far below 2**53), and Path totals
# are math.fsum of the grid's own weights whichever solver found the path (planner.paths).


def uniform_grid(rows: int, cols: int, blocked: tuple[int, ...] = ()) -> Grid:
    ones = np.ones((rows, cols))
    return Grid.from_arrays(rows, cols, {"distance": {"N": ones, "W": ones},
                                         "time": {"N": ones, "W": ones}}, blocked=blocked)


def brute_force(grid: Grid, objective: str) -> tuple[float, list[str]]:
    """Cheapest total and every cheapest move string, over all 2**L move strings."""
    rows, cols = grid.rows, grid.cols
    totals = {}
    for moves in itertools.product("NW", repeat=rows + cols - 2):
        if moves.count("N") != rows - 1:
            continue
        node, total = 1, 0.0
        for move in moves:
            following = node + (cols if move == "N" else 1)
            cost = grid.edge_cost(node, following)
            total += sum(cost.values()) if objective == "combined" else cost[objective]
            node = following
        totals["".join(moves)] = total
    best = min(totals.values())
    return best, sorted(m for m, t in totals.items() if t == best)  # exact: whole numbers


# ----------------------------------------------------------------------------- arrangements

def test_the_papers_multiset_has_twenty_distinct_arrangements_in_order() -> None:
    listed = list(arrangements(3, 3))
    assert len(listed) == 20 == math.comb(6, 3)
    assert listed == sorted(listed)
    assert len(set(listed)) == 20
    # The naive way the paper describes: permute {n,n,n,w,w,w} and drop the duplicates.
    assert set(listed) == {"".join(p) for p in itertools.permutations("NNNWWW")}
    assert listed[0] == "NNNWWW"
    assert listed[-1] == "WWWNNN"


@pytest.mark.parametrize(("n_north", "n_west", "expected"), [
    (0, 0, [""]), (2, 0, ["NN"]), (0, 3, ["WWW"]), (1, 2, ["NWW", "WNW", "WWN"]),
])
def test_arrangements_of_degenerate_multisets(n_north: int, n_west: int, expected: list) -> None:
    assert list(arrangements(n_north, n_west)) == expected


def test_arrangements_reject_negative_counts() -> None:
    with pytest.raises(ValueError, match=r"^n_west: must be an integer >= 0, got -1$"):
        list(arrangements(2, -1))


# ----------------------------------------------------------------------------- the paper's case

@pytest.mark.parametrize("seed", [0, 1, 2, 3])
@pytest.mark.parametrize("objective", ["distance", "time", "combined"])
def test_paper_4x4_examines_20_paths_and_finds_the_brute_force_optimum(seed: int,
                                                                      objective: str) -> None:
    grid = Grid.random(4, 4, seed=seed)
    solution = solve(grid, objective, "permutation", tie_cap=20)
    best, optimal_moves = brute_force(grid, objective)
    assert solution.paths_examined == 20
    assert solution.method == "permutation"
    assert solution.path.scalar == best  # exact: whole-number sums
    assert [p.moves for p in solution.ties] == optimal_moves
    assert solution.tie_count == len(optimal_moves)
    assert solution.path.nodes[0] == 1
    assert solution.path.nodes[-1] == 16


def test_uniform_weights_make_every_path_a_tie_and_the_list_is_capped() -> None:
    solution = solve(uniform_grid(4, 4), "combined", "permutation")
    assert solution.tie_count == 20
    assert len(solution.ties) == 16
    assert solution.ties_capped
    assert [p.moves for p in solution.ties] == list(arrangements(3, 3))[:16]
    # Exact: fsum of whole numbers.
    assert all(p.scalar == 12 and p.costs == {"distance": 6, "time": 6} for p in solution.ties)
    everything = solve(uniform_grid(4, 4), "combined", "permutation", tie_cap=25)
    assert len(everything.ties) == 20
    assert not everything.ties_capped


def test_one_cheap_corridor_is_the_unique_optimum() -> None:
    north, west = np.full((4, 4), 5.0), np.full((4, 4), 5.0)
    west[0, :] = 1.0      # along the south row ...
    north[:, 3] = 1.0     # ... then up the west column: WWWNNN
    grid = Grid.from_arrays(4, 4, {"time": {"N": north, "W": west}})
    solution = solve(grid, "time", "permutation")
    assert solution.path.moves == "WWWNNN"
    assert solution.path.nodes == (1, 2, 3, 4, 8, 12, 16)
    assert solution.path.costs == {"time": 6.0}  # exact: fsum of whole numbers
    assert solution.tie_count == 1
    assert solution.ties == (solution.path,)  # exact: path is ties[0], the same object


def test_a_window_examines_exactly_its_binomial_count_of_paths() -> None:
    grid = Grid.random(7, 9, seed=5)
    start, goal = grid.node_id(1, 2), grid.node_id(5, 7)
    solution = solve(grid, "distance", "permutation", start=start, goal=goal)
    assert solution.paths_examined == math.comb(4 + 5, 4)
    assert solution.path.nodes[0] == start
    assert solution.path.nodes[-1] == goal
    exact = solve(grid, "distance", "dp", start=start, goal=goal)
    assert solution.path == exact.path  # exact: make_path's totals do not depend on the solver
    assert solution.tie_count == exact.tie_count


def test_paths_through_blocked_nodes_are_still_examined() -> None:
    grid = uniform_grid(4, 4, blocked=(6, 7, 10, 11))
    solution = solve(grid, "combined", "permutation", tie_cap=20)
    assert solution.paths_examined == 20
    # Only the paths that skirt the blocked 2 x 2 centre remain: along the rims.
    assert {p.moves for p in solution.ties} == {"NNNWWW", "WWWNNN"}
    assert solution.tie_count == 2


def test_every_path_blocked_is_unreachable() -> None:
    with pytest.raises(UnreachableError,
                       match=r"^goal: node 16 is unreachable from start node 1 with moves 'NW'$"):
        solve(uniform_grid(4, 4, blocked=(4, 7, 10, 13)), "combined", "permutation")


def test_small_blocks_give_the_same_answer_as_one_block(monkeypatch: pytest.MonkeyPatch) -> None:
    grid = Grid.random(6, 7, seed=11, low=1, high=3)
    monkeypatch.setattr(permutation, "SMALL_TABLE_ENTRIES", 0)  # the trees, in blocks
    whole = solve(grid, "combined", "permutation", tie_cap=50)
    monkeypatch.setattr(permutation, "BLOCK_LEAVES", 7)
    blocked = solve(grid, "combined", "permutation", tie_cap=50)
    assert blocked == whole  # exact: whole-number sums, and the same make_path for both
    assert blocked.paths_examined == math.comb(11, 5)
    assert blocked.tie_count == solve(grid, "combined", "dp").tie_count


# ----------------------------------------------------------------------------- small windows

# Weights that stress the float sums: ties among whole numbers, sums that round, signed zeros,
# and inf (an edge that cannot be travelled).
WEIGHTS = st.sampled_from([0.0, -0.0, 1.0, 2.0, 3.0, 0.1, 0.2, 0.3, 1e-9, 0.7, math.inf])


def optimum(north: np.ndarray, west: np.ndarray, tie_cap: int, table_entries: int) -> object:
    """The permutation method with windows of up to ``table_entries`` costed from a table."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(permutation, "SMALL_TABLE_ENTRIES", table_entries)
        return permutation.optimum(north, west, tie_cap, 10**9)


@settings(derandomize=True, deadline=None, max_examples=60)
@given(rows=st.integers(1, 9), cols=st.integers(1, 9), tie_cap=st.integers(1, 40),
       data=st.data())
def test_small_windows_table_gives_what_the_trees_give(rows: int, cols: int, tie_cap: int,
                                                       data: st.DataObject) -> None:
    values = data.draw(st.lists(WEIGHTS, min_size=2 * rows * cols, max_size=2 * rows * cols))
    north, west = np.array(values).reshape(2, rows, cols)
    assert permutation.path_count(rows - 1, cols - 1) * (rows + cols - 2) <= (
        permutation.SMALL_TABLE_ENTRIES)
    table = optimum(north, west, tie_cap, permutation.SMALL_TABLE_ENTRIES)
    trees = optimum(north, west, tie_cap, 0)
    # Exact: planner.permutation's table adds in the order the trees add, bit for bit.
    assert table == trees
    assert math.copysign(1.0, table.value) == math.copysign(1.0, trees.value)


def test_a_window_past_the_table_size_gives_the_same_from_a_table() -> None:
    grid = Grid.random(10, 10, seed=3)
    north, west = grid.scalar_costs("N", np.ones(2)), grid.scalar_costs("W", np.ones(2))
    assert permutation.path_count(9, 9) * 18 > permutation.SMALL_TABLE_ENTRIES  # the trees
    trees = optimum(north, west, 16, permutation.SMALL_TABLE_ENTRIES)
    assert optimum(north, west, 16, 10**7) == trees  # exact: the same sums in the same order
    assert trees.paths_examined == math.comb(18, 9)


@pytest.mark.parametrize(("rows", "cols"), [(4, 4), (2, 7), (6, 3), (1, 5), (5, 1)])
def test_small_windows_cost_every_arrangement_like_brute_force(rows: int, cols: int) -> None:
    rng = np.random.default_rng(rows * 10 + cols)
    north, west = rng.integers(1, 4, size=(2, rows, cols)).astype(float)
    totals = {}
    for moves in arrangements(rows - 1, cols - 1):
        r = c = 0
        total = 0.0
        for move in moves:
            total += north[r, c] if move == "N" else west[r, c]
            r, c = (r + 1, c) if move == "N" else (r, c + 1)
        totals[moves] = total
    best = min(totals.values())
    tied = [m for m, t in totals.items() if t == best]  # arrangements come in listing order
    found = permutation.optimum(north, west, 1000, 10**9)
    assert found.value == best  # exact: whole numbers (see ALL_ONES)
    assert found.count == len(tied)
    assert ["".join("NW"[code] for code in codes) for codes in found.first] == tied
    assert found.paths_examined == len(totals)


# ----------------------------------------------------------------------------- the guard

def test_the_guard_refuses_too_many_paths_stating_the_count_and_suggesting_dp() -> None:
    grid = Grid.random(15, 15)
    with pytest.raises(TooManyPathsError) as caught:
        solve(grid, "combined", "permutation")
    assert caught.value.count == 40_116_600 == math.comb(28, 14)
    assert caught.value.limit == 5_000_000
    assert str(caught.value) == (
        "method: the permutation method would examine 40116600 paths (C(28, 14) = 28! / (14! 14!)),"
        " more than max_permutation_paths = 5000000; use method=\"dp\", which finds the same "
        "optimum exactly in linear time, or raise max_permutation_paths"
    )


def test_the_guard_limit_is_inclusive_and_configurable() -> None:
    grid = Grid.random(6, 6)  # C(10, 5) = 252 paths
    with pytest.raises(TooManyPathsError, match=r"would examine 252 paths"):
        solve(grid, "combined", "permutation", max_permutation_paths=251)
    assert solve(grid, "combined", "permutation", max_permutation_paths=252).paths_examined == 252
