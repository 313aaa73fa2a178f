"""The ``curve`` figure (the paper's Figures 1, 3 and 6): the curve inside its control
polygon and convex hull, and the waypoints sampled along it; with the zones it keeps clear of
and the rally points."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Polygon
from scipy.spatial import ConvexHull, QhullError

from .plan import _Plan
from .style import (
    CHOSEN_COLOUR,
    GRID_PANEL_IN,
    POLYGON_COLOUR,
    TITLE_Y,
    _arrange,
    _axes_in_metres,
    _new_figure,
    _start_goal_markers,
    drawing_parameters,
)
from .zones import draw_zones

#: Waypoints are numbered on the curve figure only when there are few enough to read.
WAYPOINT_LABEL_MAX = 40


def curve_figure(plan: _Plan) -> Figure:
    """Figures 1, 3 and 6: the curve, its control points and polygon, its convex hull and the
    waypoints sampled by arc length; the zones, whose margin the flown curve keeps clear of,
    and the rally points (:mod:`.zones`)."""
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
    draw_zones(ax, plan, handles)
    _axes_in_metres(ax)
    degree = f" of degree {len(polygon) - 1}" if bezier else ""
    seen = ", seen from above" if plan.is_space else ""
    ax.set_title(f"{kind[0].upper()}{kind[1:]}{degree}: {curve_doc['length_m']:.1f} m long,\n"
                 f"at most {curve_doc['max_deviation_m']:.2f} m from the planned path{seen}",
                 fontsize=10, y=TITLE_Y)
    _arrange(fig, [ax], handles, panel_height=GRID_PANEL_IN)
    return fig
