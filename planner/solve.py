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

The checks of a request's start, goal, objective and method, and ``optimise`` (run a method,
tell overflow from unreachability, make the paths and the front), take any lattice
(:class:`planner.paths.Lattice`): :func:`planner.space.solve.solve_space` runs them on the voxel
lattice.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from planner import graph, lattice, pareto, permutation
from planner.checks import check_integer, is_number
from planner.errors import GridError, PlannerError, UnreachableError
from planner.grid import Grid
from planner.moves import check_moves, lattice_name, node_index
from planner.paths import Lattice, Optimum, Path, make_path

__all__ = ["METHODS", "Path", "Solution", "pareto_front", "solve"]

METHODS = ("auto", "permutation", "dp", "dijkstra")
#: The method that objective="pareto" reports: label-setting, see :mod:`planner.pareto`.
PARETO_METHOD = "pareto-labels"
#: The smallest positive double. Objective weights times this times any edge weight (both at
#: most ~1.8e308) are finite, and so are their sums over any path: a grid whose optimum is
#: infinite becomes finite under this scale exactly when only overflow made it infinite.
OVERFLOW_SCALE = math.ldexp(1.0, -1074)
#: The dp method makes the scalar costs of a window of up to this many nodes whole, and those of
#: a larger one as its sweep reads them (see run_plane): 256 KiB of them, a core's L2 cache.
WHOLE_WINDOW_NODES = 2**15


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
    start_rc, goal_rc = check_endpoints(grid, start, goal, directions, _NOT_NORTH_WEST)
    tie_cap = check_integer("tie_cap", tie_cap, 1)
    max_permutation_paths = check_integer("max_permutation_paths", max_permutation_paths, 1)
    weights, label = objective_weights(grid, objective)
    chosen = choose_method(method, moves)
    return optimise(run_plane, grid, weights, label, chosen, start_rc, goal_rc, directions, moves,
                     tie_cap, max_permutation_paths)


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
    start_rc, goal_rc = check_endpoints(grid, start, goal, directions, _NOT_NORTH_WEST)
    max_labels = check_integer("max_labels", max_labels, 1)
    return front_paths(grid, start_rc, goal_rc, directions, moves, max_labels)


# --------------------------------------------------------------------- shared by every lattice

#: Runs one scalar method: ``run(method, grid, weights, start, goal, directions, tie_cap,
#: max_permutation_paths) -> Optimum`` (:func:`run_plane` on the plane).
Runner = Callable[[str, Lattice, np.ndarray, tuple[int, ...], tuple[int, ...], tuple[str, ...],
                   int, int], Optimum]


def objective_weights(grid: Lattice, objective: object) -> tuple[np.ndarray, str]:
    """``(weights, label)`` of a checked objective, ``"pareto"`` included (its paths and ties
    are those of the combined objective)."""
    if isinstance(objective, str) and objective == "pareto":
        return np.ones(len(grid.objectives)), "pareto"
    return _objective_weights(grid, objective)


def optimise(run: Runner, grid: Lattice, weights: np.ndarray, label: str, chosen: str,
              start: tuple[int, ...], goal: tuple[int, ...], directions: tuple[str, ...],
              moves: str, tie_cap: int, max_permutation_paths: int) -> Solution:
    """The :class:`Solution` of a checked request on any lattice (:mod:`planner.paths`):
    ``run`` finds the optimum, overflow and unreachability are told apart, and the paths (and
    for ``label == "pareto"`` the front) are made. ``moves`` names the move set in errors."""
    # Sums beyond the largest float are an answer, not a fault: they leave an infinite (or,
    # as inf - inf, NaN) optimum, which is named below; numpy need not warn of them.
    with np.errstate(over="ignore", invalid="ignore"):
        best = run(chosen, grid, weights, start, goal, directions, tie_cap,
                   max_permutation_paths)
    if not np.isfinite(best.value):
        # Scaled down, every open edge's cost and every sum is finite, and closed edges stay
        # infinite: a finite optimum then means the sums overflowed, not that no path exists.
        scaled = run(chosen, grid, weights * OVERFLOW_SCALE, start, goal, directions, 1,
                     max_permutation_paths)
        if np.isfinite(scaled.value):
            raise GridError(
                "weights", f"every path from node {grid.node_id(*start)} to node "
                f"{grid.node_id(*goal)} costs more than the largest float (about 1.8e308); "
                "scale the weights down"
            )
        raise _unreachable(grid, start, goal, moves)
    ties = tuple(make_path(grid, start, codes, weights) for codes in best.first)
    front: tuple[Path, ...] = ()
    work = best.edges_relaxed
    if label == "pareto":
        found = pareto.front(grid, start, goal, directions, pareto.DEFAULT_MAX_LABELS)
        front = tuple(make_path(grid, start, codes, weights) for codes in found.codes)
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


def front_paths(grid: Lattice, start: tuple[int, ...], goal: tuple[int, ...],
           directions: tuple[str, ...], moves: str, max_labels: int) -> tuple[Path, ...]:
    """:func:`pareto_front` of a checked request on any lattice."""
    found = pareto.front(grid, start, goal, directions, max_labels)
    if not found.codes:
        raise _unreachable(grid, start, goal, moves)
    weights = np.ones(len(grid.objectives))
    return tuple(make_path(grid, start, codes, weights) for codes in found.codes)


# --------------------------------------------------------------------- running a method

def run_plane(method: str, grid: Grid, weights: np.ndarray, start_rc: tuple[int, int],
         goal_rc: tuple[int, int], directions: tuple[str, ...], tie_cap: int,
         max_permutation_paths: int) -> Optimum:
    (r0, c0), (r1, c1) = start_rc, goal_rc
    if method == "dp":
        # A large window's scalar costs are made as the sweep reads them, with no arrays of
        # the window's size; a small one's whole: it is in cache either way, and the band walk
        # reads an array's edges faster than ScalarCosts makes them one by one.
        large = (r1 - r0 + 1) * (c1 - c0 + 1) > WHOLE_WINDOW_NODES
        scalar_costs = grid.lazy_scalar_costs if large else grid.scalar_costs
        north = scalar_costs("N", weights, slice(r0, r1), slice(c0, c1 + 1))
        west = scalar_costs("W", weights, slice(r0, r1 + 1), slice(c0, c1))
        return lattice.optimum(north, west, tie_cap)
    if method == "permutation":
        window = slice(r0, r1 + 1), slice(c0, c1 + 1)
        north = grid.scalar_costs("N", weights, *window)
        west = grid.scalar_costs("W", weights, *window)
        return permutation.optimum(north, west, tie_cap, max_permutation_paths)
    return graph.optimum(grid, weights, r0 * grid.cols + c0, r1 * grid.cols + c1, directions,
                         tie_cap)


def _unreachable(grid: Lattice, start: tuple[int, ...], goal: tuple[int, ...],
                 moves: str) -> UnreachableError:
    return UnreachableError(
        "goal", f"node {grid.node_id(*goal)} is unreachable from start node "
        f"{grid.node_id(*start)} with moves {moves!r}"
    )


# --------------------------------------------------------------------- validation

def _check_grid(grid: object) -> None:
    if not isinstance(grid, Grid):
        raise PlannerError("grid", f"must be a planner.Grid, got {type(grid).__name__}")


#: The goal of a monotone move set behind its start, on the plane.
_NOT_NORTH_WEST = (
    "node {goal} is not north-west of start node {start} (row and column at least the start's); "
    "moves 'NW' only go north and west, use moves '4' or '8'"
)


def _endpoint(grid: Lattice, name: str, node_id: object) -> tuple[int, ...]:
    """The lattice position (``(row, col)``, ``(layer, row, col)``) of a start or goal id."""
    try:
        index = node_index(grid.shape, name, node_id)
    except GridError:
        raise PlannerError(
            name, f"must be a node id of the {lattice_name(grid.shape)} "
            f"(1..{math.prod(grid.shape)}), got {node_id!r}"
        ) from None
    if grid.blocked[index]:
        raise PlannerError(name, f"node {node_id} is blocked")
    return index


def check_endpoints(grid: Lattice, start: object, goal: object, directions: tuple[str, ...],
               not_ahead: str) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """Start and goal positions (defaults: the first and the last node), checked: ids of the
    lattice, not blocked, distinct, and the goal at or past the start along every axis that no
    move of ``directions`` goes back on (``not_ahead``, formatted with both ids, says why not)."""
    start_at = _endpoint(grid, "start", 1 if start is None else start)
    goal_at = _endpoint(grid, "goal", math.prod(grid.shape) if goal is None else goal)
    if start_at == goal_at:
        raise PlannerError(
            "goal", f"equals start (node {grid.node_id(*start_at)}); a path needs two different "
            "nodes"
        )
    for axis, (a, b) in enumerate(zip(start_at, goal_at, strict=True)):
        if b < a and all(grid.deltas[direction][axis] >= 0 for direction in directions):
            raise PlannerError("goal", not_ahead.format(goal=grid.node_id(*goal_at),
                                                        start=grid.node_id(*start_at)))
    return start_at, goal_at


def _objective_weights(grid: Lattice, objective: object) -> tuple[np.ndarray, str]:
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


def choose_method(method: object, moves: str, monotone: str = "NW",
                   about: str = "the paper's monotone moves") -> str:
    """The method to run: ``"auto"`` is the DP for the ``monotone`` move set (described as
    ``about`` in errors) and Dijkstra for any other; the permutation method and the DP take only
    the monotone move set."""
    if not isinstance(method, str) or method not in METHODS:
        known = ", ".join(repr(m) for m in METHODS)
        raise PlannerError("method", f"unknown method {method!r}; expected one of {known}")
    if method == "auto":
        return "dp" if moves == monotone else "dijkstra"
    if method in ("permutation", "dp") and moves != monotone:
        raise PlannerError(
            "method", f"{method!r} works only with moves {monotone!r} ({about}), "
            f"got moves {moves!r}; use method 'dijkstra' or 'auto'"
        )
    return method
