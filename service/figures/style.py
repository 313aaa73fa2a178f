"""What every figure shares: the page geometry, the palette, and the helpers that make a
figure, lay out its panels and legend, draw map axes and start/goal markers, and sample a
curve for drawing."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from planner.curve import Curve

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

CHOSEN_COLOUR = "#d62728"  # the paper draws its shortest path in red
TIE_COLOUR = "#1f77b4"
PARETO_COLOUR = "#9467bd"
POLYGON_COLOUR = "#1f77b4"  # the paper's blue dotted control polygon and blue control points
EDGE_COLOUR = "#9a9a9a"
BLOCKED_COLOUR = "#303030"
START_COLOUR = "#2ca02c"
GOAL_COLOUR = "#111111"
COST_CMAP = "YlGn"
#: The request's zones on the map figures (:mod:`.zones`): an exclusion zone (never entered)
#: red and hatched, an inclusion zone (never left) outlined, a cost zone shaded the darker the
#: dearer, and the margin the planner keeps from them dashed.
EXCLUSION_COLOUR = "#c92a2a"
INCLUSION_COLOUR = "#0b7285"
COST_ZONE_COLOUR = "#e8590c"
MARGIN_COLOUR = "#495057"
#: The vehicle's rally points and its fence's return point, where it goes when it must leave
#: the mission.
RALLY_COLOUR = "#f59f00"
RETURN_POINT_COLOUR = "#862e9c"
#: Distinct colours for tied profiles other than the chosen one (red is the chosen path's).
OTHER_PROFILE_COLOUR = "#8a8a8a"
PROFILE_COLOURS = ("#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
                   "#bcbd22", "#7f7f7f")


def drawing_parameters(curve: Curve) -> np.ndarray:
    """Increasing parameters ``(m,)`` from 0 to 1 that resolve every piece of ``curve``:
    :data:`SAMPLES_PER_PIECE` per piece, refined evenly to at least :data:`MIN_DRAW_SAMPLES`."""
    breaks = np.asarray(curve.breakpoints, dtype=np.float64)
    per_piece = max(SAMPLES_PER_PIECE, math.ceil(MIN_DRAW_SAMPLES / (len(breaks) - 1)))
    u = np.linspace(0.0, 1.0, per_piece, endpoint=False)
    t = (breaks[:-1, None] + np.diff(breaks)[:, None] * u).ravel()
    return np.append(t, 1.0)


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
