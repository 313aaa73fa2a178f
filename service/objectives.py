"""A request's objective, read in one place: what the planner is given, the weights of the
scalar it minimises, that scalar's value for a path, and how a person reads it.

An objective reaches the service spelt three ways: the request model's (``"time"`` or a
:class:`~service.schemas.WeightedObjective`), the stored request's JSON (``{"weighted": {...}}``)
and the plan document's label (``"combined"``, ``"weighted"``, ``"pareto"``, an objective's name).
Every function here takes any of them, so the pipeline, the figures and the pages cannot come to
read one objective differently.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from typing import Any

from service.schemas import WeightedObjective

#: Any spelling of an objective (see above).
AnyObjective = str | Mapping[str, Any] | WeightedObjective


def planner_objective(objective: AnyObjective) -> str | Mapping[str, float]:
    """``objective`` as :func:`planner.solve` takes it: a name (``combined``, ``pareto``, an
    objective's), or the weights of a weighted sum as a mapping."""
    if isinstance(objective, WeightedObjective):
        return objective.weighted
    if isinstance(objective, Mapping):
        return objective.get("weighted", objective)
    return objective


def objective_weights(
    objective: AnyObjective, names: Collection[str]
) -> Mapping[str, float] | None:
    """The weight of each objective in the scalar ``objective`` minimises, for a grid whose
    objectives are ``names``: its own weights, 1 for every name (``combined``) or 1 for the one
    named; ``None`` for ``pareto``, which minimises no scalar."""
    spelt = planner_objective(objective)
    if isinstance(spelt, Mapping):
        return spelt
    if spelt == "combined":
        return dict.fromkeys(names, 1.0)
    if isinstance(spelt, str) and spelt in names:
        return {spelt: 1.0}
    return None


def objective_value(objective: AnyObjective, costs: Mapping[str, float]) -> float | None:
    """The scalar ``objective`` minimises, for a path whose totals are ``costs``; ``None`` for a
    Pareto plan. Summed exactly (:func:`math.fsum`), so an objective's value equals its cost."""
    weights = objective_weights(objective, costs)
    if weights is None:
        return None
    return math.fsum(weight * costs.get(name, 0.0) for name, weight in weights.items())


def objective_text(objective: AnyObjective) -> str:
    """The objective as a person reads it: ``combined``, ``time``, or
    ``weighted 0.7 × distance + 0.3 × time``.

    >>> objective_text({"weighted": {"distance": 0.7, "time": 0.3}})
    'weighted 0.7 × distance + 0.3 × time'
    """
    spelt = planner_objective(objective)
    if isinstance(spelt, Mapping):
        return "weighted " + " + ".join(f"{w:g} × {name}" for name, w in spelt.items())
    return str(spelt)
