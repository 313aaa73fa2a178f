"""The problem document in the OpenAPI description: each error status a route declares is a
Problem, described in words, and the Problem schema is there for it to refer to."""

from __future__ import annotations

from service.problems.openapi import add_problem_schemas, problem_responses


def test_each_error_status_is_a_described_problem():
    responses = problem_responses(404, 418)
    assert set(responses) == {404, 418}
    assert responses[404]["description"] == "No plan has this id."
    assert responses[418]["description"] == "I'm a Teapot"  # no words of ours: the status phrase
    for response in responses.values():
        assert response["content"] == {
            "application/problem+json": {"schema": {"$ref": "#/components/schemas/Problem"}}
        }


def test_the_problem_schemas_join_those_already_there():
    document = {"components": {"schemas": {"PlanRequest": {"type": "object"}}}}
    add_problem_schemas(document)
    schemas = document["components"]["schemas"]
    assert set(schemas) == {"PlanRequest", "Problem", "FieldError"}
    assert schemas["Problem"]["properties"]["errors"]["items"] == {
        "$ref": "#/components/schemas/FieldError"
    }
    assert "in" in schemas["FieldError"]["properties"]  # the alias, as JSON spells it
