"""solve_space: the monotone methods agree with Dijkstra, the 3-D Pareto front equals brute force
over every simple path, one layer is exactly the plane's answer, a known answer (a ridge climbed
over), and an exact message for every bad argument."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import (
    GridError,
    PlannerError,
    TooManyPathsError,
    UnreachableError,
    pareto_front,
    solve,
)
from planner.space.grid import SpaceGrid
from planner.space.moves import MOVE_SETS_3D, PLANE_MOVES
from planner.space.solve import solve_space, space_pareto_front

from .test_space_graph import RawLattice, raw_lattices

NAMES = ("distance", "time", "fuel")
# Totals and cost vectors compare exactly: whole-number weights, objectives weighing them by 1,
# 0.5 or 2 (small binary fractions), and Path totals are exactly rounded sums (planner.paths).


def same_answer(a, b) -> bool:
    """Two Solutions give the user the same paths, ties, count and front (what differs between
    methods is the method's name and its work measures)."""
    return (a.path, a.ties, a.tie_count, a.ties_capped, a.pareto, a.objective) == (
        b.path, b.ties, b.tie_count, b.ties_capped, b.pareto, b.objective)


@st.composite
def monotone_lattices(draw: st.DrawFn) -> SpaceGrid:
    shape = tuple(draw(st.integers(1, 5)) for _ in range(3))
    if shape == (1, 1, 1):
        shape = (2, 1, 1)
    n = int(np.prod(shape))
    seed = draw(st.integers(0, 2**32 - 1))
    blocked = [int(i) for i in np.flatnonzero(
        np.random.default_rng(seed).random(n) < draw(st.sampled_from([0.0, 0.1]))) + 1
        if i not in (1, n)]
    return SpaceGrid.random(*shape, NAMES[: draw(st.integers(1, 3))], low=0,
                            high=draw(st.sampled_from([1, 3, 9])), seed=seed, moves="NWU",
                            blocked=blocked)


@settings(derandomize=True, deadline=None, max_examples=60)
@given(grid=monotone_lattices())
def test_permutation_dp_and_dijkstra_give_the_same_answer_on_monotone_lattices(
        grid: SpaceGrid) -> None:
    weighted = {grid.objectives[0]: 0.5, grid.objectives[-1]: 2}
    for objective in ("combined", grid.objectives[-1], weighted):
        answers = []
        for method in ("permutation", "dp", "dijkstra", "auto"):
            try:
                answers.append(solve_space(grid, objective, method, tie_cap=5))
            except UnreachableError as error:
                answers.append(str(error))
        if isinstance(answers[0], str):
            assert answers == [answers[0]] * 4
            continue
        assert [a.method for a in answers] == ["permutation", "dp", "dijkstra", "dp"]
        assert all(same_answer(answers[0], other) for other in answers[1:])


# ----------------------------------------------------------------------------- Pareto front

#: Lattices small enough to list every simple path, per move set.
TINY = {"NWU": 3, "NWUD": 2, "6": 2, "26": 2}


def brute_force_front(raw: RawLattice) -> list[tuple[tuple[float, ...], tuple[int, ...]]]:
    """[(cost vector, lexicographically first path with it)] over the non-dominated vectors,
    sorted by vector: every simple path from voxel 1 to the last, costed from the raw edges."""
    graph = nx.DiGraph()
    graph.add_edges_from((u, v) for u, v in raw.edges
                         if u not in raw.blocked and v not in raw.blocked)
    if not (graph.has_node(1) and graph.has_node(raw.n)):
        return []
    first: dict[tuple[float, ...], tuple[int, ...]] = {}
    for nodes in nx.all_simple_paths(graph, 1, raw.n):
        vector = tuple(float(sum(raw.edges[e][name] for e in itertools.pairwise(nodes)))
                       for name in raw.objectives)
        codes = raw.codes(nodes)
        first[vector] = min(first.get(vector, codes), codes)
    front = [v for v in first if not any(
        all(a <= b for a, b in zip(w, v, strict=True)) and w != v for w in first)]
    return sorted((v, first[v]) for v in front)


@settings(derandomize=True, deadline=None, max_examples=60)
@given(raw=st.sampled_from(list(MOVE_SETS_3D)).flatmap(
    lambda moves: raw_lattices(moves, max_side=TINY[moves], min_objectives=2, full=True)))
def test_the_front_equals_brute_force_over_every_simple_path(raw: RawLattice) -> None:
    """Positive weights (raw_lattices' least is 1): the representative of each vector is the
    lexicographically first path with it."""
    grid = raw.grid()
    expected = brute_force_front(raw)
    if not expected:
        with pytest.raises(UnreachableError, match=r"^goal: node \d+ is unreachable"):
            space_pareto_front(grid, moves=raw.moves)
        return
    front = space_pareto_front(grid, moves=raw.moves)
    got = [(tuple(p.costs[name] for name in grid.objectives), raw.codes(p.nodes)) for p in front]
    assert got == expected  # exact: integer sums
    assert all(p.scalar == sum(p.costs.values()) for p in front)
    solution = solve_space(grid, "pareto", moves=raw.moves)
    assert solution.pareto == front
    assert solution.method == "pareto-labels"
    assert solution.path == solve_space(grid, "combined", moves=raw.moves).path


def test_too_many_labels_is_named() -> None:
    grid = SpaceGrid.random(3, 4, 4, NAMES, moves="6", seed=3)
    with pytest.raises(PlannerError, match=r"^max_labels: the Pareto search holds more than 5 "):
        space_pareto_front(grid, moves="6", max_labels=5)


# ----------------------------------------------------------------------------- one layer

@settings(derandomize=True, deadline=None, max_examples=40)
@given(moves=st.sampled_from(list(MOVE_SETS_3D)), rows=st.integers(1, 5),
       cols=st.integers(2, 5), seed=st.integers(0, 2**32 - 1), data=st.data())
def test_one_layer_is_exactly_the_planes_answer(moves: str, rows: int, cols: int, seed: int,
                                                data: st.DataObject) -> None:
    n = rows * cols
    blocked = [int(i) for i in np.flatnonzero(np.random.default_rng(seed).random(n) < 0.15) + 1
               if i not in (1, n)]
    grid = SpaceGrid.random(1, rows, cols, NAMES[:2], low=0, high=3, seed=seed, moves="26",
                            blocked=blocked)
    flat = grid.plane()
    free = [i for i in range(1, n + 1) if i not in blocked]
    start, goal = data.draw(st.sampled_from([(1, n), *itertools.permutations(free, 2)]))
    methods = ("auto", "dp", "permutation", "dijkstra") if moves == "NWU" else ("auto",
                                                                                "dijkstra")
    for method, objective in itertools.product(methods, ("combined", "time", "pareto")):
        kwargs = {"start": start, "goal": goal, "tie_cap": 4}
        assert outcome(solve_space, grid, objective, method, moves=moves, **kwargs) == outcome(
            solve, flat, objective, method, moves=PLANE_MOVES[moves], **kwargs)
    assert outcome(space_pareto_front, grid, start=start, goal=goal, moves=moves) == outcome(
        pareto_front, flat, start=start, goal=goal, moves=PLANE_MOVES[moves])


def outcome(call, *args, **kwargs) -> object:
    """The answer of ``call``, or the type and field of the error it raised (the messages name
    the move set the caller gave: 'NWU' or 'NW')."""
    try:
        return call(*args, **kwargs)
    except PlannerError as error:
        return type(error), error.field


# ----------------------------------------------------------------------------- known answers

def test_a_ridge_is_climbed_over_where_the_ground_is_blocked() -> None:
    """One row, five columns, two layers; the ground voxel of column 2 is a ridge. The path
    climbs before it and descends after it: climb at column 0 or 1, descend at column 3 or 4,
    four ties of unit cost 6, the first in listing order (W < U < D) "WUWWWD"."""
    grid = SpaceGrid.random(2, 1, 5, ("distance",), low=1, high=1, moves="6", blocked=[3])
    solution = solve_space(grid, "distance", moves="NWUD", start=1, goal=5)
    assert solution.path.scalar == 6.0
    assert solution.tie_count == 4
    assert [p.moves for p in solution.ties] == ["WUWWWD", "WUWWDW", "UWWWWD", "UWWWDW"]
    assert solution.path.nodes == (1, 2, 7, 8, 9, 10, 5)
    ridge_to_the_top = np.zeros((2, 1, 5), dtype=bool)
    ridge_to_the_top[:, 0, 2] = True
    with pytest.raises(UnreachableError, match=r"^goal: node 5 is unreachable from start "
                                               r"node 1 with moves 'NWUD'$"):
        solve_space(grid.with_blocked(ridge_to_the_top), "distance", moves="NWUD", start=1,
                    goal=5)


@pytest.mark.parametrize("method", ["dp", "permutation", "dijkstra"])
def test_costs_beyond_the_largest_float_are_named_as_such(method: str) -> None:
    huge = np.full((2, 2, 2), 1e308).tolist()
    grid = SpaceGrid.from_arrays(2, 2, 2, {"distance": {"N": huge, "W": huge, "U": huge}})
    with pytest.raises(GridError, match=r"^weights: every path from node 1 to node 8 costs more "
                                        r"than the largest float"):
        solve_space(grid, "distance", method)


# ----------------------------------------------------------------------------- bad arguments

GRID = SpaceGrid.random(2, 3, 3, moves="26", blocked=[5])


@pytest.mark.parametrize(("kwargs", "error", "message"), [
    ({"start": 5}, PlannerError, r"^start: node 5 is blocked$"),
    ({"goal": 5}, PlannerError, r"^goal: node 5 is blocked$"),
    ({"start": 0}, PlannerError,
     r"^start: must be a node id of the 2 x 3 x 3 lattice \(1\.\.18\), got 0$"),
    ({"goal": 19}, PlannerError,
     r"^goal: must be a node id of the 2 x 3 x 3 lattice \(1\.\.18\), got 19$"),
    ({"start": 3, "goal": 3}, PlannerError,
     r"^goal: equals start \(node 3\); a path needs two different nodes$"),
    ({"start": 10, "goal": 9}, PlannerError,
     r"^goal: node 9 is not north-west of and at or above start node 10 \(layer, row and column "
     r"at least the start's\); moves 'NWU' only go north, west and up, use moves 'NWUD', '6' "
     r"or '26'$"),
    ({"start": 2, "goal": 16, "moves": "NWUD"}, PlannerError,
     r"^goal: node 16 is not north-west of start node 2 \(row and column at least the "
     r"start's\); moves 'NWUD' only go north and west in the plane, use moves '6' or '26'$"),
    ({"method": "dp", "moves": "26"}, PlannerError,
     r"^method: 'dp' works only with moves 'NWU' \(the paper's monotone moves plus climbing\), "
     r"got moves '26'; use method 'dijkstra' or 'auto'$"),
    ({"method": "permutation", "moves": "NWUD"}, PlannerError,
     r"^method: 'permutation' works only with moves 'NWU'"),
    ({"method": "fast"}, PlannerError, r"^method: unknown method 'fast'"),
    ({"moves": "NW"}, PlannerError,
     r"^moves: unknown move set 'NW' for a lattice with layers; expected one of 'NWU', 'NWUD', "
     r"'6', '26'$"),
    ({"objective": "fastest"}, PlannerError, r"^objective: unknown objective 'fastest'"),
    ({"objective": {"fuel": 1}}, PlannerError, r"^objective\.fuel: unknown objective"),
    ({"tie_cap": 0}, PlannerError, r"^tie_cap: must be an integer >= 1, got 0$"),
    ({"max_permutation_paths": 0}, PlannerError,
     r"^max_permutation_paths: must be an integer >= 1, got 0$"),
    ({"method": "permutation", "max_permutation_paths": 10}, TooManyPathsError, r"^method: "),
])
def test_bad_arguments_are_named(kwargs: dict, error: type, message: str) -> None:
    with pytest.raises(error, match=message):
        solve_space(GRID, **kwargs)


def test_a_goal_below_the_start_is_fine_for_moves_that_descend() -> None:
    solution = solve_space(GRID, start=10, goal=9, moves="NWUD")
    assert (solution.path.nodes[0], solution.path.nodes[-1]) == (10, 9)


def test_one_layer_reports_a_bad_request_as_a_3d_one() -> None:
    grid = SpaceGrid.random(1, 3, 3)
    with pytest.raises(PlannerError, match=r"^goal: node 1 is not north-west of and at or above "
                                           r"start node 9 "):
        solve_space(grid, start=9, goal=1)
    with pytest.raises(PlannerError, match=r"^method: 'dp' works only with moves 'NWU' "):
        solve_space(grid, method="dp", moves="NWUD")
    with pytest.raises(UnreachableError, match=r"with moves 'NWU'$"):
        solve_space(SpaceGrid.random(1, 3, 3, blocked=[2, 4]))


def test_solve_space_wants_a_space_grid_and_the_front_a_label_cap() -> None:
    with pytest.raises(PlannerError, match=r"^grid: must be a planner\.space\.SpaceGrid, got "
                                           r"Grid$"):
        solve_space(SpaceGrid.random(1, 2, 2).plane())
    with pytest.raises(PlannerError, match=r"^max_labels: must be an integer >= 1, got 0$"):
        space_pareto_front(GRID, moves="6", max_labels=0)
