"""pydantic's validation errors as the ``(field, reason)`` pairs the CLI prints and the API
answers: the field spelt as the request's JSON spells it, the reason in plain words."""

from __future__ import annotations

import pytest
from pydantic import BaseModel, ValidationError, field_validator

from service.schemas import PlanRequest, paper_example
from service.validation_messages import field_path, validation_messages


def messages(request: object) -> list[tuple[str, str]]:
    with pytest.raises(ValidationError) as caught:
        PlanRequest.model_validate(request)
    return validation_messages(caught.value)


def test_a_nested_field_is_spelt_as_the_json_spells_it():
    request = paper_example()
    request["weights"]["edges"][2]["cost"]["distance"] = "far"
    assert messages(request) == [
        ("weights.edges[2].cost.distance", "Input should be a valid number")
    ]


def test_the_union_branches_pydantic_tried_are_left_out_of_the_field():
    # pydantic locates these inside the branch it tried ("str", "WeightedObjective"): names the
    # user never wrote.
    request = paper_example() | {"objective": {"weighted": {"a": "x"}}}
    fields = [field for field, _ in messages(request)]
    assert fields == ["objective", "objective.weighted.a"]


def test_an_error_about_the_whole_body_is_about_the_request():
    [(field, _)] = messages([1, 2, 3])
    assert field == "request"


def test_a_name_that_is_no_text_is_spelt_with_an_escape_that_encodes():
    path = field_path(("cost", "\ud800", 3))
    assert path == "cost.\\ud800[3]"
    path.encode("utf-8")


def test_a_validators_value_error_keeps_its_text_as_the_reason():
    class Model(BaseModel):
        speed: float

        @field_validator("speed")
        @classmethod
        def positive(cls, value: float) -> float:
            if value <= 0:
                raise ValueError("must be > 0, got a Value error, oddly")
            return value

    with pytest.raises(ValidationError) as caught:
        Model(speed=-1)
    assert validation_messages(caught.value) == [
        ("speed", "must be > 0, got a Value error, oddly")
    ]
