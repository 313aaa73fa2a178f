"""Benchmark of the 3-D monotone solvers (moves N, W, U) against named baselines, in one run.

    python bench/bench_space.py          # everything, the plain-Python permutation baseline too
    python bench/bench_space.py --quick  # skip that baseline (some seconds)

Prints one table as bench/bench_planner.py does: each figure, its baseline from the same run, the
ratio and the target (issue 15). The lattices are plain float64 ``(L, R, C)`` edge arrays of
seeded integer weights 1..9, the form :func:`planner.space.lattice.optimum` takes. Times are the
best of a few repeats (the machine may be shared: ratios from one run are what count). No
assertions: this is a measurement, not a test.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import scipy.sparse as sp
from bench_planner import Table, best_of, ms
from scipy.sparse import csgraph

from planner.space import lattice, permutation
from planner.space.permutation import arrangements

_STEP = {"N": (0, 1, 0), "W": (0, 0, 1), "U": (1, 0, 0)}  # (layer, row, col)


def random_lattice(layers: int, rows: int, cols: int, seed: int = 0) -> list[np.ndarray]:
    """North, west and up edge arrays of integer weights 1..9."""
    rng = np.random.default_rng(seed)
    return [rng.integers(1, 10, (layers, rows, cols)).astype(float) for _ in range(3)]


def monotone_csr(north: np.ndarray, west: np.ndarray, up: np.ndarray) -> sp.csr_array:
    """The same DAG for csgraph: every N, W and U edge inside the window (built untimed)."""
    index = np.arange(north.size).reshape(north.shape)
    tails, heads, weights = [], [], []
    for edges, axis in ((north, 1), (west, 2), (up, 0)):
        leaving, entering = [slice(None)] * 3, [slice(None)] * 3
        leaving[axis], entering[axis] = slice(None, -1), slice(1, None)
        tails.append(index[tuple(leaving)].reshape(-1))
        heads.append(index[tuple(entering)].reshape(-1))
        weights.append(edges[tuple(leaving)].reshape(-1))
    return sp.csr_array((np.concatenate(weights), (np.concatenate(tails), np.concatenate(heads))),
                        shape=(north.size, north.size))


def plain_permutation(north: np.ndarray, west: np.ndarray, up: np.ndarray) -> float:
    """The paper's method done plainly: each arrangement from :func:`arrangements` (each once),
    costed by a Python loop over its moves. Returns the best total."""
    layers, rows, cols = north.shape
    edges = {"N": north.tolist(), "W": west.tolist(), "U": up.tolist()}
    best = float("inf")
    for moves in arrangements(rows - 1, cols - 1, layers - 1):
        layer = row = col = 0
        total = 0.0
        for move in moves:
            total += edges[move][layer][row][col]
            dl, dr, dc = _STEP[move]
            layer, row, col = layer + dl, row + dr, col + dc
        best = min(best, total)
    return best


def bench_permutation(table: Table, quick: bool) -> None:
    edges = random_lattice(6, 6, 6)
    seconds, found = best_of(7, lambda: permutation.optimum(*edges, 16, 10**6))
    exact, by_dp = best_of(7, lambda: lattice.optimum(*edges, 16))
    table.add("permutation 3-D a=b=c=5 (756,756 paths)", ms(seconds),
              f"examined {found.paths_examined:,}; dp same window {ms(exact)}", "",
              "<= 50 ms")
    same = (found.value, found.count, found.first) == (by_dp.value, by_dp.count, by_dp.first)
    table.add("permutation 3-D = dp (value, ties, first 16)", "yes" if same else "NO",
              f"{found.count} ties")
    if quick:
        return
    plain, _ = best_of(1, lambda: plain_permutation(*edges))
    table.add("permutation 3-D vs plain Python over arrangements()", ms(seconds),
              f"plain {plain:.2f} s", f"{plain / seconds:.0f}x")


def bench_dp(table: Table) -> None:
    shape = (50, 200, 200)
    edges = random_lattice(*shape)
    costs, _ = best_of(5, lambda: lattice.monotone_costs(*edges))
    full, found = best_of(5, lambda: lattice.optimum(*edges, 16))
    matrix = monotone_csr(*edges)
    dijkstra, _ = best_of(3, lambda: csgraph.dijkstra(matrix, directed=True, indices=0))
    dijkstra_path, _ = best_of(3, lambda: csgraph.dijkstra(matrix, directed=True, indices=0,
                                                          return_predecessors=True))
    table.add("NWU DP 200x200x50 (2M voxels): costs of all voxels", ms(costs),
              f"csgraph.dijkstra same DAG {ms(dijkstra)}", f"{dijkstra / costs:.1f}x")
    table.add("NWU DP 200x200x50: + exact tie count + 16 paths", ms(full),
              f"csgraph.dijkstra + predecessors {ms(dijkstra_path)}",
              f"{dijkstra_path / full:.1f}x", "<= 0.5 s, >= 8x")
    table.add("  (its ties)", f"{found.count:,}", f"{found.edges_relaxed:,} edges")
    ones = [np.ones(shape) for _ in range(3)]
    uniform, tied = best_of(1, lambda: lattice.optimum(*ones, 16))
    table.add("NWU DP 200x200x50 uniform: every voxel tied", ms(uniform),
              f"{tied.count.bit_length()}-bit count, whole-lattice sweeps in Python ints")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="skip the plain-Python baseline")
    args = parser.parse_args()
    table = Table()
    started = time.perf_counter()
    bench_permutation(table, args.quick)
    bench_dp(table)
    table.show()
    print(f"\n(total {time.perf_counter() - started:.0f} s; the csgraph times are the dijkstra "
          "call alone, its CSR built beforehand; best of 3-7 repeats on a possibly shared "
          "machine: compare the ratios, measured in this same run)")


if __name__ == "__main__":
    main()
