"""A request with ``grid.layers``: its voxel lattice, how it is solved, and what its plan says.

The lattice (:class:`planner.space.SpaceGrid`) gets the request's weights, its blocked voxels,
the voxels the terrain closes (every voxel below the ground plus ``terrain_clearance_m``) and,
with ``energy``, the derived objective ``energy``. Altitudes are the mission's: metres above
home, layer ``l`` at ``base_alt_m + l * layer_height_m``.
"""

from __future__ import annotations

from typing import Any

from planner.clearance import Flight
from planner.space.energy import EnergyModel
from planner.space.grid import SpaceGrid, terrain_blocked
from planner.space.terrain import TerrainClearance, terrain_clearance
from planner.tiebreak import CurveReport
from service.schemas import PlanRequest


def base_alt_m(request: PlanRequest) -> float:
    """Layer 0's altitude above home: ``grid.base_alt_m``, by default ``mission.altitude_m``."""
    given = request.grid.base_alt_m
    return request.mission.altitude_m if given is None else given


def layer_height_m(request: PlanRequest) -> float:
    """The height between layers: ``grid.layer_height_m``, by default the cell size (cubes)."""
    given = request.grid.layer_height_m
    return request.grid.cell_size_m if given is None else given


def build_space_grid(request: PlanRequest) -> SpaceGrid:
    """The request's voxel lattice, its weights, blocked voxels, terrain and energy applied."""
    spec, weights = request.grid, request.weights
    assert spec.layers is not None
    shape = (spec.layers, spec.rows, spec.cols)
    common = {"blocked": tuple(request.blocked), "cell_size_m": spec.cell_size_m,
              "layer_height_m": layer_height_m(request)}
    if weights.edges is not None:
        edges = [(edge.from_, edge.to, edge.cost) for edge in weights.edges]
        grid = SpaceGrid.from_edges(*shape, edges, **common)
    elif weights.arrays is not None:
        grid = SpaceGrid.from_arrays(*shape, weights.arrays, **common)
    else:
        rand = weights.random
        grid = SpaceGrid.random(*shape, tuple(rand.objectives), low=rand.low, high=rand.high,
                                seed=rand.seed, moves=request.moves, **common)
    if spec.terrain_m is not None:
        grid = grid.with_blocked(terrain_blocked(
            spec.terrain_m, spec.layers, grid.layer_height_m, base_alt_m(request),
            spec.terrain_clearance_m, shape=(spec.rows, spec.cols),
        ))
    if request.energy is not None:
        grid = grid.with_energy(EnergyModel(**request.energy.model_dump()))
    return grid


def terrain_check(request: PlanRequest, report: CurveReport) -> TerrainClearance | None:
    """How high ``report``'s curve flies above the request's terrain; None without terrain."""
    spec = request.grid
    if spec.terrain_m is None:
        return None
    return terrain_clearance(report, spec.terrain_m, base_alt_m=base_alt_m(request),
                             cell_size_m=spec.cell_size_m, clearance_m=spec.terrain_clearance_m)


def space_document(request: PlanRequest, grid: SpaceGrid, flown: CurveReport,
                   flight: Flight | None) -> dict[str, Any]:
    """The plan document's ``"space"``: the lattice's altitudes, how many voxels are closed,
    how high the flown curve stays above the terrain (null without terrain), and the curves
    tried to keep it clear of the terrain and the zones (``fallback``, ``attempts``)."""
    spec = request.grid
    terrain = terrain_check(request, flown)
    return {
        "layers": grid.layers,
        "layer_height_m": grid.layer_height_m,
        "base_alt_m": base_alt_m(request),
        "terrain_clearance_m": spec.terrain_clearance_m,
        "blocked_voxels": int(grid.blocked.sum()),
        "terrain": None if terrain is None else terrain.as_dict(),
        "fallback": flight.fallback if flight else None,
        "attempts": [attempt.as_dict() for attempt in flight.attempts] if flight else [],
    }
