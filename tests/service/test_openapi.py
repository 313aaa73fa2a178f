"""The OpenAPI document: committed and current, described, exemplified, and telling the truth."""

from __future__ import annotations

import json

import jsonschema_rs
import pytest

from service.app import OPENAPI_PATH, openapi_document, openapi_text, write_openapi
from service.pipeline import make_plan
from service.schemas import PlanRequest, paper_example

DOCUMENT = openapi_document()
SCHEMAS = DOCUMENT["components"]["schemas"]
OPERATIONS = [
    (method.upper(), path, operation)
    for path, item in DOCUMENT["paths"].items()
    for method, operation in item.items()
]


def test_the_committed_document_is_the_apps():
    committed = OPENAPI_PATH.read_text()
    # The parsed comparison first: its failure shows which part differs.
    assert json.loads(committed) == DOCUMENT, (
        "openapi/openapi.json is stale: regenerate it with `curveplan openapi`"
    )
    assert committed == openapi_text()


def test_write_openapi_writes_the_apps_document(tmp_path):
    path = write_openapi(tmp_path / "openapi" / "openapi.json")
    assert json.loads(path.read_text()) == DOCUMENT


@pytest.mark.parametrize("name", sorted(SCHEMAS))
def test_every_schema_has_a_description_and_an_example_that_fits_it(name):
    schema = SCHEMAS[name]
    assert schema.get("description"), name
    assert schema.get("examples"), name
    validator = jsonschema_rs.Draft202012Validator(
        {"$ref": f"#/components/schemas/{name}", "components": DOCUMENT["components"]}
    )
    for example in schema["examples"]:
        errors = [error.message for error in validator.iter_errors(example)]
        assert not errors, (name, errors)


@pytest.mark.parametrize("name", sorted(SCHEMAS))
def test_every_property_is_described(name):
    undescribed = [
        prop for prop, spec in SCHEMAS[name].get("properties", {}).items()
        if not spec.get("description")
    ]
    assert not undescribed, (name, undescribed)


def test_the_plan_request_example_is_the_papers_4x4_request():
    assert SCHEMAS["PlanRequest"]["examples"] == [paper_example()]


def assert_agrees(example, real, where: str = "") -> None:
    """``example`` says what ``real`` holds: equal, floats to 0.1 % (the planner's numerics may
    move in the last digits), a list in the example being the first entries of the real one."""
    if isinstance(example, dict):
        assert isinstance(real, dict), where
        assert set(example) == set(real), where
        for key in example:
            assert_agrees(example[key], real[key], f"{where}.{key}")
    elif isinstance(example, list):
        assert isinstance(real, list), where
        assert 0 < len(example) <= len(real) or example == real, where
        for index, (mine, theirs) in enumerate(zip(example, real, strict=False)):
            assert_agrees(mine, theirs, f"{where}[{index}]")
    elif isinstance(example, float):
        assert example == pytest.approx(real, rel=1e-3, abs=1e-9), where
    else:
        assert example == real, where


def test_the_plan_document_example_is_the_papers_request_as_planned():
    (example,) = SCHEMAS["PlanDocument"]["examples"]
    real = make_plan(PlanRequest.model_validate(paper_example()))
    # FastAPI writes the document without nulls, so a field the paper's plan leaves null (it
    # asks for no zones, no vehicle) is absent from the example.
    shown = {key: value for key, value in real.items() if value is not None}
    assert set(example) - {"id", "created_at"} == set(shown)
    assert set(example["timings_ms"]) == set(real["timings_ms"])
    for key in set(shown) - {"timings_ms"}:
        assert_agrees(example[key], real[key], key)


def test_every_field_of_a_real_plan_is_documented():
    real = make_plan(PlanRequest.model_validate(paper_example()))
    documented = set(SCHEMAS["PlanDocument"]["properties"])
    assert set(real) <= documented
    assert set(SCHEMAS["PlanDocument"]["required"]) - {"id", "created_at"} <= set(real)


@pytest.mark.parametrize(("method", "path", "operation"), OPERATIONS, ids=lambda v: str(v)[:20])
def test_every_operation_is_summarised_and_its_errors_are_problems(method, path, operation):
    assert operation.get("summary"), (method, path)
    errors = {code: r for code, r in operation["responses"].items() if code[0] in "45"}
    for code, response in errors.items():
        if path == "/health":  # its 503 is the health document itself
            continue
        (media_type,) = response["content"]
        assert media_type == "application/problem+json", (method, path, code)
        schema = response["content"][media_type]["schema"]
        assert schema == {"$ref": "#/components/schemas/Problem"}


@pytest.mark.parametrize(("method", "path", "operation"), OPERATIONS, ids=lambda v: str(v)[:20])
def test_writes_and_vehicle_reads_declare_the_api_key_and_its_401_and_other_reads_do_not(
    method, path, operation
):
    writes = method in ("POST", "PUT", "PATCH", "DELETE")
    # These two name or ask a vehicle: what it holds, where an upload goes.
    vehicle_reads = (method, path) in {
        ("GET", "/autopilot/mission"),
        ("GET", "/plans/{plan_id}/upload"),
    }
    keyed = writes or vehicle_reads
    assert (operation.get("security") == [{"ApiKey": []}]) is keyed, (method, path)
    assert ("401" in operation["responses"]) is keyed, (method, path)


def test_the_api_key_scheme_is_a_bearer_token():
    scheme = DOCUMENT["components"]["securitySchemes"]["ApiKey"]
    assert (scheme["type"], scheme["scheme"]) == ("http", "bearer")


def test_the_document_does_not_depend_on_the_settings(monkeypatch):
    monkeypatch.setenv("CURVEPLAN_API_KEYS", "some-key")
    monkeypatch.setenv("CURVEPLAN_MAX_BODY_BYTES", "4096")
    monkeypatch.setenv("CURVEPLAN_AUTOPILOT_EMBEDDED", "false")
    assert openapi_document() == DOCUMENT
