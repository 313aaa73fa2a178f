"""One entry point for the voxel lattice: :func:`planner.solve` with altitude layers.

``solve_space(grid, objective, method, moves=...)`` minimises one scalar objective over the paths
of a :class:`~planner.space.grid.SpaceGrid` from ``start`` to ``goal``; objectives, ties, the
:class:`~planner.solve.Solution` and every error are :func:`planner.solve`'s, from the same code
(:mod:`planner.solve`'s checks and its ``optimise`` take any lattice). The move sets are
:data:`~planner.space.moves.MOVE_SETS_3D`'s:

* ``"NWU"``: north, west and up, the paper's monotone moves plus climbing. The goal is at or
  above the start in layer, row and column. Every method: ``"permutation"`` (every arrangement
  of ``{N^a, W^b, U^c}``, :mod:`planner.space.permutation`), ``"dp"`` (the exact lattice DP,
  :mod:`planner.space.lattice`) and ``"dijkstra"``; ``"auto"`` is the DP.
* ``"NWUD"``: monotone in the plane (goal at or north-west of the start), free in altitude;
  ``"6"`` and ``"26"``: the face and all neighbours. Dijkstra (:mod:`planner.graph`), which
  ``"auto"`` picks.

``objective="pareto"`` adds the whole front (:mod:`planner.pareto`, Martins' label-setting for
every 3-D move set), one path per cost vector, the lexicographically first by moves.

A lattice of one layer is the plane: once the request is checked as a 3-D one, it is solved by
:func:`planner.solve`'s own code on :meth:`SpaceGrid.plane() <planner.space.grid.SpaceGrid.plane>`
with the plane's move set :data:`~planner.space.moves.PLANE_MOVES` (the ids coincide), so it gets
exactly the 2-D answer.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from planner import graph, pareto
from planner.checks import check_integer
from planner.errors import PlannerError
from planner.paths import Optimum, Path, flat_index
from planner.solve import (
    Solution,
    check_endpoints,
    choose_method,
    front_paths,
    objective_weights,
    optimise,
    run_plane,
)
from planner.space import lattice, permutation
from planner.space.grid import SpaceGrid
from planner.space.moves import PLANE_MOVES, check_moves_3d

__all__ = ["solve_space", "space_pareto_front"]

#: The monotone move set, which the permutation method and the DP take, and how errors call it.
MONOTONE = "NWU"
MONOTONE_ABOUT = "the paper's monotone moves plus climbing"

#: Why a goal is not ahead of the start, per move set with a monotone axis (formatted with both
#: ids by planner.solve's endpoint check).
NOT_AHEAD = {
    "NWU": (
        "node {goal} is not north-west of and at or above start node {start} (layer, row and "
        "column at least the start's); moves 'NWU' only go north, west and up, use moves "
        "'NWUD', '6' or '26'"
    ),
    "NWUD": (
        "node {goal} is not north-west of start node {start} (row and column at least the "
        "start's); moves 'NWUD' only go north and west in the plane, use moves '6' or '26'"
    ),
}


def solve_space(
    grid: SpaceGrid,
    objective: str | Mapping[str, float] = "combined",
    method: str = "auto",
    *,
    start: int | None = None,
    goal: int | None = None,
    moves: str = "NWU",
    tie_cap: int = 16,
    max_permutation_paths: int = 5_000_000,
) -> Solution:
    """The optimal paths from ``start`` (default voxel 1) to ``goal`` (default the last voxel,
    top layer); :func:`planner.solve` on the voxel lattice (module docstring).

    Raises :class:`~planner.errors.PlannerError` naming the bad argument,
    :class:`~planner.errors.UnreachableError` when no path exists,
    :class:`~planner.errors.GridError` naming ``weights`` when every path's total overflows, and
    :class:`~planner.errors.TooManyPathsError` when the permutation method would examine more
    than ``max_permutation_paths`` paths.
    """
    _check_grid(grid)
    directions = check_moves_3d(moves)
    start_at, goal_at = check_endpoints(grid, start, goal, directions, NOT_AHEAD.get(moves, ""))
    tie_cap = check_integer("tie_cap", tie_cap, 1)
    max_permutation_paths = check_integer("max_permutation_paths", max_permutation_paths, 1)
    weights, label = objective_weights(grid, objective)
    chosen = choose_method(method, moves, MONOTONE, MONOTONE_ABOUT)  # checked in 3-D
    if grid.layers == 1:  # the plane's request, chosen by the plane's rule
        flat = grid.plane()
        return optimise(
            run_plane, flat, weights, label, choose_method(method, PLANE_MOVES[moves]),
            start_at[1:], goal_at[1:], flat.directions(PLANE_MOVES[moves]), moves, tie_cap,
            max_permutation_paths,
        )
    return optimise(_run, grid, weights, label, chosen, start_at, goal_at, directions, moves,
                    tie_cap, max_permutation_paths)


def space_pareto_front(
    grid: SpaceGrid,
    *,
    start: int | None = None,
    goal: int | None = None,
    moves: str = "NWU",
    max_labels: int = pareto.DEFAULT_MAX_LABELS,
) -> tuple[Path, ...]:
    """Every non-dominated path from ``start`` to ``goal``, one per cost vector (the
    lexicographically first by moves), sorted by cost vector; ``Path.scalar`` is the combined
    sum. :func:`planner.pareto_front` on the voxel lattice; one layer is the plane's front."""
    _check_grid(grid)
    directions = check_moves_3d(moves)
    start_at, goal_at = check_endpoints(grid, start, goal, directions, NOT_AHEAD.get(moves, ""))
    max_labels = check_integer("max_labels", max_labels, 1)
    if grid.layers == 1:
        flat = grid.plane()
        return front_paths(flat, start_at[1:], goal_at[1:], flat.directions(PLANE_MOVES[moves]),
                           moves, max_labels)
    return front_paths(grid, start_at, goal_at, directions, moves, max_labels)


def _run(method: str, grid: SpaceGrid, weights: np.ndarray, start: tuple[int, ...],
         goal: tuple[int, ...], directions: tuple[str, ...], tie_cap: int,
         max_permutation_paths: int) -> Optimum:
    """One scalar method on the lattice (:data:`planner.solve.Runner`). The monotone methods
    read the window from start to goal: float64 ``(L, R, C)`` costs of leaving each of its
    voxels by N, W and U."""
    if method in ("dp", "permutation"):
        window = tuple(slice(a, b + 1) for a, b in zip(start, goal, strict=True))
        north, west, up = (grid.scalar_costs(d, weights, window) for d in ("N", "W", "U"))
        if method == "dp":
            return lattice.optimum(north, west, up, tie_cap)
        return permutation.optimum(north, west, up, tie_cap, max_permutation_paths)
    return graph.optimum(grid, weights, flat_index(grid.shape, start),
                         flat_index(grid.shape, goal), directions, tie_cap)


def _check_grid(grid: object) -> None:
    if not isinstance(grid, SpaceGrid):
        raise PlannerError(
            "grid", f"must be a planner.space.SpaceGrid, got {type(grid).__name__}"
        )
