"""One entry point: validate the request once, pick the method, and describe the optimum.

``solve(grid, objective, method)`` minimises one scalar objective over the paths from ``start``
to ``goal``:

* ``objective="distance"`` (any objective name): that objective alone;
* ``objective="combined"``: the plain sum of every objective, the paper's two-dimensional weight;
* ``objective={"distance": 1, "time": 0.5}``: the weighted sum
  :math:`\\sum_k w_k c_k` (missing names weigh 0);
* ``objective="pareto"``: the whole Pareto front (see :mod:`planner.pareto`), plus the optimum of
  the combined objective as ``path`` / ``ties``.

Methods: ``"permutation"`` is the paper's enumeration of every monotone path (``"NW"`` only),
``"dp"`` the exact lattice DP (``"NW"`` only), ``"dijkstra"`` any move set, and ``"auto"`` the
fastest exact one (dp for ``"NW"``, dijkstra otherwise). Every method returns the same optimum,
the same tie count and the same first tied paths; they differ in speed and in what they report
(``paths_examined`` only for the permutation method).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from planner import graph, lattice, pareto, permutation
from planner.checks import check_integer, is_integer, is_number
from planner.errors import GridError, PlannerError, UnreachableError
from planner.grid import Grid
from planner.moves import check_moves
from planner.paths import Optimum, Path, make_path

__all__ = ["METHODS", "Path", "Solution", "pareto_front", "solve"]

METHODS = ("auto", "permutation", "dp", "dijkstra")
#: The method that objective="pareto" reports: label-setting, see :mod:`planner.pareto`.
PARETO_METHOD = "pareto-labels"
#: The smallest positive double. Objective weights times this times any edge weight (both at
#: most ~1.8e308) are finite, and so are their sums over any path: a grid whose optimum is
#: infinite becomes finite under this scale exactly when only overflow made it infinite.
OVERFLOW_SCALE = math.ldexp(1.0, -1074)


@dataclass(frozen=True)
class Solution:
    """The answer of :func:`solve`.

    ``path`` is the first optimal path in listing order (lexicographic by moves, see
    :mod:`planner.paths`) and ``ties`` the first ``tie_cap`` optimal paths, ``path`` included;
    ``tie_count`` is the exact number of optimal paths (a Python int, possibly astronomically
    large) and ``ties_capped`` says whether ``ties`` holds fewer than that. ``pareto`` is the
    whole front, sorted by cost vector, for ``objective="pareto"`` and ``()`` otherwise.
    ``method`` names what ran (``"pareto-labels"`` for the front; its ``path`` and ``ties`` are
    those of the combined objective, found exactly by the chosen scalar method).
    ``objective`` is ``"combined"``, ``"weighted"``, ``"pareto"`` or the objective's name.
    ``paths_examined`` is the number of complete paths the permutation method costed (``None``
    for the exact solvers); ``edges_relaxed`` is a work measure every method reports.
    """

    path: Path
    ties: tuple[Path, ...]
    tie_count: int
    ties_capped: bool
    pareto: tuple[Path, ...]
    method: str
    objective: str
    paths_examined: int | None
    edges_relaxed: int


def solve(
    grid: Grid,
    objective: str | Mapping[str, float] = "combined",
    method: str = "auto",
    *,
    start: int | None = None,
    goal: int | None = None,
    moves: str = "NW",
    tie_cap: int = 16,
    max_permutation_paths: int = 5_000_000,
) -> Solution:
    """The optimal paths from ``start`` (default node 1) to ``goal`` (default the last node).

    Raises :class:`~planner.errors.PlannerError` naming the bad argument,
    :class:`~planner.errors.UnreachableError` when no path exists, and
    :class:`~planner.errors.TooManyPathsError` when the permutation method would examine more
    than ``max_permutation_paths`` paths.
    """
    _check_grid(grid)
    directions = check_moves(moves)
    start_rc, goal_rc = _endpoints(grid, start, goal, moves)
    tie_cap = check_integer("tie_cap", tie_cap, 1)
    max_permutation_paths = check_integer("max_permutation_paths", max_permutation_paths, 1)
    if isinstance(objective, str) and objective == "pareto":
        weights, label = np.ones(len(grid.objectives)), "pareto"
    else:
        weights, label = _objective_weights(grid, objective)
    chosen = _choose_method(method, moves)
    # Sums beyond the largest float are an answer, not a fault: they leave an infinite (or,
    # as inf - inf, NaN) optimum, which is named below; numpy need not warn of them.
    with np.errstate(over="ignore", invalid="ignore"):
        best = _run(chosen, grid, weights, start_rc, goal_rc, directions, tie_cap,
                    max_permutation_paths)
    if not np.isfinite(best.value):
        # Scaled down, every open edge's cost and every sum is finite, and closed edges stay
        # infinite: a finite optimum then means the sums overflowed, not that no path exists.
        scaled = _run(chosen, grid, weights * OVERFLOW_SCALE, start_rc, goal_rc, directions, 1,
                      max_permutation_paths)
        if np.isfinite(scaled.value):
            raise GridError(
                "weights", f"every path from node {grid.node_id(*start_rc)} to node "
                f"{grid.node_id(*goal_rc)} costs more than the largest float (about 1.8e308); "
                "scale the weights down"
            )
        raise _unreachable(grid, start_rc, goal_rc, moves)
    ties = tuple(make_path(grid, start_rc, codes, weights) for codes in best.first)
    front: tuple[Path, ...] = ()
    work = best.edges_relaxed
    if label == "pareto":
        found = pareto.front(grid, start_rc, goal_rc, directions, pareto.DEFAULT_MAX_LABELS)
        front = tuple(make_path(grid, start_rc, codes, weights) for codes in found.codes)
        chosen, work = PARETO_METHOD, work + found.labels_created
    return Solution(
        path=ties[0],
        ties=ties,
        tie_count=best.count,
        ties_capped=best.count > len(ties),
        pareto=front,
        method=chosen,
        objective=label,
        paths_examined=best.paths_examined,
        edges_relaxed=work,
    )


def pareto_front(
    grid: Grid,
    *,
    start: int | None = None,
    goal: int | None = None,
    moves: str = "NW",
    max_labels: int = pareto.DEFAULT_MAX_LABELS,
) -> tuple[Path, ...]:
    """Every non-dominated path from ``start`` to ``goal``, one per cost vector, sorted by cost
    vector; ``Path.scalar`` is the combined sum. See :mod:`planner.pareto`."""
    _check_grid(grid)
    directions = check_moves(moves)
    start_rc, goal_rc = _endpoints(grid, start, goal, moves)
    max_labels = check_integer("max_labels", max_labels, 1)
    found = pareto.front(grid, start_rc, goal_rc, directions, max_labels)
    if not found.codes:
        raise _unreachable(grid, start_rc, goal_rc, moves)
    weights = np.ones(len(grid.objectives))
    return tuple(make_path(grid, start_rc, codes, weights) for codes in found.codes)


# --------------------------------------------------------------------- running a method

def _run(method: str, grid: Grid, weights: np.ndarray, start_rc: tuple[int, int],
         goal_rc: tuple[int, int], directions: tuple[str, ...], tie_cap: int,
         max_permutation_paths: int) -> Optimum:
    (r0, c0), (r1, c1) = start_rc, goal_rc
    if method == "dp":
        north = grid.scalar_costs("N", weights, slice(r0, r1), slice(c0, c1 + 1))
        west = grid.scalar_costs("W", weights, slice(r0, r1 + 1), slice(c0, c1))
        return lattice.optimum(north, west, tie_cap)
    if method == "permutation":
        window = slice(r0, r1 + 1), slice(c0, c1 + 1)
        north = grid.scalar_costs("N", weights, *window)
        west = grid.scalar_costs("W", weights, *window)
        return permutation.optimum(north, west, tie_cap, max_permutation_paths)
    return graph.optimum(grid, weights, r0 * grid.cols + c0, r1 * grid.cols + c1, directions,
                         tie_cap)


def _unreachable(grid: Grid, start_rc: tuple[int, int], goal_rc: tuple[int, int],
                 moves: str) -> UnreachableError:
    return UnreachableError(
        "goal", f"node {grid.node_id(*goal_rc)} is unreachable from start node "
        f"{grid.node_id(*start_rc)} with moves {moves!r}"
    )


# --------------------------------------------------------------------- validation

def _check_grid(grid: object) -> None:
    if not isinstance(grid, Grid):
        raise PlannerError("grid", f"must be a planner.Grid, got {type(grid).__name__}")


def _endpoint(grid: Grid, name: str, node_id: object) -> tuple[int, int]:
    if not is_integer(node_id) or not 1 <= node_id <= grid.n_nodes:
        raise PlannerError(
            name, f"must be a node id of the {grid.rows} x {grid.cols} grid "
            f"(1..{grid.n_nodes}), got {node_id!r}"
        )
    row, col = divmod(int(node_id) - 1, grid.cols)
    if grid.blocked[row, col]:
        raise PlannerError(name, f"node {node_id} is blocked")
    return row, col


def _endpoints(grid: Grid, start: object, goal: object,
               moves: str) -> tuple[tuple[int, int], tuple[int, int]]:
    start_rc = _endpoint(grid, "start", 1 if start is None else start)
    goal_rc = _endpoint(grid, "goal", grid.n_nodes if goal is None else goal)
    start_id, goal_id = grid.node_id(*start_rc), grid.node_id(*goal_rc)
    if start_rc == goal_rc:
        raise PlannerError(
            "goal", f"equals start (node {start_id}); a path needs two different nodes"
        )
    if moves == "NW" and (goal_rc[0] < start_rc[0] or goal_rc[1] < start_rc[1]):
        raise PlannerError(
            "goal", f"node {goal_id} is not north-west of start node {start_id} (row and column "
            "at least the start's); moves 'NW' only go north and west, use moves '4' or '8'"
        )
    return start_rc, goal_rc


def _objective_weights(grid: Grid, objective: object) -> tuple[np.ndarray, str]:
    """``(weights (n_objectives,), label)`` of a scalar objective."""
    names = grid.objectives
    if isinstance(objective, str):
        if objective == "combined":
            return np.ones(len(names)), "combined"
        if objective in names:
            weights = np.zeros(len(names))
            weights[names.index(objective)] = 1.0
            return weights, objective
        known = ", ".join(repr(n) for n in (*names, "combined", "pareto"))
        raise PlannerError(
            "objective", f"unknown objective {objective!r}; expected one of {known} "
            "or a mapping {objective: weight}"
        )
    if not isinstance(objective, Mapping) or not objective:
        raise PlannerError(
            "objective", f"must be an objective name or a non-empty mapping {{objective: weight}}, "
            f"got {objective!r}"
        )
    weights = np.zeros(len(names))
    for name, weight in objective.items():
        if name not in names:
            known = ", ".join(repr(n) for n in names)
            raise PlannerError(f"objective.{name}", f"unknown objective; expected one of {known}")
        if not is_number(weight) or not math.isfinite(weight) or weight < 0:
            raise PlannerError(
                f"objective.{name}", f"weight must be finite and >= 0, got {weight!r}"
            )
        weights[names.index(name)] = float(weight)
    if not weights.any():
        raise PlannerError("objective", f"weights must not all be zero, got {dict(objective)!r}")
    return weights, "weighted"


def _choose_method(method: object, moves: str) -> str:
    if not isinstance(method, str) or method not in METHODS:
        known = ", ".join(repr(m) for m in METHODS)
        raise PlannerError("method", f"unknown method {method!r}; expected one of {known}")
    if method == "auto":
        return "dp" if moves == "NW" else "dijkstra"
    if method in ("permutation", "dp") and moves != "NW":
        raise PlannerError(
            "method", f"{method!r} works only with moves 'NW' (the paper's monotone moves), "
            f"got moves {moves!r}; use method 'dijkstra' or 'auto'"
        )
    return method
