"""The ``pareto`` figure: the Pareto front, one objective against another in up to six
panels, the chosen path labelled."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from .plan import _costs_text, _Plan
from .style import CHOSEN_COLOUR, PARETO_COLOUR, TITLE_Y, _arrange, _new_figure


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
