"""The ``curvature`` figure (the paper's Figure 7): :math:`\\kappa` against the curve
parameter and against arc length, one profile per tied path on shared axes, the chosen one
highlighted and the sign changes marked."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from planner.curvature import CURVATURE_ZERO_RTOL

from .plan import _Plan
from .style import (
    CHOSEN_COLOUR,
    OTHER_PROFILE_COLOUR,
    PROFILE_COLOURS,
    TITLE_Y,
    _arrange,
    _new_figure,
    drawing_parameters,
)

#: Tied curvature profiles drawn in colours of their own, each with a legend entry; past this
#: many the legend would be longer than the plot.
PROFILE_LEGEND_MAX = 6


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
