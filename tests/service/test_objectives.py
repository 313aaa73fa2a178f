"""A request's objective means one thing wherever it is read (pipeline, figures, pages) and
however it is spelt: the request model's, the stored request's JSON, the plan document's label."""

from __future__ import annotations

import math

import pytest

from service.objectives import objective_text, objective_value, objective_weights
from service.schemas import PlanRequest, paper_example

COSTS = {"distance": 22.0, "time": 39.0}
WEIGHTS = {"distance": 0.7, "time": 0.3}


def spellings(objective: object) -> list[object]:
    """``objective`` as the request model holds it and as the stored request's JSON spells it."""
    model = PlanRequest.model_validate(paper_example() | {"objective": objective})
    return [model.objective, model.model_dump(mode="json")["objective"]]


@pytest.mark.parametrize(
    ("objective", "value", "text"),
    [
        ("combined", 61.0, "combined"),
        ("time", 39.0, "time"),
        ({"weighted": WEIGHTS}, math.fsum([0.7 * 22.0, 0.3 * 39.0]),
         "weighted 0.7 × distance + 0.3 × time"),
        ("pareto", None, "pareto"),
    ],
)
def test_every_spelling_of_an_objective_has_the_same_value_and_text(objective, value, text):
    for spelt in spellings(objective):
        assert objective_value(spelt, COSTS) == value, spelt
        assert objective_text(spelt) == text, spelt


def test_the_weights_are_those_of_the_scalar_minimised():
    assert objective_weights("combined", COSTS) == {"distance": 1.0, "time": 1.0}
    assert objective_weights("time", COSTS) == {"time": 1.0}
    assert objective_weights({"weighted": WEIGHTS}, COSTS) == WEIGHTS
    assert objective_weights("pareto", COSTS) is None  # a front, not a scalar


def test_a_single_objectives_value_is_its_cost_exactly():
    costs = {"distance": 0.1 + 0.2, "time": 1e308}
    assert objective_value("distance", costs) == costs["distance"]
    assert objective_value("time", costs) == 1e308


def test_a_weight_on_an_objective_the_path_has_no_cost_for_counts_nothing():
    assert objective_value({"distance": 2.0, "fuel": 5.0}, COSTS) == 44.0
