"""Benchmark of the planner core against named baselines, measured side by side in one run.

    python bench/bench_planner.py            # everything, networkx included (a few minutes)
    python bench/bench_planner.py --quick    # skip the slow baselines (networkx, naive permute)

Prints one table: each figure, its baseline from the same run, the ratio, and the target. Times
are the best of a few repeats (the machine may be shared: ratios from one run are what count).
No assertions: this is a measurement, not a test.
"""

from __future__ import annotations

import argparse
import gc
import itertools
import math
import time
import tracemalloc
from collections.abc import Callable
from typing import Any

import numpy as np
import scipy.sparse as sp
from scipy.sparse import csgraph

import planner
from planner import graph, lattice

NETWORKX_BUDGET_S = 60.0  # above this (estimated) networkx runs on a smaller grid, said so
COMBINED = np.ones(2)


def best_of(repeats: int, work: Callable[[], Any]) -> tuple[float, Any]:
    """(fastest wall time in seconds, last result) over ``repeats`` runs."""
    times, result = [], None
    for _ in range(repeats):
        gc.collect()
        started = time.perf_counter()
        result = work()
        times.append(time.perf_counter() - started)
    return min(times), result


class Table:
    def __init__(self) -> None:
        self.rows: list[tuple[str, str, str, str, str]] = []

    def add(self, what: str, figure: str, baseline: str = "", ratio: str = "",
            target: str = "") -> None:
        self.rows.append((what, figure, baseline, ratio, target))
        print(f"  measured: {what}: {figure}  {baseline}", flush=True)

    def show(self) -> None:
        head = ("measurement", "curveplan", "baseline (same run)", "ratio", "target")
        widths = [max(len(r[i]) for r in [head, *self.rows]) for i in range(5)]
        line = "  ".join("{:<" + str(w) + "}" for w in widths)
        print()
        print(line.format(*head))
        print(line.format(*("-" * w for w in widths)))
        for row in self.rows:
            print(line.format(*row))


def ms(seconds: float) -> str:
    return f"{seconds * 1e3:.1f} ms"


def monotone_csr(grid: planner.Grid) -> sp.csr_array:
    """The same DAG for csgraph: N and W edges with the combined weight (built untimed)."""
    cost, target = graph._layout(grid, COMBINED, ("N", "W"))
    return graph._slots(cost, target)


def networkx_graph(grid: planner.Grid, directions: tuple[str, ...]) -> Any:
    import networkx as nx

    g = nx.DiGraph()
    n = grid.rows * grid.cols
    g.add_nodes_from(range(n))
    for direction in directions:
        drow, dcol = planner.DIRECTIONS[direction]
        weight = grid.scalar_costs(direction, COMBINED).reshape(n)
        ok = np.flatnonzero(np.isfinite(weight))
        g.add_weighted_edges_from(zip(ok.tolist(), (ok + drow * grid.cols + dcol).tolist(),
                                      weight[ok].tolist(), strict=True))
    return g


def networkx_time(side: int, directions: tuple[str, ...],
                  moves: str) -> tuple[float, float, int, str]:
    """(graph build seconds, Dijkstra seconds, side measured, note) for networkx. Estimates the
    full size from a 200 x 200 run and, if that exceeds NETWORKX_BUDGET_S, measures the largest
    side that fits instead (the caller scales by node count and says so)."""
    import networkx as nx

    def run(s: int) -> tuple[float, float]:
        grid = planner.Grid.random(s, s, moves=moves)
        started = time.perf_counter()
        g = networkx_graph(grid, directions)
        built = time.perf_counter()
        nx.single_source_dijkstra(g, 0, s * s - 1)
        return built - started, time.perf_counter() - built

    probe = 200
    estimate = sum(run(probe)) * (side / probe) ** 2 * math.log(side) / math.log(probe)
    if estimate <= NETWORKX_BUDGET_S:
        return (*run(side), side, "")
    fitted = int(side * math.sqrt(NETWORKX_BUDGET_S / estimate))
    note = f"[measured at {fitted}x{fitted}, scaled by node count; {side}x{side} estimated " \
           f"{estimate:.0f} s]"
    return (*run(fitted), fitted, note)


def bench_monotone(table: Table) -> dict[str, float]:
    side = 1000
    grid = planner.Grid.random(side, side)
    north = grid.scalar_costs("N", COMBINED, slice(0, side - 1))
    west = grid.scalar_costs("W", COMBINED, slice(None), slice(0, side - 1))
    dp, _ = best_of(5, lambda: lattice.monotone_costs(north, west))
    # The memory-bandwidth floor of the cost table: its inputs read once (a sum), and read and
    # written once (a copy, as the table itself must be written).
    read, _ = best_of(5, lambda: north.sum() + west.sum())
    copied, _ = best_of(5, lambda: (north.copy(), west.copy()))
    dp_path, _ = best_of(5, lambda: lattice.optimum(north, west, 1))
    full, solution = best_of(3, lambda: planner.solve(grid, "combined"))
    matrix = monotone_csr(grid)
    dijkstra, _ = best_of(3, lambda: csgraph.dijkstra(matrix, directed=True, indices=0))
    dijkstra_path, _ = best_of(3, lambda: csgraph.dijkstra(matrix, directed=True, indices=0,
                                                          return_predecessors=True))
    table.add("NW DP 1000x1000: costs of all nodes", ms(dp),
              f"csgraph.dijkstra same DAG {ms(dijkstra)}", f"{dijkstra / dp:.1f}x",
              "<= 25 ms, >= 8x")
    table.add("NW DP 1000x1000: costs vs reading the weights once", ms(dp),
              f"north.sum()+west.sum() {ms(read)}, copies {ms(copied)}",
              f"{dp / read:.1f}x / {dp / copied:.1f}x slower")
    table.add("NW DP 1000x1000: + exact tie count + 1st path", ms(dp_path),
              f"csgraph.dijkstra + predecessors {ms(dijkstra_path)}",
              f"{dijkstra_path / dp_path:.1f}x")
    table.add("NW solve() 1000x1000 (16 ties, Paths)", ms(full),
              f"ties: {solution.tie_count:.3e}")
    table.add("NW solve() vs csgraph.dijkstra + predecessors", ms(full),
              f"csgraph {ms(dijkstra_path)}", f"{dijkstra_path / full:.1f}x", "<= 25 ms, >= 8x")
    return {"dp": dp, "solve": full}


def bench_four_moves(table: Table) -> dict[str, float]:
    side = 1000
    grid = planner.Grid.random(side, side, moves="4")
    directions = ("N", "W", "S", "E")

    def build_and_run() -> np.ndarray:
        cost, target = graph._layout(grid, COMBINED, directions)
        return csgraph.dijkstra(graph._slots(cost, target), directed=True, indices=0)

    core, _ = best_of(3, build_and_run)
    full, _ = best_of(3, lambda: planner.solve(grid, "combined", moves="4"))
    table.add("4-moves 1000x1000: graph build + Dijkstra", ms(core))
    table.add("4-moves solve() 1000x1000 (ties, Paths)", ms(full), "", "", "<= 0.4 s")
    return {"core": core, "solve": full}


def bench_networkx(table: Table, monotone: dict[str, float], four: dict[str, float]) -> None:
    """The networkx baselines, last: their million-node graphs must not slow the rest."""
    side = 1000
    build, search, measured, note = networkx_time(side, ("N", "W"), "NW")
    scale = (side / measured) ** 2
    table.add("NW DP costs vs networkx dijkstra alone", ms(monotone["dp"]),
              f"networkx dijkstra {search:.1f} s {note}".strip(),
              f"{search * scale / monotone['dp']:.0f}x", ">= 300x")
    table.add("NW solve() vs networkx build + dijkstra", ms(monotone["solve"]),
              f"networkx {build:.1f} s + {search:.1f} s",
              f"{(build + search) * scale / monotone['solve']:.0f}x")
    build, search, measured, note = networkx_time(side, ("N", "W", "S", "E"), "4")
    scale = (side / measured) ** 2
    table.add("4-moves solve() vs networkx build + dijkstra", ms(four["solve"]),
              f"networkx build {build:.1f} s + dijkstra {search:.1f} s {note}".strip(),
              f"{(build + search) * scale / four['solve']:.0f}x", ">= 20x")
    table.add("4-moves build + Dijkstra vs networkx dijkstra", ms(four["core"]),
              f"networkx dijkstra {search:.1f} s", f"{search * scale / four['core']:.0f}x")


def naive_permutation(side: int) -> float:
    """The paper's description done naively: every permutation of the multiset, a set to drop
    duplicates, then a Python loop costing each distinct path. Returns the best total."""
    grid = planner.Grid.random(side, side)
    north, west = grid.edge_costs["N"].sum(axis=0), grid.edge_costs["W"].sum(axis=0)
    best = math.inf
    for moves in set(itertools.permutations("N" * (side - 1) + "W" * (side - 1))):
        r = c = 0
        total = 0.0
        for move in moves:
            if move == "N":
                total += north[r, c]
                r += 1
            else:
                total += west[r, c]
                c += 1
        best = min(best, total)
    return best


def bench_permutation(table: Table, quick: bool) -> None:
    g12 = planner.Grid.random(12, 12)
    t12, s12 = best_of(5, lambda: planner.solve(g12, "combined", "permutation"))
    table.add("permutation 12x12 (705,432 paths)", ms(t12),
              f"examined {s12.paths_examined:,}", "", "<= 50 ms")
    g15 = planner.Grid.random(15, 15)
    limit = 10**8
    t15, s15 = best_of(3, lambda: planner.solve(g15, "combined", "permutation",
                                                max_permutation_paths=limit))
    tracemalloc.start()
    planner.solve(g15, "combined", "permutation", max_permutation_paths=limit)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    rate = s15.paths_examined / t15
    table.add("permutation 15x15 (40,116,600 paths)", f"{t15:.3f} s",
              f"peak {peak / 2**20:.1f} MiB (tracemalloc)", "", "<= 2 s, < 1 GB")
    exact, _ = best_of(3, lambda: planner.solve(g15, "combined", "dp"))
    table.add("permutation rate (15x15)", f"{rate / 1e6:.0f} M paths/s",
              f"dp on the same grid {ms(exact)}", f"dp {t15 / exact:.0f}x faster",
              ">= 30 M paths/s")
    if quick:
        return
    for side in (5, 6):
        naive, _ = best_of(1, lambda s=side: naive_permutation(s))
        grid = planner.Grid.random(side, side)
        ours, _ = best_of(5, lambda g=grid: planner.solve(g, "combined", "permutation"))
        table.add(f"permutation {side}x{side} vs naive permute + set", ms(ours),
                  f"naive {ms(naive)} ({math.factorial(2 * side - 2):,} permutations)",
                  f"{naive / ours:.0f}x")
        last_naive, last_side = naive, side
    # 7x7: 12! = 479,001,600 permutations; the naive cost grows with the permutation count.
    growth = math.factorial(12) / math.factorial(2 * last_side - 2)
    grid = planner.Grid.random(7, 7)
    ours, _ = best_of(5, lambda: planner.solve(grid, "combined", "permutation"))
    table.add("permutation 7x7 vs naive (EXTRAPOLATED)", ms(ours),
              f"naive ~{last_naive * growth:.0f} s extrapolated x{growth:.0f} from {last_side}x"
              f"{last_side}", f"~{last_naive * growth / ours:.0e}x")


def bench_pareto(table: Table) -> None:
    grid = planner.Grid.random(100, 100)
    seconds, front = best_of(3, lambda: planner.pareto_front(grid))
    table.add("Pareto front 100x100, 2 objectives", ms(seconds), f"{len(front)} paths", "",
              "<= 1 s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="skip networkx and naive baselines")
    args = parser.parse_args()
    table = Table()
    started = time.perf_counter()
    bench_permutation(table, args.quick)
    bench_pareto(table)
    monotone = bench_monotone(table)
    four = bench_four_moves(table)
    if not args.quick:
        bench_networkx(table, monotone, four)
    table.show()
    print(f"\n(total {time.perf_counter() - started:.0f} s; times are the best of 3-5 repeats on a "
          "possibly shared machine: compare the ratios, measured in this same run)")


if __name__ == "__main__":
    main()
