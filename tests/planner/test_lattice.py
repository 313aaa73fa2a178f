"""The monotone DP's cost table and its inputs, bit for bit: the sweep in blocks of rows gives
what one block gives, and the combined objective's scalar costs are numpy's sum over objectives.
"""

from __future__ import annotations

import numpy as np
import pytest

from planner import Grid, lattice

#: Edge costs that stress the sweep: whole numbers, fractions, missing edges (inf, which cut a
#: row into segments) and weights whose sums overflow to inf.
COSTS = np.array([0.0, 1.0, 2.0, 7.0, 0.1, 0.3, np.inf, 1.7e308])


def bits(array: np.ndarray) -> np.ndarray:
    return array.view(np.int64)


@pytest.mark.parametrize("seed", range(40))
def test_the_sweep_in_blocks_of_rows_gives_the_bits_of_a_single_block(
        seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """Blocks of 1, 2 or 3 rows (and of rows shorter than a block's nodes), with and without a
    source, against the whole window as one block: every cost, NaN and inf alike."""
    rng = np.random.default_rng(seed)
    rows, cols = int(rng.integers(1, 12)), int(rng.integers(1, 9))
    north = rng.choice(COSTS, size=(rows - 1, cols), p=[.1, .3, .2, .1, .1, .1, .05, .05])
    west = rng.choice(COSTS, size=(rows, cols - 1), p=[.1, .3, .2, .1, .1, .1, .05, .05])
    source = None
    if seed % 2:  # a stack's layer: entered from below wherever the source is finite
        source = rng.choice([0.5, 3.0, 10.0, np.inf], size=(rows, cols))
    with np.errstate(over="ignore", invalid="ignore"):
        monkeypatch.setattr(lattice, "_SWEEP_BLOCK", rows * cols)
        whole = lattice.monotone_costs(north, west, source)
        for block_rows in (1, 2, 3):
            monkeypatch.setattr(lattice, "_SWEEP_BLOCK", block_rows * cols)
            np.testing.assert_array_equal(
                bits(lattice.monotone_costs(north, west, source)), bits(whole))
        monkeypatch.setattr(lattice, "_SWEEP_BLOCK", 1)  # fewer nodes than a row: a row a block
        np.testing.assert_array_equal(bits(lattice.monotone_costs(north, west, source)),
                                      bits(whole))


@pytest.mark.parametrize("objectives", [2, 3, 5])
def test_combined_scalar_costs_are_the_bits_of_numpy_sum_over_the_objectives(
        objectives: int) -> None:
    """Added objective by objective, as sum(axis=0) adds them, and -0.0 weights on every
    objective give sum's +0.0; closed edges (absent or at a blocked node) are inf."""
    rng = np.random.default_rng(objectives)
    side = 9
    names = tuple(f"o{k}" for k in range(objectives))
    arrays = {name: {d: rng.choice([-0.0, 0.0, 0.1, 1.0, 2.5, 1e300], size=(side, side))
                     for d in ("N", "W", "NW")} for name in names}
    for d in ("N", "W"):  # an edge with -0.0 on every objective
        for name in names:
            arrays[name][d][2, 3] = -0.0
    grid = Grid.from_arrays(side, side, arrays, blocked=[40])
    for direction in ("N", "W", "NW"):
        for window in ((slice(None), slice(None)), (slice(0, side - 1), slice(2, side))):
            with np.errstate(over="ignore"):
                expected = grid.edge_costs[direction][(slice(None), *window)].sum(axis=0)
            closed = grid._closed[direction][window]
            expected[closed] = np.inf
            np.testing.assert_array_equal(
                bits(grid.scalar_costs(direction, np.ones(objectives), *window)), bits(expected))
