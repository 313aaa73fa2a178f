"""The paper's figures for a plan, drawn with matplotlib's headless renderers.

Four figures, each named as the routes and ``--out DIR`` name their files:

* ``grid`` (the paper's Figures 2-5): the weighted grid, nodes numbered as the paper numbers
  them, every edge weight written on its edge when the grid is small and a colour map of the
  chosen objective's cost when it is not, blocked nodes, the chosen path, and tied paths and
  Pareto alternatives in their own styles.
* ``curve`` (Figures 1, 3 and 6): the curve inside its control polygon and convex hull, and the
  waypoints sampled along it.
* ``curvature`` (Figure 7): :math:`\\kappa` against the curve parameter and against arc length,
  one profile per tied path on shared axes with the chosen one highlighted.
* ``pareto``: the Pareto front, one objective against another, the chosen path labelled.

:func:`build_figure` returns the :class:`matplotlib.figure.Figure` (tests read what it contains);
:func:`render` turns it into PNG or SVG bytes that are identical for the same plan, every time.

Big grids are drawn with one artist per kind of thing (an image for the cost map, one
collection for all alternative paths), never one artist per edge: a 100 x 100 grid has 20,000
edges and stays well under a second to draw.
"""

from __future__ import annotations

import io
import math
import os
import threading
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon
from scipy.spatial import ConvexHull, QhullError

from planner.bezier import BezierCurve
from planner.curvature import CURVATURE_ZERO_RTOL
from planner.curve import Curve, make_curve
from planner.grid import DIRECTIONS
from planner.smoothing import PiecewiseCurve
from service.pipeline import build_grid
from service.schemas import PlanRequest, WeightedObjective

#: Figure names in the order a page shows them.
FIGURE_NAMES = ("grid", "curve", "curvature", "pareto")
#: Output formats and their media types.
MEDIA_TYPES = {"png": "image/png", "svg": "image/svg+xml"}

#: Weights are written on the edges only while they stay legible: the paper's 4 x 4 grid has 24
#: edges, an 8 x 8 one 112; past this many labels they overlap at any sensible figure size.
EDGE_LABEL_MAX_EDGES = 120
#: Node ids are written inside their circles up to a 12 x 12 grid; beyond, they are unreadable.
NODE_LABEL_MAX_NODES = 144
#: Waypoints are numbered on the curve figure only when there are few enough to read.
WAYPOINT_LABEL_MAX = 40
#: Tied curvature profiles drawn in colours of their own, each with a legend entry; past this
#: many the legend would be longer than the plot.
PROFILE_LEGEND_MAX = 6
#: Samples per smooth piece of a curve (between its breakpoints) when drawing it or its
#: curvature: a piecewise curve's corners are short, and evenly spaced samples would step over
#: them; at least :data:`MIN_DRAW_SAMPLES` in all, so a long single Bézier is smooth too.
SAMPLES_PER_PIECE = 12
MIN_DRAW_SAMPLES = 400

#: Page geometry in inches. The layout is computed here rather than by matplotlib's constrained
#: layout, which measures every text twice per save and would double the drawing time.
FIGURE_WIDTH_IN = 6.4
MARGIN_LEFT_IN, MARGIN_RIGHT_IN, MARGIN_TOP_IN = 0.85, 0.3, 0.45
AXIS_LABELS_IN = 0.6  # tick labels and the axis label under a panel
COLORBAR_IN = 1.15  # the colour bar, its ticks and its label, right of the panel
LEGEND_ROW_IN = 0.24
GRID_PANEL_IN = 4.9  # the map panels (grid, curve)
#: Titles sit just above their panel at a fixed height: matplotlib's automatic title placement
#: measures the tick labels on every draw, a fifth of the drawing time.
TITLE_Y = 1.01

PNG_DPI = 110
#: Salt for the SVG writer's element ids, so they depend on the content only (deterministic).
SVG_HASH_SALT = "curveplan"

CHOSEN_COLOUR = "#d62728"  # the paper draws its shortest path in red
TIE_COLOUR = "#1f77b4"
PARETO_COLOUR = "#9467bd"
POLYGON_COLOUR = "#1f77b4"  # the paper's blue dotted control polygon and blue control points
EDGE_COLOUR = "#9a9a9a"
BLOCKED_COLOUR = "#303030"
START_COLOUR = "#2ca02c"
GOAL_COLOUR = "#111111"
COST_CMAP = "YlGn"
#: Distinct colours for tied profiles other than the chosen one (red is the chosen path's).
OTHER_PROFILE_COLOUR = "#8a8a8a"
PROFILE_COLOURS = ("#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
                   "#bcbd22", "#7f7f7f")

# matplotlib's renderers share state (the text cache, rcParams), so one figure is saved at a time.
_SAVE_LOCK = threading.Lock()


class FigureError(ValueError):
    """A figure cannot be drawn; the message names the figure (or format) and the reason."""


class UnknownFigureError(FigureError):
    """The name or format is not one curveplan draws."""


class FigureNotApplicableError(FigureError):
    """The figure exists but does not apply to this plan (e.g. ``pareto`` for ``combined``)."""


# --------------------------------------------------------------------------- the plan, read once


@dataclass(frozen=True)
class _Route:
    """One path of the plan as the figures need it."""

    nodes: tuple[int, ...]
    costs: Mapping[str, float]
    curvature: Mapping[str, Any] | None
    points: np.ndarray  # (n, 2) east, north metres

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
                      points=self.grid.positions(nodes))

    @property
    def objective_text(self) -> str:
        return objective_text(self.request.objective)

    def objective_weights(self) -> np.ndarray:
        """Float64 ``(n_objectives,)``: the weights of the scalar the cost map shows; the
        request's objective (the document says only "weighted", not the weights), and the
        plain sum for ``combined`` and ``pareto``."""
        objective = self.request.objective
        if isinstance(objective, WeightedObjective):
            return np.array([float(objective.weighted.get(name, 0.0)) for name in self.objectives])
        if objective in self.objectives:
            return np.array([float(name == objective) for name in self.objectives])
        return np.ones(len(self.objectives))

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

    def curve_of(self, route: _Route) -> Curve:
        """The curve through ``route``, built as the pipeline builds the chosen one."""
        if route is self.chosen:
            return self.chosen_curve
        return make_curve(route.points, self.curve_kind, cell_size_m=self.grid.cell_size_m)


# --------------------------------------------------------------------------- shared drawing bits


def objective_text(objective: object) -> str:
    """A request's objective as a person reads it: ``combined``, ``time``, or
    ``weighted 0.7 × distance + 0.3 × time``."""
    if isinstance(objective, WeightedObjective):
        objective = objective.weighted
    elif isinstance(objective, Mapping):
        objective = objective.get("weighted", objective)
    if isinstance(objective, Mapping):
        return "weighted " + " + ".join(f"{w:g} × {name}" for name, w in objective.items())
    return str(objective)


def drawing_parameters(curve: Curve) -> np.ndarray:
    """Increasing parameters ``(m,)`` from 0 to 1 that resolve every piece of ``curve``:
    :data:`SAMPLES_PER_PIECE` per piece, refined evenly to at least :data:`MIN_DRAW_SAMPLES`."""
    breaks = np.asarray(curve.breakpoints, dtype=np.float64)
    per_piece = max(SAMPLES_PER_PIECE, math.ceil(MIN_DRAW_SAMPLES / (len(breaks) - 1)))
    u = np.linspace(0.0, 1.0, per_piece, endpoint=False)
    t = (breaks[:-1, None] + np.diff(breaks)[:, None] * u).ravel()
    return np.append(t, 1.0)


def _nodes_text(nodes: Sequence[int], limit: int = 9) -> str:
    """``1→5→6→…→16`` for display; long paths show their ends and their node count."""
    if len(nodes) <= limit:
        return "→".join(str(n) for n in nodes)
    head, tail = "→".join(map(str, nodes[:3])), "→".join(map(str, nodes[-2:]))
    return f"{head}→…→{tail} ({len(nodes)} nodes)"


def _costs_text(costs: Mapping[str, float], objectives: Sequence[str]) -> str:
    return ", ".join(f"{name} {costs[name]:g}" for name in objectives if name in costs)


def _segments(routes: Iterable[_Route]) -> list[np.ndarray]:
    return [route.points for route in routes]


def _new_figure(panels: int = 1) -> tuple[Figure, list[Any]]:
    """A bare Figure (not pyplot: no global registry, no GUI backend, safe in a server) with
    ``panels`` axes stacked vertically; :func:`_arrange` sizes and places them at the end."""
    fig = Figure(figsize=(FIGURE_WIDTH_IN, 6.0), dpi=PNG_DPI)
    return fig, [fig.add_axes((0.1, 0.1, 0.8, 0.8)) for _ in range(panels)]


def _arrange(fig: Figure, axes: Sequence[Any], handles: Sequence[Any], *, panel_height: float,
             columns: int = 2, fontsize: float = 9.0, colorbar: Any = None,
             row_lines: int = 1) -> None:
    """Stack ``axes`` (each ``panel_height`` inches tall) above a legend of ``handles`` in
    ``columns`` (labels of up to ``row_lines`` lines), grow the figure to fit, and put the
    colour bar's axes right of the panel."""
    legend_rows = math.ceil(len(handles) / columns)
    legend_h = legend_rows * row_lines * LEGEND_ROW_IN * fontsize / 9.0 + 0.15
    n = len(axes)
    height = MARGIN_TOP_IN + n * panel_height + n * AXIS_LABELS_IN + legend_h + 0.1
    right = MARGIN_RIGHT_IN + (COLORBAR_IN if colorbar is not None else 0.0)
    fig.set_size_inches(FIGURE_WIDTH_IN, height)
    width = FIGURE_WIDTH_IN - MARGIN_LEFT_IN - right
    for i, ax in enumerate(axes):
        top = MARGIN_TOP_IN + i * (panel_height + AXIS_LABELS_IN)
        bottom = height - top - panel_height
        ax.set_position((MARGIN_LEFT_IN / FIGURE_WIDTH_IN, bottom / height,
                         width / FIGURE_WIDTH_IN, panel_height / height))
    if colorbar is not None:
        bottom = height - MARGIN_TOP_IN - panel_height
        colorbar.set_position(((FIGURE_WIDTH_IN - right + 0.15) / FIGURE_WIDTH_IN,
                               bottom / height, 0.18 / FIGURE_WIDTH_IN, panel_height / height))
    fig.legend(handles=list(handles), loc="lower center", bbox_to_anchor=(0.5, 0.05 / height),
               ncols=columns, frameon=False, fontsize=fontsize)


def _axes_in_metres(ax: Any, *, over_image: bool = False) -> None:
    """Axes in metres at equal scales. Over an image the panel shrinks to the image (and no
    grid lines cross it); otherwise the limits widen so the panel keeps its place."""
    ax.set_xlabel("east of node 1 (m)")
    ax.set_ylabel("north of node 1 (m)")
    ax.set_aspect("equal", adjustable="box" if over_image else "datalim")
    if not over_image:
        ax.grid(True, color="#ececec", linewidth=0.6, zorder=0)


def _start_goal_markers(ax: Any, nodes: Sequence[int], points: np.ndarray,
                        *, ring: bool = False) -> list[Line2D]:
    """Start and goal markers, returning their legend handles; ``ring`` draws them as rings
    around numbered node circles, so the numbers stay readable."""
    shapes = (("o", 21), ("o", 21)) if ring else (("^", 10), ("*", 14))
    legend = []
    for (marker, size), point, colour, gid, what in zip(
        shapes, points[[0, -1]], (START_COLOUR, GOAL_COLOUR), ("start", "goal"),
        (f"start (node {nodes[0]})", f"goal (node {nodes[-1]})"), strict=True,
    ):
        style = ({"markerfacecolor": "none", "markeredgecolor": colour, "markeredgewidth": 2.6}
                 if ring else {"color": colour, "markeredgecolor": "white"})
        (marker_line,) = ax.plot(*point, marker=marker, markersize=size, linestyle="none",
                                 zorder=8, gid=gid, label=what, **style)
        # A ring sized to circle a node would dwarf the legend's other entries.
        legend.append(Line2D([], [], marker=marker, markersize=10, linestyle="none", label=what,
                             **style) if ring else marker_line)
    return legend


# --------------------------------------------------------------------------- grid and path

_REVERSE = {"N": "S", "S": "N", "W": "E", "E": "W", "NW": "SE", "SE": "NW", "NE": "SW",
            "SW": "NE"}


def _edge_segments(plan: _Plan) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Every existing edge of the request's move set: segments ``(m, 2, 2)`` (tail, head in
    metres), their weights ``(m, n_objectives)`` and the direction of each."""
    grid = plan.grid
    rows, cols = np.mgrid[0:grid.rows, 0:grid.cols]
    cell = grid.cell_size_m
    segments, costs, directions = [], [], []
    for direction in grid.directions(plan.request.moves):
        values = grid.edge_costs.get(direction)
        if values is None:
            continue
        present = ~np.isnan(values[0])
        drow, dcol = DIRECTIONS[direction]
        r, c = rows[present], cols[present]
        tail = np.column_stack([-c * cell, r * cell])
        head = np.column_stack([-(c + dcol) * cell, (r + drow) * cell])
        segments.append(np.stack([tail, head], axis=1).astype(np.float64))
        costs.append(values[:, present].T)
        directions.extend([direction] * int(present.sum()))
    if not segments:
        return np.empty((0, 2, 2)), np.empty((0, len(plan.objectives))), []
    return np.concatenate(segments), np.concatenate(costs), directions


def _edge_count(plan: _Plan) -> int:
    grid = plan.grid
    present = (grid.edge_costs.get(d) for d in grid.directions(plan.request.moves))
    return sum(int(np.count_nonzero(~np.isnan(v[0]))) for v in present if v is not None)


def _draw_small_grid(ax: Any, plan: _Plan, handles: list[Any]) -> None:
    """The paper's Figure 2: numbered nodes, and every edge with its weights written beside it
    (``7,8`` = ``matrix[1,5] = {7,8}``: one value per objective, in the legend's order)."""
    grid = plan.grid
    cell = grid.cell_size_m
    segments, costs, directions = _edge_segments(plan)
    ax.add_collection(LineCollection(segments, colors=EDGE_COLOUR, linewidths=0.9, zorder=1,
                                     gid="edges"))
    present = set(directions)
    for index, (segment, cost, direction) in enumerate(zip(segments, costs, directions,
                                                           strict=True)):
        tail, head = segment
        step = head - tail
        # Beside the edge, to the right of travel, so no path drawn along it covers the label.
        # When the reverse edge exists too, each label sits nearer its own tail.
        along = 0.35 if _REVERSE[direction] in present else 0.5
        normal = np.array([step[1], -step[0]]) / np.hypot(*step)
        where = tail + along * step + 0.13 * cell * normal
        ax.text(*where, ",".join(f"{v:g}" for v in cost), fontsize=7.5, ha="center",
                va="center", color="#333333", zorder=7, gid=f"edge-label-{index}")
    handles.append(Line2D([], [], color=EDGE_COLOUR,
                          label="edge, its weights: " + ",".join(plan.objectives)))
    ids = np.arange(1, grid.n_nodes + 1)
    points = grid.positions(ids)
    blocked = grid.blocked.ravel()
    # Nodes above the paths so their numbers stay readable, as in the paper's figures.
    ax.scatter(points[~blocked, 0], points[~blocked, 1], s=260, facecolor="white",
               edgecolor="#555555", linewidths=1.0, zorder=6, gid="nodes")
    if blocked.any():
        ax.scatter(points[blocked, 0], points[blocked, 1], s=260, facecolor=BLOCKED_COLOUR,
                   edgecolor=BLOCKED_COLOUR, zorder=6, gid="blocked")
        handles.append(Line2D([], [], marker="o", markersize=9, linestyle="none",
                              color=BLOCKED_COLOUR, label="blocked node"))
    for node, (east, north), is_blocked in zip(ids, points, blocked, strict=True):
        ax.text(east, north, str(node), fontsize=8, ha="center", va="center", zorder=7,
                color="white" if is_blocked else "#111111", gid=f"node-label-{node}")


def _node_cost_map(plan: _Plan) -> np.ndarray:
    """Float64 ``(rows, cols)``: the mean scalar cost of the edges leaving each node (NaN where
    none can be travelled). One number per node is what an image can show of 20,000 edges."""
    grid = plan.grid
    weights = plan.objective_weights()
    total = np.zeros((grid.rows, grid.cols))
    count = np.zeros((grid.rows, grid.cols))
    for direction in grid.directions(plan.request.moves):
        costs = grid.scalar_costs(direction, weights)
        usable = np.isfinite(costs)
        total[usable] += costs[usable]
        count += usable
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def _draw_cost_map(fig: Figure, ax: Any, plan: _Plan, handles: list[Any]) -> Any:
    """A big grid: one image of the per-node cost, blocked nodes as a second image on top.
    Returns the colour bar's axes."""
    grid = plan.grid
    cell = grid.cell_size_m
    # Column c sits at east = -c * cell: mirror the columns so that column 0 is drawn east.
    extent = (-(grid.cols - 0.5) * cell, 0.5 * cell, -0.5 * cell, (grid.rows - 0.5) * cell)
    image = ax.imshow(_node_cost_map(plan)[:, ::-1], origin="lower", extent=extent,
                      cmap=COST_CMAP, interpolation="nearest", zorder=1, gid="cost-map")
    colorbar_ax = fig.add_axes((0.9, 0.1, 0.02, 0.8))
    colorbar = fig.colorbar(image, cax=colorbar_ax)
    colorbar.set_label(f"mean cost of the edges leaving a node ({plan.objective_text})")
    if grid.blocked.any():
        overlay = np.zeros((grid.rows, grid.cols, 4))
        overlay[grid.blocked] = to_rgba(BLOCKED_COLOUR)
        ax.imshow(overlay[:, ::-1], origin="lower", extent=extent, interpolation="nearest",
                  zorder=2, gid="blocked")
        handles.append(Patch(color=BLOCKED_COLOUR, label="blocked node"))
    return colorbar_ax


def grid_figure(plan: _Plan) -> Figure:
    """Figures 2-5 of the paper: the grid, its weights and the chosen path over them."""
    grid = plan.grid
    fig, (ax,) = _new_figure()
    handles: list[Any] = []
    small = _edge_count(plan) <= EDGE_LABEL_MAX_EDGES
    colorbar = None
    if small:
        _draw_small_grid(ax, plan, handles)
    else:
        colorbar = _draw_cost_map(fig, ax, plan, handles)
    width = 2.4 if small else 1.6
    for routes, colour, style, gid, what in (
        (plan.pareto, PARETO_COLOUR, (0, (1, 1.2)), "pareto-paths", "other Pareto-optimal paths"),
        (plan.ties, TIE_COLOUR, (0, (4, 2)), "tied-paths", "other tied paths"),
    ):
        if routes:
            handles.append(ax.add_collection(LineCollection(
                _segments(routes), colors=colour, linewidths=width * 2.0, alpha=0.6,
                linestyles=style, zorder=4, gid=gid, label=f"{what} ({len(routes)})")))
    (line,) = ax.plot(*plan.chosen.points.T, color=CHOSEN_COLOUR, linewidth=width, zorder=5,
                      solid_capstyle="round", gid="chosen-path",
                      label=f"chosen path: {_costs_text(plan.chosen.costs, plan.objectives)}")
    handles.insert(0, line)
    handles.extend(_start_goal_markers(ax, plan.chosen.nodes, plan.chosen.points, ring=small))
    _axes_in_metres(ax, over_image=not small)
    if small:  # room for the node circles and the labels beside the outer edges
        pad = 0.4 * grid.cell_size_m
        ax.update_datalim([(-(grid.cols - 1) * grid.cell_size_m - pad, -pad),
                           (pad, (grid.rows - 1) * grid.cell_size_m + pad)])
        ax.margins(0.0)
    ax.autoscale_view()
    tie_note = ""
    if plan.document.get("tie_count", 1) > 1:
        capped = ", list capped" if plan.document.get("ties_capped") else ""
        tie_note = f" ({plan.document['tie_count']} tied optima{capped})"
    ax.set_title(f"Grid {grid.rows} × {grid.cols}, objective {plan.objective_text}{tie_note}\n"
                 f"path {_nodes_text(plan.chosen.nodes)}", fontsize=10, y=TITLE_Y)
    if small:
        height = GRID_PANEL_IN
    else:  # the panel takes the map's own shape, so the colour bar matches it
        width = FIGURE_WIDTH_IN - MARGIN_LEFT_IN - MARGIN_RIGHT_IN - COLORBAR_IN
        height = min(max(width * grid.rows / grid.cols, 2.0), 1.4 * GRID_PANEL_IN)
    _arrange(fig, [ax], handles, panel_height=height, colorbar=colorbar)
    return fig


# --------------------------------------------------------------------------- curve


def curve_figure(plan: _Plan) -> Figure:
    """Figures 1, 3 and 6: the curve, its control points and polygon, its convex hull and the
    waypoints sampled by arc length."""
    document = plan.document
    curve_doc = document["curve"]
    bezier = curve_doc["kind"] == "bezier"
    curve = plan.curve_of(plan.chosen)
    fig, (ax,) = _new_figure()
    handles: list[Any] = []
    if bezier:
        polygon = np.asarray(curve_doc["control_points"], dtype=np.float64)[:, :2]
        try:
            hull = ConvexHull(polygon)
        except QhullError:  # collinear control points: the hull is flat, the polygon shows it
            hull = None
        if hull is not None:
            handles.append(ax.add_patch(Polygon(
                polygon[hull.vertices], closed=True, facecolor=POLYGON_COLOUR, alpha=0.08,
                edgecolor="none", zorder=1, gid="convex-hull", label="convex hull")))
        polygon_label = f"control polygon and control points ({len(polygon)})"
    else:
        polygon = plan.chosen.points
        polygon_label = f"planned path ({len(polygon)} nodes)"
        joints = np.asarray(curve_doc["control_points"], dtype=np.float64)[..., :2].reshape(-1, 2)
        handles.append(ax.plot(*joints.T, linestyle="none", marker=".", markersize=4,
                               color="#7f7f7f", zorder=3, gid="segment-control-points",
                               label="segment control points")[0])
    handles.append(ax.plot(*polygon.T, linestyle=":", linewidth=1.4, color=POLYGON_COLOUR,
                           marker="o", markersize=6 if len(polygon) <= 60 else 3,
                           markerfacecolor="none", zorder=2, gid="control-polygon",
                           label=polygon_label)[0])
    drawn = curve.evaluate(drawing_parameters(curve))[:, :2]
    kind = "Bézier curve" if bezier else "piecewise curve"
    handles.insert(0, ax.plot(*drawn.T, color=CHOSEN_COLOUR, linewidth=2.2, zorder=4,
                              gid="curve", label=f"{kind}, {curve_doc['length_m']:.1f} m")[0])
    waypoints = document.get("waypoints") or []
    if waypoints:
        east = [w["east_m"] for w in waypoints]
        north = [w["north_m"] for w in waypoints]
        few = len(waypoints) <= WAYPOINT_LABEL_MAX
        # Few waypoints: numbered dots on the curve. Many: beads under the curve, so the curve
        # still shows where they crowd.
        handles.append(ax.plot(east, north, linestyle="none", marker="o", markersize=3.5,
                               color="#111111", zorder=5 if few else 3, gid="waypoints",
                               label=f"waypoints ({len(waypoints)})" + (", numbered" if few
                                                                         else ""))[0])
        if few:
            for w in waypoints:
                ax.annotate(str(w["seq"]), (w["east_m"], w["north_m"]), xytext=(4, 3),
                            textcoords="offset points", fontsize=7, color="#111111", zorder=6,
                            gid=f"waypoint-label-{w['seq']}")
    handles.extend(_start_goal_markers(ax, plan.chosen.nodes, drawn[[0, -1]]))
    _axes_in_metres(ax)
    degree = f" of degree {len(polygon) - 1}" if bezier else ""
    ax.set_title(f"{kind[0].upper()}{kind[1:]}{degree}: {curve_doc['length_m']:.1f} m long,\n"
                 f"at most {curve_doc['max_deviation_m']:.2f} m from the planned path",
                 fontsize=10, y=TITLE_Y)
    _arrange(fig, [ax], handles, panel_height=GRID_PANEL_IN)
    return fig


# --------------------------------------------------------------------------- curvature profile


def sign_change_points(x: np.ndarray, kappa: np.ndarray) -> np.ndarray:
    """Where a sampled profile crosses zero: the ``x`` of each crossing, linearly interpolated.

    Samples whose magnitude is below the planner's zero threshold (relative to the largest
    magnitude) belong to neither side, as when the planner counts ``sign_changes``; NaN
    samples (where the curve stops) are skipped. A crossing that falls between two display
    samples and back is counted by the planner but cannot be marked here.
    """
    finite = np.isfinite(kappa)
    x, kappa = x[finite], kappa[finite]
    if kappa.size < 2:
        return np.empty(0)
    zero = CURVATURE_ZERO_RTOL * float(np.abs(kappa).max())
    sided = np.flatnonzero(np.abs(kappa) > zero)
    a, b = sided[:-1], sided[1:]
    flips = np.sign(kappa[a]) != np.sign(kappa[b])
    a, b = a[flips], b[flips]
    ka, kb = kappa[a], kappa[b]
    return x[a] + (x[b] - x[a]) * ka / (ka - kb)


def _summary_text(summary: Mapping[str, Any] | None) -> str:
    if not summary:
        return ""
    changes = summary["sign_changes"]
    return (f"{changes} sign change{'' if changes == 1 else 's'}, "
            f"range {summary['max'] - summary['min']:.3g} 1/m, "
            f"max |κ| {summary['max_abs']:.3g} 1/m")


def curvature_figure(plan: _Plan) -> Figure:
    """Figure 7: the curvature profile against ``t`` and against arc length, one line per tied
    path (the chosen one in red, on top), the zero line, and the sign changes marked.

    Each curve is sampled piece by piece (:func:`drawing_parameters`), denser than the
    document's ``profile``, so that short corners show their true peaks. Up to
    :data:`PROFILE_LEGEND_MAX` other tied paths get a colour, a legend entry and their sign
    changes marked; more are drawn alike in grey with one entry, the page's table telling them
    apart.
    """
    document = plan.document
    fig, (by_t, by_s) = _new_figure(panels=2)
    by_s.sharey(by_t)
    routes = [plan.chosen, *plan.ties]
    individual = len(routes) - 1 <= PROFILE_LEGEND_MAX
    handles: list[Any] = []
    crossings: dict[Any, list[np.ndarray]] = {by_t: [], by_s: []}
    shared: dict[Any, list[np.ndarray]] = {by_t: [], by_s: []}
    for index, route in enumerate(routes):
        curve = plan.curve_of(route)
        t = drawing_parameters(curve)
        kappa = curve.curvature(t)
        s = curve.arc_length_table.arc_length(t)
        if index and not individual:
            shared[by_t].append(np.column_stack([t, kappa]))
            shared[by_s].append(np.column_stack([s, kappa]))
            continue
        crossings[by_t].append(sign_change_points(t, kappa))
        crossings[by_s].append(sign_change_points(s, kappa))
        chosen = index == 0
        summary = document["curve"]["curvature"] if chosen else route.curvature
        colour = CHOSEN_COLOUR if chosen else PROFILE_COLOURS[(index - 1) % len(PROFILE_COLOURS)]
        style = {"color": colour, "linewidth": 2.4 if chosen else 1.3, "zorder": 4 if chosen else 3}
        label = f"{'chosen' if chosen else f'tie {index}'}: {route.label()}"
        if summary:
            label += f"\n{_summary_text(summary)}"
        handles.append(by_t.plot(t, kappa, gid=f"profile-{index}", label=label, **style)[0])
        by_s.plot(s, kappa, gid=f"profile-s-{index}", **style)
    if shared[by_t]:
        changes = [route.curvature["sign_changes"] for route in routes[1:] if route.curvature]
        spread = f": {min(changes)}-{max(changes)} sign changes" if changes else ""
        for ax, lines in shared.items():
            collection = ax.add_collection(LineCollection(
                lines, colors=OTHER_PROFILE_COLOUR, linewidths=1.0, alpha=0.7, zorder=3,
                gid="tied-profiles", label=f"the other {len(lines)} tied paths{spread}"))
        handles.append(collection)
    for ax, found in crossings.items():
        ax.axhline(0.0, color="#555555", linewidth=0.9, zorder=2, gid="zero-line")
        points = np.concatenate(found)
        size = 8 if len(points) <= 40 else 4  # many inflections: small marks, not a black band
        ax.plot(points, np.zeros_like(points), linestyle="none", marker="x", markersize=size,
                markeredgewidth=1.5, color="#111111", zorder=5, gid="sign-changes")
        ax.set_ylabel("curvature κ (1/m)")
        ax.grid(True, color="#ececec", linewidth=0.6)
        ax.autoscale_view()
    handles.append(Line2D([], [], linestyle="none", marker="x", color="#111111",
                          markeredgewidth=1.5, label="sign change (inflection)"))
    by_t.set_xlabel("curve parameter t")
    by_t.set_xlim(0.0, 1.0)
    by_s.set_xlabel("arc length s (m)")
    by_s.set_xlim(0.0, document["curve"]["length_m"])
    count = f"{len(routes)} tied paths" if len(routes) > 1 else "the chosen path"
    by_t.set_title(f"Curvature profile of {count}", fontsize=10, y=TITLE_Y)
    _arrange(fig, [by_t, by_s], handles, panel_height=2.1, columns=1, fontsize=8,
             row_lines=2 if individual else 1)
    return fig


# --------------------------------------------------------------------------- pareto front


def pareto_pairs(objectives: Sequence[str]) -> list[tuple[str, str]]:
    """The objective pairs drawn: every pair of the first four objectives (six panels at most)."""
    shown = list(objectives[:4])
    return [(a, b) for i, a in enumerate(shown) for b in shown[i + 1:]]


def pareto_figure(plan: _Plan) -> Figure:
    """The Pareto front: each non-dominated path's total of one objective against another,
    joined as a staircase, the chosen path in red and labelled."""
    pairs = pareto_pairs(plan.objectives)
    fig, axes = _new_figure(panels=len(pairs))
    # The chosen path (the combined optimum) is on the front; another path with the same cost
    # vector would be the same point.
    chosen_costs = [plan.chosen.costs[name] for name in plan.objectives]
    front = [plan.chosen] + [route for route in plan.pareto
                             if [route.costs[name] for name in plan.objectives] != chosen_costs]
    handles: list[Any] = []
    for ax, (x_name, y_name) in zip(axes, pairs, strict=True):
        xy = np.array([[route.costs[x_name], route.costs[y_name]] for route in front])
        order = np.lexsort((xy[:, 1], xy[:, 0]))
        ax.plot(*xy[order].T, drawstyle="steps-post", color="#bbbbbb", linewidth=1, zorder=1,
                gid="front-line")
        others = ax.scatter(*xy[1:].T, s=32, color=PARETO_COLOUR, zorder=3, gid="pareto-points",
                            label=f"other Pareto-optimal paths ({len(front) - 1})")
        chosen = ax.scatter(*xy[0], s=90, color=CHOSEN_COLOUR, edgecolor="#111111", zorder=4,
                            gid="chosen-point",
                            label=f"chosen path: {_costs_text(plan.chosen.costs, plan.objectives)}")
        ax.annotate("chosen", xy[0], xytext=(8, 6), textcoords="offset points", fontsize=8.5,
                    gid="chosen-label")
        ax.set_xlabel(f"total {x_name}")
        ax.set_ylabel(f"total {y_name}")
        ax.grid(True, color="#ececec", linewidth=0.6)
        handles = [chosen, others]
    shown = "" if len(plan.objectives) <= 4 else f" (first 4 of {len(plan.objectives)} objectives)"
    axes[0].set_title(f"Pareto front: {len(front)} non-dominated paths{shown}", fontsize=10,
                      y=TITLE_Y)
    _arrange(fig, axes, handles, panel_height=3.4 if len(pairs) == 1 else 2.5, columns=1)
    return fig


# --------------------------------------------------------------------------- public API

_BUILDERS = {"grid": grid_figure, "curve": curve_figure, "curvature": curvature_figure,
             "pareto": pareto_figure}


def applicable_figures(plan_document: Mapping[str, Any]) -> tuple[str, ...]:
    """The figure names that apply to this plan, in page order."""
    return tuple(name for name in FIGURE_NAMES if _not_applicable(name, plan_document) is None)


def _not_applicable(name: str, plan_document: Mapping[str, Any]) -> str | None:
    """Why figure ``name`` does not apply to the plan, or None when it does."""
    if name == "pareto":
        if plan_document.get("objective") != "pareto":
            return (f"applies only to plans with objective 'pareto'; this plan's objective is "
                    f"{plan_document.get('objective')!r}")
        if len(plan_document.get("objectives", ())) < 2:
            return "needs at least two objectives to draw one against another"
    if name in ("curve", "curvature") and not plan_document.get("curve"):
        return "the plan has no curve"
    return None


def build_figure(name: str, plan_document: Mapping[str, Any],
                 request: PlanRequest | Mapping[str, Any]) -> Figure:
    """The matplotlib figure ``name`` for the plan made from ``request``.

    Raises :class:`UnknownFigureError` for a name not in :data:`FIGURE_NAMES` and
    :class:`FigureNotApplicableError` for a figure this plan does not have.
    """
    if name not in _BUILDERS:
        raise UnknownFigureError(
            f"figure: unknown figure {name!r}; expected one of {', '.join(FIGURE_NAMES)}")
    reason = _not_applicable(name, plan_document)
    if reason is not None:
        raise FigureNotApplicableError(f"figure {name}: {reason}")
    return _BUILDERS[name](_Plan(plan_document, request))


def figure_bytes(fig: Figure, fmt: str = "png") -> bytes:
    """``fig`` as PNG or SVG bytes, identical for an identical figure (no dates, fixed ids)."""
    if fmt not in MEDIA_TYPES:
        raise UnknownFigureError(
            f"format: unknown format {fmt!r}; expected one of {', '.join(MEDIA_TYPES)}")
    buffer = io.BytesIO()
    # PNG: no "Software" entry; SVG: no date, and element ids from a fixed salt.
    options: dict[str, Any] = (
        # zlib level 1: a third of the default level's time for a file about a quarter larger.
        {"metadata": {"Software": None}, "pil_kwargs": {"compress_level": 1}} if fmt == "png"
        else {"metadata": {"Date": None}})
    with _SAVE_LOCK, matplotlib.rc_context({"svg.hashsalt": SVG_HASH_SALT}):
        fig.savefig(buffer, format=fmt, dpi=PNG_DPI, **options)
    return buffer.getvalue()


def render(name: str, plan_document: Mapping[str, Any], request: PlanRequest | Mapping[str, Any],
           fmt: str = "png") -> bytes:
    """Figure ``name`` of the plan as PNG or SVG bytes (see :func:`build_figure`)."""
    if fmt not in MEDIA_TYPES:
        raise UnknownFigureError(
            f"format: unknown format {fmt!r}; expected one of {', '.join(MEDIA_TYPES)}")
    return figure_bytes(build_figure(name, plan_document, request), fmt)


def write_figures(plan_document: Mapping[str, Any], request: PlanRequest | Mapping[str, Any],
                  out_dir: str | Path, formats: Sequence[str] = ("png", "svg")) -> list[Path]:
    """Write every applicable figure as ``out_dir/<name>.<fmt>``; return the paths written.

    This is what ``curveplan plan --out DIR`` calls. ``out_dir`` is created if missing; each
    file is written beside its final name and renamed into place.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plan = _Plan(plan_document, request)  # the grid is built once for all figures
    written = []
    for name in applicable_figures(plan_document):
        fig = _BUILDERS[name](plan)
        for fmt in formats:
            path = out / f"{name}.{fmt}"
            # Replaced whole or not at all: a reader never sees half a picture.
            partial = path.with_name(f".{path.name}.partial")
            partial.write_bytes(figure_bytes(fig, fmt))
            os.replace(partial, path)
            written.append(path)
    return written
