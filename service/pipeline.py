"""From a plan request to a plan document: the one composition of planner and mavlink.

``curveplan plan`` and ``POST /plan`` both call :func:`make_plan`, so they serve the same
document for the same request.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import planner
from service.schemas import PlanRequest, WeightedObjective


@dataclass(frozen=True)
class Limits:
    """What one request may ask for; the service's settings fill these in."""

    max_grid_nodes: int = 4_000_000
    max_permutation_paths: int = 5_000_000


def build_grid(request: PlanRequest) -> planner.Grid:
    """The request's grid and weights as a :class:`planner.Grid` (which validates them)."""
    spec, weights = request.grid, request.weights
    common = {"blocked": tuple(request.blocked), "cell_size_m": spec.cell_size_m}
    if weights.edges is not None:
        edges = [(edge.from_, edge.to, edge.cost) for edge in weights.edges]
        return planner.Grid.from_edges(spec.rows, spec.cols, edges, **common)
    if weights.arrays is not None:
        return planner.Grid.from_arrays(spec.rows, spec.cols, weights.arrays, **common)
    rand = weights.random
    return planner.Grid.random(
        spec.rows,
        spec.cols,
        tuple(rand.objectives),
        low=rand.low,
        high=rand.high,
        seed=rand.seed,
        moves=request.moves,
        **common,
    )


def planner_objective(objective: str | WeightedObjective) -> str | Mapping[str, float]:
    return objective.weighted if isinstance(objective, WeightedObjective) else objective


def path_document(path: planner.Path) -> dict[str, Any]:
    return {"nodes": list(path.nodes), "moves": path.moves, "costs": dict(path.costs)}


class _Stopwatch:
    """Milliseconds per named stage, in the order the stages ran."""

    def __init__(self, clock: Callable[[], float] = time.perf_counter) -> None:
        self._clock = clock
        self.ms: dict[str, float] = {}

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        started = self._clock()
        yield
        self.ms[name] = round((self._clock() - started) * 1000.0, 3)


def make_plan(request: PlanRequest, limits: Limits = Limits()) -> dict[str, Any]:
    """Plan ``request`` and return the plan document (JSON-ready)."""
    nodes = request.grid.rows * request.grid.cols
    if nodes > limits.max_grid_nodes:
        raise planner.GridError(
            f"grid: {request.grid.rows} x {request.grid.cols} = {nodes} nodes exceed "
            f"the limit of {limits.max_grid_nodes}"
        )
    watch = _Stopwatch()
    with watch.stage("grid"):
        grid = build_grid(request)
    with watch.stage("solve"):
        solution = planner.solve(
            grid,
            planner_objective(request.objective),
            request.method,
            start=request.start,
            goal=request.goal,
            moves=request.moves,
            tie_cap=request.tie_cap,
            max_permutation_paths=limits.max_permutation_paths,
        )
    return {
        "path": path_document(solution.path),
        "ties": [path_document(p) for p in solution.ties],
        "tie_count": solution.tie_count,
        "ties_capped": solution.ties_capped,
        "pareto": [path_document(p) for p in solution.pareto],
        "objectives": list(grid.objectives),
        "objective": solution.objective,
        "method": solution.method,
        "paths_examined": solution.paths_examined,
        "edges_relaxed": solution.edges_relaxed,
        "timings_ms": watch.ms,
    }
