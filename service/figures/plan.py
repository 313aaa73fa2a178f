"""The plan as the figures read it, once: the request's grid (or a 3-D plan's lattice), every
path as points in metres, the curves rebuilt from the document, the zones and rally points in
the grid's metres, and how paths and costs are written for a person (objectives are read by
:mod:`service.objectives`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from planner import Zone
from planner.bezier import BezierCurve
from planner.curve import Curve, make_curve
from planner.smoothing import PiecewiseCurve
from service.objectives import objective_text, objective_weights
from service.pipeline import build_grid, node_positions
from service.schemas import PlanRequest
from service.zones import planner_zones, request_frame

from .space import Lattice


@dataclass(frozen=True)
class _Route:
    """One path of the plan as the figures need it."""

    nodes: tuple[int, ...]
    costs: Mapping[str, float]
    curvature: Mapping[str, Any] | None
    #: Float64 ``(n, d)``: east, north metres, and up when the plan has an altitude (a 3-D
    #: plan's layers or a 2-D plan's ``grid.up_m``): what its curve is built through.
    position: np.ndarray

    @property
    def points(self) -> np.ndarray:
        """Float64 ``(n, 2)``: east, north metres, what the maps draw (seen from above)."""
        return self.position[:, :2]

    def label(self) -> str:
        return _nodes_text(self.nodes)


class _Plan:
    """A plan document with its request: the grid, and every path as points in metres."""

    def __init__(self, document: Mapping[str, Any], request: PlanRequest | Mapping[str, Any]):
        self.document = document
        self.request = (request if isinstance(request, PlanRequest)
                        else PlanRequest.model_validate(request))
        self.grid = build_grid(self.request)
        self.objectives: tuple[str, ...] = tuple(document["objectives"])
        self.chosen = self._route(document["path"])
        chosen_nodes = self.chosen.nodes
        self.ties = [self._route(p) for p in document.get("ties", ())
                     if tuple(p["nodes"]) != chosen_nodes]
        self.pareto = [self._route(p) for p in document.get("pareto", ())
                       if tuple(p["nodes"]) != chosen_nodes]

    def _route(self, path: Mapping[str, Any]) -> _Route:
        nodes = tuple(int(n) for n in path["nodes"])
        return _Route(nodes=nodes, costs=path["costs"], curvature=path.get("curvature"),
                      position=node_positions(self.request, self.grid, nodes))

    @property
    def is_space(self) -> bool:
        """Whether this is a 3-D plan (its request gives ``grid.layers``)."""
        return self.request.grid.layers is not None

    @cached_property
    def lattice(self) -> Lattice:
        """A 3-D plan's lattice in the mission's frame, the terrain's voxels among the blocked
        ones, as the planner took it."""
        space = self.document["space"]
        terrain = self.request.grid.terrain_m
        return Lattice(blocked=self.grid.blocked, cell_size_m=self.grid.cell_size_m,
                       layer_height_m=space["layer_height_m"], base_alt_m=space["base_alt_m"],
                       terrain_m=None if terrain is None else np.asarray(terrain, np.float64),
                       terrain_clearance_m=space["terrain_clearance_m"])

    @property
    def objective_text(self) -> str:
        return objective_text(self.request.objective)

    def objective_weights(self) -> np.ndarray:
        """Float64 ``(n_objectives,)``: the weights of the scalar the cost map shows; the
        request's objective (the document says only "weighted", not the weights), and the
        plain sum for ``pareto``, which has none."""
        weights = objective_weights(self.request.objective, self.objectives)
        if weights is None:
            return np.ones(len(self.objectives))
        return np.array([float(weights.get(name, 0.0)) for name in self.objectives])

    @cached_property
    def curve_kind(self) -> str:
        return self.document["curve"]["kind"]

    @cached_property
    def chosen_curve(self) -> Curve:
        """The chosen path's curve, rebuilt from the document's own control points: exactly the
        curve whose waypoints are flown."""
        points = np.asarray(self.document["curve"]["control_points"], dtype=np.float64)
        # In every dimension the plan has (an altitude too, if any): the figures draw east and
        # north, and the curvature is the flown curve's own.
        return BezierCurve(points) if self.curve_kind == "bezier" else PiecewiseCurve(points)

    @cached_property
    def zones(self) -> list[Zone]:
        """The request's zones in grid metres, exactly as the planner took them."""
        return planner_zones(self.request.zones, request_frame(self.request))

    @cached_property
    def rally_points(self) -> np.ndarray:
        """Float64 ``(n, 2)``: the rally points in grid metres. They are given on the map, so a
        request without an origin has none to draw (nor a mission to fly them with)."""
        return self._on_grid([point[:2] for point in self.request.rally], "rally")

    @cached_property
    def return_point(self) -> np.ndarray | None:
        """The fence's return point in grid metres, ``(2,)``; None when there is none or no
        origin to place it."""
        point = self.request.fence.return_point
        found = self._on_grid([point[:2]] if point else [], "fence.return_point")
        return found[0] if len(found) else None

    def _on_grid(self, lat_lon: list[tuple[float, float]], field: str) -> np.ndarray:
        frame = request_frame(self.request)
        if not lat_lon or frame.origin is None:
            return np.empty((0, 2))
        return frame.to_grid(lat_lon, field)

    def curve_of(self, route: _Route) -> Curve:
        """The curve through ``route``, built as the pipeline builds the chosen one."""
        if route is self.chosen:
            return self.chosen_curve
        return make_curve(route.position, self.curve_kind, cell_size_m=self.grid.cell_size_m)


def _nodes_text(nodes: Sequence[int], limit: int = 9) -> str:
    """``1→5→6→…→16`` for display; long paths show their ends and their node count."""
    if len(nodes) <= limit:
        return "→".join(str(n) for n in nodes)
    head, tail = "→".join(map(str, nodes[:3])), "→".join(map(str, nodes[-2:]))
    return f"{head}→…→{tail} ({len(nodes)} nodes)"


def _costs_text(costs: Mapping[str, float], objectives: Sequence[str]) -> str:
    return ", ".join(f"{name} {costs[name]:g}" for name in objectives if name in costs)
