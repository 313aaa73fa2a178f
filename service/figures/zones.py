"""The request's zones, the margin the planner keeps from them, and the vehicle's rally points,
drawn over the map figures (``grid`` and ``curve``).

An exclusion zone is red and hatched (the vehicle never enters it), an inclusion zone outlined
(it never leaves), a cost zone shaded by its factor (the darker, the dearer). The margin is
dashed: each exclusion zone grown by ``margin_m``, the inclusion zones' union shrunk by it, the
lines no node, edge or flown curve crosses. Rally points and the fence's return point are
markers beside the start and the goal.

One artist per kind of thing, whatever the number of zones: a request may give a thousand. The
zones do not widen the view (an inclusion fence around a whole field would shrink the grid to a
dot): each figure keeps its own extent and the zones are clipped to it; the rally points, a
few markers, are always in view.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import shapely
from matplotlib.collections import LineCollection, PathCollection
from matplotlib.colors import to_rgba
from matplotlib.patches import Patch
from matplotlib.path import Path

from planner import Zone

from .plan import _Plan
from .style import (
    COST_ZONE_COLOUR,
    EXCLUSION_COLOUR,
    INCLUSION_COLOUR,
    MARGIN_COLOUR,
    RALLY_COLOUR,
    RETURN_POINT_COLOUR,
)

#: How each kind is drawn, shared by its artist and its legend entry. The fills sit above the
#: grid's edges and cost map, under the paths and the nodes.
EXCLUSION_STYLE = {"facecolor": "none", "edgecolor": EXCLUSION_COLOUR,
                   "hatch": "////", "linewidth": 1.2}
INCLUSION_STYLE = {"color": INCLUSION_COLOUR, "linewidth": 2.0}
MARGIN_STYLE = {"color": MARGIN_COLOUR, "linewidth": 1.0, "linestyle": (0, (4, 3))}
COST_EDGE_STYLE = {"edgecolor": COST_ZONE_COLOUR, "linewidth": 0.8}
RALLY_STYLE = {"marker": "D", "markersize": 8, "color": RALLY_COLOUR, "markeredgecolor": "#111111"}
RETURN_POINT_STYLE = {"marker": "X", "markersize": 11, "color": RETURN_POINT_COLOUR,
                      "markeredgecolor": "white"}
#: The points widen the view to take them in, and their markers are never cut at its edge.
POINT_ARTIST = {"linestyle": "none", "zorder": 8, "clip_on": False}
ZONE_ZORDER, MARGIN_ZORDER = 2.5, 3


def cost_alpha(factor: float) -> float:
    """The opacity of a cost zone's shade: 0.12 for a factor of 1, 0.1 more for each doubling,
    between 0.05 (much cheaper) and 0.55 (100 times dearer and more). On an absolute scale, so a
    factor looks the same in every plan.

    >>> [round(cost_alpha(f), 2) for f in (0.25, 1, 2, 10, 1e6)]
    [0.05, 0.12, 0.22, 0.45, 0.55]
    """
    return min(max(0.12 + 0.1 * math.log2(factor), 0.05), 0.55) if factor > 0 else 0.05


def _dearest(zone: Zone) -> float:
    """A cost zone's largest factor over its objectives: what its shade shows."""
    return max(zone.factor.values())


def _rings(shape: shapely.Polygon | shapely.MultiPolygon) -> list[np.ndarray]:
    """Every ring (outlines and holes) of ``shape``, each ``(m, 2)`` and closed."""
    return [np.asarray(ring.coords)[:, :2] for polygon in shapely.get_parts(shape)
            for ring in (polygon.exterior, *polygon.interiors)]


def _path(shape: shapely.Polygon | shapely.MultiPolygon) -> Path:
    """``shape`` as one compound path, its holes wound against its outlines so that they stay
    empty under the non-zero fill rule matplotlib and SVG both use."""
    rings = _rings(shapely.orient_polygons(shape))
    codes = [np.concatenate(([Path.MOVETO], np.full(len(ring) - 2, Path.LINETO),
                             [Path.CLOSEPOLY])) for ring in rings]
    return Path(np.concatenate(rings), np.concatenate(codes).astype(Path.code_type))


def _margin_shapes(zones: Sequence[Zone], margin_m: float) -> list[Any]:
    """The margin's lines as shapes: each exclusion zone grown by it, the union of the
    inclusion zones shrunk by it (as the planner measures them)."""
    grown = list(shapely.buffer([z.shape for z in zones if z.kind == "exclusion"], margin_m))
    inclusions = [z.shape for z in zones if z.kind == "inclusion"]
    if inclusions:
        shrunk = shapely.buffer(shapely.union_all(inclusions), -margin_m)
        grown += [] if shrunk.is_empty else [shrunk]
    return grown


def _count(n: int, what: str) -> str:
    return f"{n} {what}{'' if n == 1 else 's'}"


def draw_zones(ax: Any, plan: _Plan, handles: list[Any]) -> None:
    """Draw the plan's zones, its margin and its rally and return points on ``ax`` and append
    their legend entries to ``handles``; a plan with none of them is left exactly as it was."""
    zones = plan.zones
    exclusions = [zone for zone in zones if zone.kind == "exclusion"]
    inclusions = [zone for zone in zones if zone.kind == "inclusion"]
    costs = [zone for zone in zones if zone.kind == "cost"]
    if exclusions:
        ax.add_collection(PathCollection(
            [_path(zone.shape) for zone in exclusions], zorder=ZONE_ZORDER,
            gid="exclusion-zones", **EXCLUSION_STYLE), autolim=False)
        handles.append(Patch(label=_count(len(exclusions), "exclusion zone"), **EXCLUSION_STYLE))
    if inclusions:
        handles.append(ax.add_collection(LineCollection(
            [ring for zone in inclusions for ring in _rings(zone.shape)], zorder=ZONE_ZORDER,
            gid="inclusion-zones", label=_count(len(inclusions), "inclusion zone"),
            **INCLUSION_STYLE), autolim=False))
    if costs:
        factors = [_dearest(zone) for zone in costs]
        ax.add_collection(PathCollection(
            [_path(zone.shape) for zone in costs], zorder=ZONE_ZORDER,
            facecolors=[to_rgba(COST_ZONE_COLOUR, cost_alpha(f)) for f in factors],
            gid="cost-zones", **COST_EDGE_STYLE), autolim=False)
        low, high = min(factors), max(factors)
        spread = f"×{low:g}" if low == high else f"×{low:g} to ×{high:g}"
        handles.append(Patch(facecolor=to_rgba(COST_ZONE_COLOUR, cost_alpha(high)),
                             label=f"{_count(len(costs), 'cost zone')}, factor {spread}",
                             **COST_EDGE_STYLE))
    if plan.request.margin_m > 0 and (exclusions or inclusions):
        lines = [ring for shape in _margin_shapes(zones, plan.request.margin_m)
                 for ring in _rings(shape)]
        handles.append(ax.add_collection(LineCollection(
            lines, zorder=MARGIN_ZORDER, gid="zone-margin",
            label=f"margin {plan.request.margin_m:g} m", **MARGIN_STYLE), autolim=False))
    rally = plan.rally_points
    if len(rally):
        handles.extend(ax.plot(*rally.T, gid="rally-points",
                               label=_count(len(rally), "rally point"), **POINT_ARTIST,
                               **RALLY_STYLE))
    if plan.return_point is not None:
        handles.extend(ax.plot(*plan.return_point, gid="return-point", label="fence return point",
                               **POINT_ARTIST, **RETURN_POINT_STYLE))
