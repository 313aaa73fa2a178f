"""Paths from direction codes (planner.paths.make_path): nodes, moves and exactly rounded totals.

A path of up to SHORT_PATH moves is walked in plain Python, a longer one with numpy; both walks
are checked against the definition and against each other, bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import DIRECTION_ORDER, DIRECTIONS, Grid, paths

from .conftest import walked


@settings(derandomize=True, deadline=None, max_examples=60)
@given(seed=st.integers(0, 10**6), length=st.integers(1, 2 * paths.SHORT_PATH),
       fractional=st.booleans(), objectives=st.integers(1, 3))
def test_both_walks_give_the_path_the_definition_gives(seed: int, length: int, fractional: bool,
                                                        objectives: int) -> None:
    """A random walk over the 8 directions, on a grid with every edge."""
    rng = np.random.default_rng(seed)
    side = 2 * length + 1
    names = tuple(f"o{k}" for k in range(objectives))
    grid = Grid.random(side, side, names, moves="8", seed=seed)
    if fractional:  # totals that round
        arrays = {name: {d: grid.edge_costs[d][k] * 0.1 for d in DIRECTION_ORDER}
                  for k, name in enumerate(names)}
        grid = Grid.from_arrays(side, side, arrays)
    codes = rng.integers(0, len(DIRECTION_ORDER), size=length).tolist()
    start = (length, length)  # the centre: no walk of `length` moves leaves the grid
    weights = rng.uniform(0, 2, size=objectives)
    in_python = walked(grid, start, codes, weights, 10**9)
    with_numpy = walked(grid, start, codes, weights, -1)
    assert in_python == with_numpy  # exact: both are math.fsum of the same weights
    assert all(type(node) is int for node in in_python.nodes + with_numpy.nodes)
    r, c = start
    nodes, edges = [grid.node_id(r, c)], []
    for code in codes:
        dr, dc = DIRECTIONS[DIRECTION_ORDER[code]]
        r, c = r + dr, c + dc
        nodes.append(grid.node_id(r, c))
        edges.append(grid.edge_cost(nodes[-2], nodes[-1]))
    assert list(in_python.nodes) == nodes
    # Exact: make_path promises math.fsum of the grid's weights, and its weighted sum.
    totals = {name: math.fsum(edge[name] for edge in edges) for name in names}
    assert in_python.costs == totals
    assert in_python.scalar == math.fsum(w * totals[n] for w, n in zip(weights, names, strict=True))
    assert in_python.moves == "".join(
        name if len(name) == 1 else f"[{name}]" for name in (DIRECTION_ORDER[c] for c in codes)
    )


def test_codes_may_come_as_an_array() -> None:
    grid = Grid.random(4, 4, seed=1)
    codes = [0, 1, 1, 0, 0, 1]
    as_list = paths.make_path(grid, (0, 0), codes, np.ones(2))
    for short_path in (10**9, -1):
        assert walked(grid, (0, 0), np.array(codes), np.ones(2), short_path) == as_list
    assert as_list.moves == "NWWNNW"
    assert as_list.nodes == (1, 5, 6, 7, 11, 15, 16)


@pytest.mark.parametrize("scale", [1.0, 0.1, 2.0**47, -0.0])
def test_long_paths_total_whole_fractional_huge_and_negative_zero_weights_as_fsum(
        scale: float) -> None:
    """A long path's totals are summed by numpy when its weights are whole numbers (exact below
    2**53) and by fsum otherwise: either way fsum's bits, also for whole weights whose total
    passes 2**53 (2**47 times some 400 weights of up to 9) and for -0.0 weights (+0.0, not
    -0.0)."""
    side = 101
    grid = Grid.random(side, side, moves="NW", seed=3)
    arrays = {name: {d: np.nan_to_num(grid.edge_costs[d][k]) * scale for d in grid.edge_costs}
              for k, name in enumerate(grid.objectives)}
    grid = Grid.from_arrays(side, side, arrays)
    codes = np.random.default_rng(3).permutation([0] * (side - 1) + [1] * (side - 1)).tolist()
    path = paths.make_path(grid, (0, 0), codes, np.ones(2))
    edges = [grid.edge_cost(a, b) for a, b in zip(path.nodes, path.nodes[1:], strict=False)]
    for name in grid.objectives:
        total = math.fsum(edge[name] for edge in edges)
        # Exact, and the sign of a zero too: make_path promises fsum's bits.
        assert (path.costs[name], math.copysign(1.0, path.costs[name])) == (
            total, math.copysign(1.0, total))
    if scale == 2.0**47:
        assert min(path.costs.values()) > 2**53
