"""From a plan request to a plan document: the one composition of planner and mavlink.

``curveplan plan`` and ``POST /plan`` both call :func:`make_plan`, so they serve the same
document for the same request.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

import planner
from mavlink.mission import Mission, build_mission, mission_from_dict, mission_to_dict
from mavlink.mission.files import PlanFile, dumps_geojson, dumps_plan, dumps_waypoints
from mavlink.mission.geo import Origin
from planner.arclength import Waypoints
from planner.climb import check_climb
from planner.curve import CurveError
from planner.moves import DIRECTION_ORDER, MOVE_SETS
from planner.space.grid import SpaceGrid
from planner.space.moves import DIRECTION_ORDER_3D, MOVE_SETS_3D
from planner.space.solve import solve_space
from planner.tiebreak import CurveReport, rank_by_curvature
from service.objectives import planner_objective
from service.schemas import MAX_OBJECTIVES, PlanRequest
from service.space import base_alt_m, build_space_grid, space_document
from service.zone_specs import VehicleSpec
from service.zones import (
    apply_request_zones,
    banded_check,
    clear_of,
    closes_anything,
    min_turn_radius,
    request_fence,
    request_rally,
    solve_around,
    space_violations,
    zones_document,
)


@dataclass(frozen=True)
class Limits:
    """What one request may ask for; the service's settings fill these in."""

    max_grid_nodes: int = 4_000_000
    max_permutation_paths: int = 5_000_000
    max_waypoints: int = 100_000
    # A profile is drawn, not flown: 10 000 points are five times a 4K screen's width, and
    # their document some 0.8 MB (10**6 took 6 s and 82 MB).
    max_profile_samples: int = 10_000

    @property
    def max_weight_cells(self) -> int:
        """The edge weights a grid may hold (nodes x objectives x directions): what the plane
        holds at most, 8 objectives in 8 directions on the largest grid (2 GB of float64). A
        lattice of 26 directions reaches it on a third of the nodes."""
        return WEIGHT_CELLS_PER_NODE * self.max_grid_nodes

    @property
    def max_zone_nodes(self) -> int:
        """The grid nodes the zones' windows may hold in all: each zone is tested over the nodes
        near it, so ten zones as large as the largest grid cost some ten times its planning."""
        return ZONE_COVER * self.max_grid_nodes


#: How many times over the zones may cover the largest grid (see Limits.max_zone_nodes).
ZONE_COVER = 10
#: Weights per node the largest grid may hold (see Limits.max_weight_cells).
WEIGHT_CELLS_PER_NODE = MAX_OBJECTIVES * len(DIRECTION_ORDER)


def weight_cells(request: PlanRequest, nodes: int) -> int:
    """The most edge weights the request's grid can hold, known before any is read: its nodes
    times its objectives (the energy model's included) times the directions its weights may
    give (the move set's for random weights, those given for arrays, at most one a listed edge
    for edges)."""
    weights, spatial = request.weights, request.grid.layers is not None
    all_directions = len(DIRECTION_ORDER_3D if spatial else DIRECTION_ORDER)
    if weights.random is not None:
        objectives = len(weights.random.objectives)
        directions = len((MOVE_SETS_3D if spatial else MOVE_SETS)[request.moves])
    elif weights.arrays is not None:
        objectives = len(weights.arrays)
        directions = max((len(given) for given in weights.arrays.values()), default=0)
    else:
        objectives = len({name for edge in weights.edges for name in edge.cost})
        directions = min(all_directions, len(weights.edges))
    return nodes * (objectives + (request.energy is not None)) * directions


def build_grid(request: PlanRequest) -> planner.Grid | SpaceGrid:
    """The request's grid and weights as a :class:`planner.Grid` (which validates them), or its
    voxel lattice (:func:`service.space.build_space_grid`) when the request has layers."""
    if request.grid.layers is not None:
        return build_space_grid(request)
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


def node_positions(request: PlanRequest, grid: planner.Grid | SpaceGrid,
                   nodes: tuple[int, ...]) -> np.ndarray:
    """East/north metres of ``nodes``, ``(n, 2)``; ``(n, 3)`` with their height when the request
    gives ``grid.up_m`` or layers (one layer is the plane: ``(n, 2)``, so it flies as the plane
    does)."""
    positions = grid.positions(nodes)
    if isinstance(grid, SpaceGrid):
        return positions if grid.layers > 1 else positions[:, :2]
    if request.grid.up_m is None:
        return positions
    rows, cols = np.divmod(np.asarray(nodes) - 1, grid.cols)
    return np.column_stack([positions, np.asarray(request.grid.up_m)[rows, cols]])


def check_heights(request: PlanRequest) -> None:
    up = request.grid.up_m
    rows, cols = request.grid.rows, request.grid.cols
    if up is not None and (len(up) != rows or any(len(row) != cols for row in up)):
        raise planner.GridError("grid.up_m", f"expected {rows} rows of {cols} heights each")


def vehicle_document(vehicle: VehicleSpec, report: CurveReport,
                     cell_size_m: float) -> dict[str, Any]:
    """The plan document's ``"vehicle"``: the flown curve against each limit the request gives,
    the turn radius (its fields null without one) and the climb and descent (``climb``)."""
    turns: dict[str, Any] = {"min_turn_radius_m": None, "curve_min_radius_m": None, "ok": True,
                             "tighter": []}
    if vehicle.limits_turns:
        turns = planner.check_turns(report, min_turn_radius(vehicle),
                                    cell_size_m=cell_size_m).as_dict()
    climb = None
    if vehicle.limits_climb:
        climb = check_climb(report, vehicle.max_climb_deg, vehicle.max_descent_deg).as_dict()
    return turns | {"ok": turns["ok"] and (climb is None or climb["ok"]), "climb": climb}


def path_document(path: planner.Path) -> dict[str, Any]:
    return {"nodes": list(path.nodes), "moves": path.moves, "costs": dict(path.costs)}


def build_request_mission(request: PlanRequest, waypoints: Waypoints) -> Mission | None:
    """The MAVLink mission that flies ``waypoints``, or None when the request has no origin."""
    if request.origin is None:
        return None
    spec = request.mission
    # With layers the waypoints' up is their layer's height, above layer 0 at base_alt_m.
    altitude_m = spec.altitude_m if request.grid.layers is None else base_alt_m(request)
    return build_mission(
        waypoints.position,
        Origin(request.origin.lat, request.origin.lon, request.origin.alt_m),
        altitude_m=altitude_m,
        rotation_deg=request.rotation_deg,
        takeoff=spec.takeoff,
        speed_mps=spec.speed_mps,
        end=spec.end,
        acceptance_radius_m=spec.acceptance_radius_m,
        flavour=spec.flavour,
    )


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
    spec = request.grid
    sizes = (spec.rows, spec.cols) if spec.layers is None else (spec.layers, spec.rows, spec.cols)
    nodes = math.prod(sizes)
    if nodes > limits.max_grid_nodes:
        raise planner.GridError(
            "grid", f"{' x '.join(map(str, sizes))} = {nodes} nodes exceed "
            f"the limit of {limits.max_grid_nodes}"
        )
    cells = weight_cells(request, nodes)
    if cells > limits.max_weight_cells:
        raise planner.GridError(
            "weights", f"{nodes} nodes x objectives x directions = {cells} edge weights exceed "
            f"the limit of {limits.max_weight_cells}; use fewer objectives, moves or nodes"
        )
    samples = request.curve.profile_samples
    if samples > limits.max_profile_samples:
        raise CurveError(
            "curve.profile_samples",
            f"asks for {samples} samples, more than the limit of {limits.max_profile_samples}",
        )
    check_heights(request)
    watch = _Stopwatch()
    fence = rally = None
    if request.zones or request.rally or request.fence.return_point is not None:
        # First: a fence the vehicle cannot take is refused before any planning is spent.
        with watch.stage("fence"):
            fence, rally = request_fence(request), request_rally(request)
    with watch.stage("grid"):
        grid = build_grid(request)
    zoned = None
    if request.zones:
        with watch.stage("zones"):
            zoned = apply_request_zones(request, grid, limits.max_zone_nodes)
    with watch.stage("solve"):
        solve_arguments = {
            "objective": planner_objective(request.objective),
            "method": request.method,
            "tie_cap": request.tie_cap,
            "max_permutation_paths": limits.max_permutation_paths,
        }
        if zoned is not None:
            solution = solve_around(zoned, request, **solve_arguments)
        else:
            solver = solve_space if isinstance(grid, SpaceGrid) else planner.solve
            solution = solver(grid, start=request.start, goal=request.goal, moves=request.moves,
                              **solve_arguments)
    with watch.stage("curve"):
        # The paper's section 4.2: equally cheap paths are told apart by their curves.
        candidates = [node_positions(request, grid, path.nodes) for path in solution.ties]
        tie_break = rank_by_curvature(
            candidates,
            kind=request.curve.kind,
            cell_size_m=grid.cell_size_m,
            profile_samples=request.curve.profile_samples,
        )
        flight = None
        # The zones on the map; in 3-D also those with altitude bounds, and the terrain.
        walls = () if zoned is None else clear_of(zoned)
        in_space = space_violations(request, zoned)
        if closes_anything(walls) or in_space is not None:
            # A curve cuts corners: it may enter a zone the path keeps out of, or dip under the
            # terrain's clearance the path's voxels keep.
            flight = planner.fly_clear(
                tie_break, candidates, walls, kind=request.curve.kind,
                cell_size_m=grid.cell_size_m, profile_samples=request.curve.profile_samples,
                margin_m=request.margin_m, also=in_space,
            )
        flown = tie_break.winner if flight is None else flight.tie
        chosen = tie_break.reports[flown] if flight is None else flight.report
        banded = () if zoned is None else banded_check(zoned, chosen)
        curve = chosen.as_dict()
        # The flown curve itself, for maps (GeoJSON) and figures: as many points as the profile.
        curve["points"] = chosen.curve.evaluate(
            np.linspace(0.0, 1.0, request.curve.profile_samples)
        ).tolist()
        vehicle = (None if request.vehicle is None
                   else vehicle_document(request.vehicle, chosen, grid.cell_size_m))
    with watch.stage("waypoints"):
        waypoints = chosen.curve.sample(
            spacing_m=request.waypoints.spacing_m,
            count=request.waypoints.count,
            max_waypoints=limits.max_waypoints,
        )
    with watch.stage("mission"):
        mission = build_request_mission(request, waypoints)
    ties = [
        path_document(path) | {"curvature": report.summary.as_dict()}
        for path, report in zip(solution.ties, tie_break.reports, strict=True)
    ]
    return {
        "path": ties[flown],
        "ties": ties,
        "tie_break": {
            "winner": tie_break.winner,
            "order": list(tie_break.order),
            "decided_by": tie_break.decided_by,
        },
        "tie_count": solution.tie_count,
        "ties_capped": solution.ties_capped,
        "pareto": [path_document(p) for p in solution.pareto],
        "objectives": list(grid.objectives),
        "objective": solution.objective,
        "method": solution.method,
        "paths_examined": solution.paths_examined,
        "edges_relaxed": solution.edges_relaxed,
        "curve": curve,
        "waypoints": waypoints.as_dict(),
        "waypoint_spacing_m": waypoints.spacing_m,
        "origin": None if request.origin is None else request.origin.model_dump(),
        "rotation_deg": request.rotation_deg,
        "mission": None if mission is None else mission_to_dict(mission),
        "fence": None if fence is None else mission_to_dict(fence),
        "rally": None if rally is None else mission_to_dict(rally),
        "zones": (None if zoned is None
                  else zones_document(zoned, flight, request.margin_m, banded)),
        "vehicle": vehicle,
        "space": (space_document(request, grid, chosen, flight) if isinstance(grid, SpaceGrid)
                  else None),
        "timings_ms": watch.ms,
    }


#: The mission files of a plan: extension -> media type.
MISSION_FILES = {
    "waypoints": "text/plain; charset=utf-8",
    "plan": "application/json",
    "geojson": "application/geo+json",
}


def stored_missions(document: Mapping[str, Any]) -> PlanFile | None:
    """A plan document's mission, fence and rally points (what its ``.plan`` holds), or None
    when it has no mission (its request had no origin). Documents stored before plans carried
    fences have neither."""
    if document.get("mission") is None:
        return None
    fence, rally = document.get("fence"), document.get("rally")
    return PlanFile(
        mission_from_dict(document["mission"]),
        None if fence is None else mission_from_dict(fence),
        None if rally is None else mission_from_dict(rally),
    )


def mission_file(document: Mapping[str, Any], fmt: str) -> str | None:
    """A plan document's mission as the text of a ``mission.<fmt>`` file (see
    :data:`MISSION_FILES`), or None when the plan has no mission (its request had no origin).
    The ``.plan`` and the GeoJSON carry the fence and rally points as well (QGC WPL 110 holds a
    flight plan only), the GeoJSON the flown curve too."""
    missions = stored_missions(document)
    if missions is None:
        return None
    if fmt == "waypoints":
        return dumps_waypoints(missions.mission)
    if fmt == "plan":
        return dumps_plan(missions.mission, fence=missions.fence, rally=missions.rally)
    if fmt == "geojson":
        origin = document["origin"]
        return dumps_geojson(
            missions.mission,
            curve_enu=document["curve"]["points"],
            origin=Origin(origin["lat"], origin["lon"], origin["alt_m"]),
            rotation_deg=document["rotation_deg"],
            fence=missions.fence,
            rally=missions.rally,
        )
    raise ValueError(f"format: unknown mission file format {fmt!r}; known: {list(MISSION_FILES)}")
