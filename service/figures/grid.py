"""The ``grid`` figure (the paper's Figures 2-5): the weighted grid and the chosen path over
it, with the request's zones and rally points. A small grid shows numbered nodes and every
edge's weights; a big one a colour map of the cost, one image rather than one artist per
edge.

A 3-D plan's lattice is drawn seen from above, always as the cost map: each column of voxels
one pixel, its cost the mean over the column's layers, shaded by the share of its voxels that
are blocked, and the path's east/north projection over it. (Edge weights written beside the
edges would pile the layers' labels on one another.)"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from planner.grid import DIRECTIONS

from .plan import _costs_text, _nodes_text, _Plan, _Route
from .style import (
    BLOCKED_COLOUR,
    CHOSEN_COLOUR,
    COLORBAR_IN,
    COST_CMAP,
    EDGE_COLOUR,
    FIGURE_WIDTH_IN,
    GRID_PANEL_IN,
    MARGIN_LEFT_IN,
    MARGIN_RIGHT_IN,
    PARETO_COLOUR,
    TIE_COLOUR,
    TITLE_Y,
    _arrange,
    _axes_in_metres,
    _new_figure,
    _start_goal_markers,
)
from .zones import draw_zones

#: Weights are written on the edges only while they stay legible: the paper's 4 x 4 grid has 24
#: edges, an 8 x 8 one 112; past this many labels they overlap at any sensible figure size.
EDGE_LABEL_MAX_EDGES = 120

#: A 3-D plan's column with one blocked voxel is drawn this opaque, a fully blocked one opaque.
BLOCKED_MIN_ALPHA = 0.35

_REVERSE = {"N": "S", "S": "N", "W": "E", "E": "W", "NW": "SE", "SE": "NW", "NE": "SW",
            "SW": "NE"}


def _segments(routes: Iterable[_Route]) -> list[np.ndarray]:
    return [route.points for route in routes]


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


def _columns(grid: Any, values: np.ndarray) -> np.ndarray:
    """``values`` of the lattice's shape as ``(layers, rows, cols)``: one layer for a plane."""
    return values.reshape(-1, grid.rows, grid.cols)


def _node_cost_map(plan: _Plan) -> np.ndarray:
    """Float64 ``(rows, cols)``: the mean scalar cost of the edges leaving each node (NaN where
    none can be travelled), over every layer of a 3-D plan's column of voxels. One number per
    node is what an image can show of 20,000 edges."""
    grid = plan.grid
    weights = plan.objective_weights()
    total = np.zeros(grid.shape)
    count = np.zeros(grid.shape)
    for direction in grid.directions(plan.request.moves):
        costs = grid.scalar_costs(direction, weights)
        usable = np.isfinite(costs)
        total[usable] += costs[usable]
        count += usable
    total, count = _columns(grid, total).sum(axis=0), _columns(grid, count).sum(axis=0)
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
    where = "a column's voxels" if plan.is_space else "a node"
    colorbar.set_label(f"mean cost of the edges leaving {where} ({plan.objective_text})")
    if grid.blocked.any():
        # Opacity grows with the share of a column's voxels blocked (a plane's node: 0 or 1),
        # from BLOCKED_MIN_ALPHA for one voxel in many, so that it shows over the cost map.
        share = _columns(grid, grid.blocked).mean(axis=0)
        overlay = np.zeros((grid.rows, grid.cols, 4))
        shaded = share > 0
        overlay[shaded, :3] = to_rgba(BLOCKED_COLOUR)[:3]
        overlay[shaded, 3] = BLOCKED_MIN_ALPHA + (1 - BLOCKED_MIN_ALPHA) * share[shaded]
        ax.imshow(overlay[:, ::-1], origin="lower", extent=extent, interpolation="nearest",
                  zorder=2, gid="blocked")
        handles.append(Patch(color=BLOCKED_COLOUR, label=(
            "blocked voxels (the darker, the more of the column's layers)" if plan.is_space
            else "blocked node")))
    return colorbar_ax


def grid_figure(plan: _Plan) -> Figure:
    """Figures 2-5 of the paper: the grid, its weights and the chosen path over them; the
    zones the path was planned around and the rally points (:mod:`.zones`)."""
    grid = plan.grid
    fig, (ax,) = _new_figure()
    handles: list[Any] = []
    small = not plan.is_space and _edge_count(plan) <= EDGE_LABEL_MAX_EDGES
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
    draw_zones(ax, plan, handles)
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
    size = (f"Lattice {plan.lattice.shape[0]} × {grid.rows} × {grid.cols} seen from above"
            if plan.is_space else f"Grid {grid.rows} × {grid.cols}")
    ax.set_title(f"{size}, objective {plan.objective_text}{tie_note}\n"
                 f"path {_nodes_text(plan.chosen.nodes)}", fontsize=10, y=TITLE_Y)
    if small:
        height = GRID_PANEL_IN
    else:  # the panel takes the map's own shape, so the colour bar matches it
        width = FIGURE_WIDTH_IN - MARGIN_LEFT_IN - MARGIN_RIGHT_IN - COLORBAR_IN
        height = min(max(width * grid.rows / grid.cols, 2.0), 1.4 * GRID_PANEL_IN)
    _arrange(fig, [ax], handles, panel_height=height, colorbar=colorbar)
    return fig
