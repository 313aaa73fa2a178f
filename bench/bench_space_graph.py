"""Benchmark of Dijkstra on the voxel lattice (26 neighbours) against networkx, in one run.

    python bench/bench_space_graph.py            # 100 x 100 x 20 (issue 15's figure), networkx too
    python bench/bench_space_graph.py --quick    # skip networkx (its graph alone takes a while)

Prints one table as bench/bench_planner.py does: each figure, its baseline from the same run, the
ratio and the target. The lattice is ``SpaceGrid.random(20, 100, 100, moves="26")``: 200,000
voxels, 5.1 million edges with seeded integer weights 1..9 (two objectives, the combined sum).

What is timed, on each side:

- curveplan: ``solve_space(grid, "combined", "dijkstra", moves="26")``, the whole request: the
  dense by-direction layout of the edges, csgraph's Dijkstra, the exact tie count and the first
  16 tied paths as :class:`planner.Path` (nodes, moves, exactly rounded totals); and the core
  alone (layout + one csgraph Dijkstra from the start).
- networkx: ``nx.single_source_dijkstra(g, start, goal)`` (the optimum and one path; it stops
  at the goal) on a ``DiGraph`` of the same edges and weights, built beforehand and untimed
  (its build time is printed beside it).

Times are the best of a few repeats (the machine may be shared: ratios from one run are what
count). No assertions: this is a measurement, not a test.
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np
from bench_planner import Table, best_of, ms
from scipy.sparse import csgraph

from planner import graph
from planner.space.grid import SpaceGrid
from planner.space.moves import DIRECTIONS_3D, MOVE_SETS_3D
from planner.space.solve import solve_space

SHAPE = (20, 100, 100)  # layers, rows, cols
COMBINED = np.ones(2)
DIRECTIONS = MOVE_SETS_3D["26"]


def networkx_graph(grid: SpaceGrid) -> Any:
    """The same weighted lattice for networkx: an edge per finite combined weight, voxel index
    ``u = id - 1``, heads found by numpy's own index arithmetic (not the planner's)."""
    import networkx as nx

    g = nx.DiGraph()
    g.add_nodes_from(range(grid.n_nodes))
    index = np.indices(grid.shape).reshape(3, -1)
    for direction in DIRECTIONS:
        weight = grid.scalar_costs(direction, COMBINED).reshape(-1)
        ok = np.flatnonzero(np.isfinite(weight))
        heads = np.ravel_multi_index(
            tuple(index[:, ok] + np.array(DIRECTIONS_3D[direction])[:, None]), grid.shape)
        g.add_weighted_edges_from(zip(ok.tolist(), heads.tolist(), weight[ok].tolist(),
                                      strict=True))
    return g


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="skip networkx")
    args = parser.parse_args()
    table = Table()
    started = time.perf_counter()
    grid = SpaceGrid.random(*SHAPE, moves="26")
    label = " x ".join(map(str, SHAPE[1:] + SHAPE[:1]))

    def core() -> np.ndarray:
        cost, target = graph._layout(grid, COMBINED, DIRECTIONS)
        return csgraph.dijkstra(graph._slots(cost, target), directed=True, indices=0)

    core_s, reach = best_of(3, core)
    solve_s, solution = best_of(3, lambda: solve_space(grid, "combined", "dijkstra", moves="26"))
    table.add(f"26-neighbour layout + csgraph Dijkstra {label}", ms(core_s))
    table.add(f"26-neighbour solve_space() {label} (ties, 16 Paths)", ms(solve_s),
              f"optimum {solution.path.scalar:g}, {solution.tie_count:,} ties", "", "<= 2 s")
    if not args.quick:
        import networkx as nx

        built = time.perf_counter()
        g = networkx_graph(grid)
        build_s = time.perf_counter() - built
        search_s, (length, path) = best_of(2, lambda: nx.single_source_dijkstra(
            g, 0, grid.n_nodes - 1))
        table.add("26-neighbour solve_space() vs networkx single_source_dijkstra", ms(solve_s),
                  f"networkx {search_s:.2f} s (graph built untimed in {build_s:.1f} s)",
                  f"{search_s / solve_s:.0f}x", ">= 20x")
        table.add("26-neighbour core vs networkx single_source_dijkstra", ms(core_s),
                  f"networkx {search_s:.2f} s", f"{search_s / core_s:.0f}x")
        same = length == solution.path.scalar == reach[-1] and len(path) >= 2
        table.add("same optimum (networkx, csgraph, solve_space)", "yes" if same else "NO",
                  f"{length:g}, {reach[-1]:g}, {solution.path.scalar:g}")
    table.show()
    print(f"\n(total {time.perf_counter() - started:.0f} s; times are the best of 2-3 repeats on "
          "a possibly shared machine: compare the ratios, measured in this same run)")


if __name__ == "__main__":
    main()
