"""The plan request's schema, the contract ``curveplan plan``, ``POST /plan`` and the OpenAPI
document share: every bound it sets refuses the value past it with a 422 naming the field and
takes the value at it; every size has a bound, here or further on; no name is text that cannot
be written; no value of another JSON type is coerced."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from typing import Any

import pytest

from planner.space.moves import DIRECTIONS_3D
from service.schemas import (
    MAX_NAME_LENGTH,
    MAX_OBJECTIVES,
    MAX_RANDOM_WEIGHT,
    MAX_SEED,
    PlanRequest,
    paper_example,
)
from service.zone_specs import MAX_RALLY_POINTS, MAX_VERTICES, MAX_ZONES


def post_raw(client, text: str):
    """POST ``text`` as the body: a lone surrogate escape (``\\ud800``) must reach the server as
    JSON spells it, which ``json=`` (it encodes to UTF-8 first) cannot send."""
    return client.post(
        "/plan", content=text.encode("ascii"), headers={"content-type": "application/json"}
    )


def random_grid(**random: Any) -> dict:
    return paper_example() | {
        "grid": {"rows": 3, "cols": 3},
        "weights": {"random": {"seed": 1} | random},
        "goal": None,
    }


def with_(**fields: Any) -> dict:
    """The paper's request with top-level ``fields`` replaced."""
    return paper_example() | fields


def with_zone(**zone: Any) -> dict:
    """The paper's request with one zone (an exclusion square in metres unless ``zone`` says)."""
    return with_(zones=[{"kind": "exclusion", "polygon_m": SQUARE} | zone])


def polygon_of(count: int) -> list[list[float]]:
    """``count`` vertices on a circle of 5 m around a cell's middle: a valid polygon."""
    angles = [2 * math.pi * k / count for k in range(count)]
    return [[-15 + 5 * math.cos(a), 15 + 5 * math.sin(a)] for a in angles]


SQUARE = [[-12.0, 12.0], [-18.0, 12.0], [-18.0, 18.0], [-12.0, 18.0]]
CENTER = [47.3978, 8.5455]


def with_grid(**grid: Any) -> dict:
    return with_(grid=paper_example()["grid"] | grid)


def with_cost(cost: dict) -> dict:
    request = paper_example()
    request["weights"]["edges"][0]["cost"] = cost
    return request


def with_arrays(arrays: dict) -> dict:
    return with_(weights={"arrays": arrays})


def names(count: int) -> list[str]:
    return [f"objective{i}" for i in range(count)]


def name(length: int) -> str:
    return "n" * length


ARRAY = [[1] * 4] * 4


def spatial(**grid: Any) -> dict:
    """A 2 x 3 x 3 lattice with random weights and the given ``grid`` fields."""
    return random_grid() | {"grid": {"rows": 3, "cols": 3, "layers": 2} | grid, "moves": "NWU"}


ENERGY = {"mass_kg": 2.5, "cruise_power_w": 180.0, "speed_mps": 12.0, "efficiency": 0.7}


def with_energy(**energy: Any) -> dict:
    return spatial() | {"energy": ENERGY | energy}

# (the schema path of a bound, its JSON Schema keyword): (the request with a value put in, the
# value at the bound, the value just past it, the field a 422 names).
BOUNDS: dict[tuple[str, str], tuple[Callable[[Any], dict], Any, Any, str]] = {
    ("grid.rows", "minimum"): (lambda v: with_grid(rows=v), 1, 0, "grid.rows"),
    ("grid.cols", "minimum"): (lambda v: with_grid(cols=v), 1, 0, "grid.cols"),
    ("grid.cell_size_m", "minimum"): (lambda v: with_grid(cell_size_m=v), 0.01, 0.0099,
                                      "grid.cell_size_m"),
    ("grid.cell_size_m", "maximum"): (lambda v: with_grid(cell_size_m=v), 10_000, 10_000.5,
                                      "grid.cell_size_m"),
    ("grid.up_m[][]", "minimum"): (lambda v: with_grid(up_m=[[v] * 4] * 4), -10_000, -10_000.5,
                                   "grid.up_m[0][0]"),
    ("grid.up_m[][]", "maximum"): (lambda v: with_grid(up_m=[[v] * 4] * 4), 10_000, 10_000.5,
                                   "grid.up_m[0][0]"),
    ("grid.layers", "minimum"): (lambda v: spatial(layers=v), 1, 0, "grid.layers"),
    ("grid.layer_height_m", "minimum"): (lambda v: spatial(layer_height_m=v), 0.01, 0.0099,
                                         "grid.layer_height_m"),
    ("grid.layer_height_m", "maximum"): (lambda v: spatial(layer_height_m=v), 10_000, 10_000.5,
                                         "grid.layer_height_m"),
    ("grid.base_alt_m", "minimum"): (lambda v: spatial(base_alt_m=v), -10_000, -10_000.5,
                                     "grid.base_alt_m"),
    ("grid.base_alt_m", "maximum"): (lambda v: spatial(base_alt_m=v), 10_000, 10_000.5,
                                     "grid.base_alt_m"),
    ("grid.terrain_m[][]", "minimum"): (lambda v: spatial(terrain_m=[[v] * 3] * 3), -10_000,
                                        -10_000.5, "grid.terrain_m[0][0]"),
    ("grid.terrain_m[][]", "maximum"): (lambda v: spatial(terrain_m=[[v] * 3] * 3), 10_000,
                                        10_000.5, "grid.terrain_m[0][0]"),
    ("grid.terrain_clearance_m", "minimum"): (lambda v: spatial(terrain_clearance_m=v), 0, -0.5,
                                              "grid.terrain_clearance_m"),
    ("grid.terrain_clearance_m", "maximum"): (lambda v: spatial(terrain_clearance_m=v), 10_000,
                                              10_000.5, "grid.terrain_clearance_m"),
    **{(f"energy.{field}", keyword): (lambda v, field=field: with_energy(**{field: v}), at, past,
                                      f"energy.{field}")
       for field, keyword, at, past in (
           ("mass_kg", "exclusiveMinimum", 1e-9, 0), ("mass_kg", "maximum", 100_000, 100_001),
           ("cruise_power_w", "exclusiveMinimum", 1e-9, 0),
           ("cruise_power_w", "maximum", 1e7, 1e7 + 1),
           ("speed_mps", "exclusiveMinimum", 1e-9, 0), ("speed_mps", "maximum", 500, 500.5),
           ("efficiency", "exclusiveMinimum", 1e-9, 0), ("efficiency", "maximum", 1, 1.01))},
    ("weights.edges[].cost", "maxProperties"): (
        lambda v: with_cost(dict.fromkeys(names(v), 1)), MAX_OBJECTIVES, MAX_OBJECTIVES + 1,
        "weights.edges[0].cost"),
    ("weights.edges[].cost.<name>", "minLength"): (
        lambda v: with_cost({name(v): 1}), 1, 0, "weights.edges[0].cost"),
    ("weights.edges[].cost.<name>", "maxLength"): (
        lambda v: with_cost({name(v): 1}), MAX_NAME_LENGTH, MAX_NAME_LENGTH + 1,
        "weights.edges[0].cost"),
    ("weights.arrays", "maxProperties"): (
        lambda v: with_arrays({n: {"N": ARRAY} for n in names(v)}), MAX_OBJECTIVES,
        MAX_OBJECTIVES + 1, "weights.arrays"),
    ("weights.arrays.<name>", "minLength"): (
        lambda v: with_arrays({name(v): {"N": ARRAY}}), 1, 0, "weights.arrays"),
    ("weights.arrays.<name>", "maxLength"): (
        lambda v: with_arrays({name(v): {"N": ARRAY}}), MAX_NAME_LENGTH, MAX_NAME_LENGTH + 1,
        "weights.arrays"),
    ("weights.arrays.*", "maxProperties"): (
        lambda v: with_arrays({"time": dict.fromkeys(names(v), ARRAY)}), len(DIRECTIONS_3D),
        len(DIRECTIONS_3D) + 1, "weights.arrays.time"),
    ("weights.arrays.*.<name>", "minLength"): (
        lambda v: with_arrays({"time": {name(v): ARRAY}}), 1, 0, "weights.arrays.time"),
    ("weights.arrays.*.<name>", "maxLength"): (
        lambda v: with_arrays({"time": {name(v): ARRAY}}), MAX_NAME_LENGTH,
        MAX_NAME_LENGTH + 1, "weights.arrays.time"),
    ("weights.random.objectives", "minItems"): (
        lambda v: random_grid(objectives=names(v)), 1, 0, "weights.random.objectives"),
    ("weights.random.objectives", "maxItems"): (
        lambda v: random_grid(objectives=names(v)), MAX_OBJECTIVES, MAX_OBJECTIVES + 1,
        "weights.random.objectives"),
    ("weights.random.objectives[]", "minLength"): (
        lambda v: random_grid(objectives=[name(v)]), 1, 0, "weights.random.objectives[0]"),
    ("weights.random.objectives[]", "maxLength"): (
        lambda v: random_grid(objectives=[name(v)]), MAX_NAME_LENGTH, MAX_NAME_LENGTH + 1,
        "weights.random.objectives[0]"),
    ("weights.random.low", "minimum"): (lambda v: random_grid(low=v), 0, -1, "weights.random.low"),
    ("weights.random.low", "maximum"): (
        lambda v: random_grid(low=v, high=v), MAX_RANDOM_WEIGHT, MAX_RANDOM_WEIGHT + 1,
        "weights.random.low"),
    ("weights.random.high", "minimum"): (
        lambda v: random_grid(low=0, high=v), 0, -1, "weights.random.high"),
    ("weights.random.high", "maximum"): (
        lambda v: random_grid(high=v), MAX_RANDOM_WEIGHT, MAX_RANDOM_WEIGHT + 1,
        "weights.random.high"),
    ("weights.random.seed", "minimum"): (lambda v: random_grid(seed=v), 0, -1,
                                         "weights.random.seed"),
    ("weights.random.seed", "maximum"): (lambda v: random_grid(seed=v), MAX_SEED, MAX_SEED + 1,
                                         "weights.random.seed"),
    ("objective", "minLength"): (lambda v: with_(objective=name(v)), 1, 0, "objective"),
    ("objective", "maxLength"): (lambda v: with_(objective=name(v)), MAX_NAME_LENGTH,
                                 MAX_NAME_LENGTH + 1, "objective"),
    ("objective.weighted", "maxProperties"): (
        lambda v: with_(objective={"weighted": dict.fromkeys(names(v), 1)}), MAX_OBJECTIVES,
        MAX_OBJECTIVES + 1, "objective.weighted"),
    ("objective.weighted.<name>", "minLength"): (
        lambda v: with_(objective={"weighted": {name(v): 1}}), 1, 0, "objective.weighted"),
    ("objective.weighted.<name>", "maxLength"): (
        lambda v: with_(objective={"weighted": {name(v): 1}}), MAX_NAME_LENGTH,
        MAX_NAME_LENGTH + 1, "objective.weighted"),
    ("tie_cap", "minimum"): (lambda v: with_(tie_cap=v), 1, 0, "tie_cap"),
    ("tie_cap", "maximum"): (lambda v: with_(tie_cap=v), 1000, 1001, "tie_cap"),
    ("curve.profile_samples", "minimum"): (
        lambda v: with_(curve={"profile_samples": v}), 2, 1, "curve.profile_samples"),
    ("waypoints.spacing_m", "exclusiveMinimum"): (
        lambda v: with_(waypoints={"spacing_m": v}), 1e-9, 0, "waypoints.spacing_m"),
    ("waypoints.count", "minimum"): (lambda v: with_(waypoints={"count": v}), 2, 1,
                                     "waypoints.count"),
    ("origin.lat", "minimum"): (lambda v: with_(origin={"lat": v, "lon": 0}), -90, -90.5,
                                "origin.lat"),
    ("origin.lat", "maximum"): (lambda v: with_(origin={"lat": v, "lon": 0}), 90, 90.5,
                                "origin.lat"),
    ("origin.lon", "minimum"): (lambda v: with_(origin={"lat": 0, "lon": v}), -180, -180.5,
                                "origin.lon"),
    ("origin.lon", "maximum"): (lambda v: with_(origin={"lat": 0, "lon": v}), 180, 180.5,
                                "origin.lon"),
    ("origin.alt_m", "minimum"): (
        lambda v: with_(origin={"lat": 0, "lon": 0, "alt_m": v}), -500, -500.5, "origin.alt_m"),
    ("origin.alt_m", "maximum"): (
        lambda v: with_(origin={"lat": 0, "lon": 0, "alt_m": v}), 10_000, 10_000.5,
        "origin.alt_m"),
    ("mission.speed_mps", "exclusiveMinimum"): (
        lambda v: with_(mission={"speed_mps": v}), 1e-9, 0, "mission.speed_mps"),
    ("mission.acceptance_radius_m", "exclusiveMinimum"): (
        lambda v: with_(mission={"acceptance_radius_m": v}), 1e-9, 0,
        "mission.acceptance_radius_m"),
    ("zones", "maxItems"): (lambda v: with_(zones=[{"kind": "exclusion", "polygon_m": SQUARE}]
                                            * v), MAX_ZONES, MAX_ZONES + 1, "zones"),
    **{(f"zones[].{field}", keyword): (lambda v, field=field: with_zone(**{field: v}), at, past,
                                       f"zones[0].{field}")
       for field in ("floor_m", "ceiling_m")
       for keyword, at, past in (("minimum", -500, -500.5), ("maximum", 10_000, 10_000.5))},
    ("zones[].polygon_m", "minItems"): (lambda v: with_zone(polygon_m=SQUARE[:v]), 3, 2,
                                        "zones[0].polygon_m"),
    ("zones[].polygon_m", "maxItems"): (lambda v: with_zone(polygon_m=polygon_of(v)), MAX_VERTICES,
                                        MAX_VERTICES + 1, "zones[0].polygon_m"),
    ("zones[].polygon_m[]", "minItems"): (
        lambda v: with_zone(polygon_m=[[-12.0, 12.0][:v], *SQUARE[1:]]), 2, 1,
        "zones[0].polygon_m[0]"),
    ("zones[].polygon_m[]", "maxItems"): (
        lambda v: with_zone(polygon_m=[[-12.0, 12.0, 0.0][:v], *SQUARE[1:]]), 2, 3,
        "zones[0].polygon_m[0]"),
    ("zones[].polygon", "minItems"): (
        lambda v: with_zone(polygon_m=None, polygon=[CENTER] * v), 3, 2, "zones[0].polygon"),
    ("zones[].polygon", "maxItems"): (
        lambda v: with_zone(polygon_m=None, polygon=[CENTER] * v), MAX_VERTICES,
        MAX_VERTICES + 1, "zones[0].polygon"),
    ("zones[].polygon[]", "minItems"): (
        lambda v: with_zone(polygon_m=None, polygon=[CENTER[:v]] * 3), 2, 1,
        "zones[0].polygon[0]"),
    ("zones[].polygon[]", "maxItems"): (
        lambda v: with_zone(polygon_m=None, polygon=[[*CENTER, 0.0][:v]] * 3), 2, 3,
        "zones[0].polygon[0]"),
    ("zones[].circle.center", "minItems"): (
        lambda v: with_zone(polygon_m=None, circle={"center": CENTER[:v], "radius_m": 1}), 2, 1,
        "zones[0].circle.center"),
    ("zones[].circle.center", "maxItems"): (
        lambda v: with_zone(polygon_m=None, circle={"center": [*CENTER, 0][:v], "radius_m": 1}),
        2, 3, "zones[0].circle.center"),
    ("zones[].circle.radius_m", "exclusiveMinimum"): (
        lambda v: with_zone(polygon_m=None, circle={"center": CENTER, "radius_m": v}), 1e-9, 0,
        "zones[0].circle.radius_m"),
    ("zones[].circle.radius_m", "maximum"): (
        lambda v: with_zone(polygon_m=None, circle={"center": CENTER, "radius_m": v}), 1e6,
        1e6 + 1, "zones[0].circle.radius_m"),
    ("zones[].circle_m.center", "minItems"): (
        lambda v: with_zone(polygon_m=None, circle_m={"center": [-15, 15][:v], "radius_m": 1}),
        2, 1, "zones[0].circle_m.center"),
    ("zones[].circle_m.center", "maxItems"): (
        lambda v: with_zone(polygon_m=None, circle_m={"center": [-15, 15, 0][:v],
                                                      "radius_m": 1}),
        2, 3, "zones[0].circle_m.center"),
    ("zones[].circle_m.radius_m", "exclusiveMinimum"): (
        lambda v: with_zone(polygon_m=None, circle_m={"center": [-15, 15], "radius_m": v}),
        1e-9, 0, "zones[0].circle_m.radius_m"),
    ("zones[].circle_m.radius_m", "maximum"): (
        lambda v: with_zone(polygon_m=None, circle_m={"center": [-15, 15], "radius_m": v}),
        1e6, 1e6 + 1, "zones[0].circle_m.radius_m"),
    ("zones[].factor", "maxProperties"): (
        lambda v: with_zone(kind="cost", factor=dict.fromkeys(names(v), 2)), 8, 9,
        "zones[0].factor"),
    ("zones[].factor.<name>", "minLength"): (
        lambda v: with_zone(kind="cost", factor={name(v): 2}), 1, 0, "zones[0].factor"),
    ("zones[].factor.<name>", "maxLength"): (
        lambda v: with_zone(kind="cost", factor={name(v): 2}), 64, 65, "zones[0].factor"),
    ("zones[].factor.*", "minimum"): (
        lambda v: with_zone(kind="cost", factor={"time": v}), 0, -0.5, "zones[0].factor.time"),
    ("zones[].factor.*", "maximum"): (
        lambda v: with_zone(kind="cost", factor={"time": v}), 1e6, 1e6 + 1,
        "zones[0].factor.time"),
    ("margin_m", "minimum"): (lambda v: with_(margin_m=v), 0, -0.5, "margin_m"),
    ("margin_m", "maximum"): (lambda v: with_(margin_m=v), 10_000, 10_000.5, "margin_m"),
    ("rally", "maxItems"): (lambda v: with_(rally=[[*CENTER, 30.0]] * v), MAX_RALLY_POINTS,
                            MAX_RALLY_POINTS + 1, "rally"),
    ("rally[]", "minItems"): (lambda v: with_(rally=[[*CENTER, 30.0][:v]]), 3, 2, "rally[0]"),
    ("rally[]", "maxItems"): (lambda v: with_(rally=[[*CENTER, 30.0, 0.0][:v]]), 3, 4,
                              "rally[0]"),
    ("fence.return_point", "minItems"): (
        lambda v: with_(fence={"return_point": [*CENTER, 30.0][:v]}), 3, 2,
        "fence.return_point"),
    ("fence.return_point", "maxItems"): (
        lambda v: with_(fence={"return_point": [*CENTER, 30.0, 0.0][:v]}), 3, 4,
        "fence.return_point"),
    ("vehicle.min_turn_radius_m", "exclusiveMinimum"): (
        lambda v: with_(vehicle={"min_turn_radius_m": v}), 1e-9, 0,
        "vehicle.min_turn_radius_m"),
    ("vehicle.min_turn_radius_m", "maximum"): (
        lambda v: with_(vehicle={"min_turn_radius_m": v}), 1e5, 1e5 + 1,
        "vehicle.min_turn_radius_m"),
    ("vehicle.speed_mps", "exclusiveMinimum"): (
        lambda v: with_(vehicle={"speed_mps": v, "max_bank_deg": 30}), 1e-9, 0,
        "vehicle.speed_mps"),
    ("vehicle.speed_mps", "maximum"): (
        lambda v: with_(vehicle={"speed_mps": v, "max_bank_deg": 30}), 500, 500.5,
        "vehicle.speed_mps"),
    **{(f"vehicle.{field}", keyword): (lambda v, field=field: with_(vehicle={field: v}), at,
                                       past, f"vehicle.{field}")
       for field in ("max_climb_deg", "max_descent_deg")
       for keyword, at, past in (("exclusiveMinimum", 1e-9, 0), ("maximum", 90, 90.5))},
    ("vehicle.max_bank_deg", "exclusiveMinimum"): (
        lambda v: with_(vehicle={"speed_mps": 10, "max_bank_deg": v}), 1e-9, 0,
        "vehicle.max_bank_deg"),
    ("vehicle.max_bank_deg", "exclusiveMaximum"): (
        lambda v: with_(vehicle={"speed_mps": 10, "max_bank_deg": v}), 89.999, 90,
        "vehicle.max_bank_deg"),
}

BOUND_KEYWORDS = ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum", "minLength",
                  "maxLength", "minItems", "maxItems", "minProperties", "maxProperties")


def _bounds(schema: dict, defs: dict, path: str, found: set[tuple[str, str]]) -> None:
    """Every ``(path, keyword)`` of a bound in ``schema``, paths spelt as :data:`BOUNDS`."""
    if "$ref" in schema:
        schema = defs[schema["$ref"].rsplit("/", 1)[1]]
    for branch in schema.get("anyOf", []):
        _bounds(branch, defs, path, found)
    found |= {(path, keyword) for keyword in BOUND_KEYWORDS if keyword in schema}
    if "items" in schema:
        _bounds(schema["items"], defs, path + "[]", found)
    for field, spec in schema.get("properties", {}).items():
        _bounds(spec, defs, f"{path}.{field}".lstrip("."), found)
    if isinstance(schema.get("additionalProperties"), dict):
        _bounds(schema["additionalProperties"], defs, path + ".*", found)
    if isinstance(schema.get("propertyNames"), dict):
        _bounds(schema["propertyNames"], defs, path + ".<name>", found)


def test_every_bound_of_the_schema_is_tried_here():
    schema = PlanRequest.model_json_schema()
    found: set[tuple[str, str]] = set()
    _bounds(schema, schema.get("$defs", {}), "", found)
    assert found == set(BOUNDS)


@pytest.mark.parametrize("bound", BOUNDS, ids=lambda bound: f"{bound[0]} {bound[1]}")
def test_a_value_past_a_bound_is_a_422_naming_the_field_and_one_at_it_is_taken(
    client, assert_problem, bound
):
    make, at, past, field = BOUNDS[bound]
    PlanRequest.model_validate(make(at))
    problem = assert_problem(client.post("/plan", json=make(past)), 422)
    assert problem["type"] == "urn:curveplan:problem:invalid-request"
    fields = [error["field"] for error in problem["errors"]]
    assert any(f == field or f.startswith((field + ".", field + "[")) for f in fields), fields
    assert client.get("/plans").json()["total"] == 0


# A lone surrogate as JSON writes it: valid JSON, but no character UTF-8 can encode.
SURROGATE = "\\ud800"

# (the body with a lone surrogate put in, the field the problem must name)
SURROGATE_BODIES = {
    "objective drawn": (
        json.dumps(random_grid(objectives=["distance", "SURROGATE"])),
        "weights.random.objectives[1]",
    ),
    "cost name": (
        json.dumps(paper_example()).replace('"time"', '"timeSURROGATE"', 1),
        "weights.edges[0].cost",
    ),
    "weighted objective name": (
        json.dumps(paper_example() | {"objective": {"weighted": {"distance": 1, "SURROGATE": 1}}}),
        "objective.weighted",
    ),
    "objective asked for": (json.dumps(paper_example() | {"objective": "SURROGATE"}), "objective"),
    "array objective": (
        json.dumps(
            paper_example()
            | {"weights": {"arrays": {"SURROGATE": {"N": [[1] * 4] * 4, "W": [[1] * 4] * 4}}}}
        ),
        "weights.arrays",
    ),
    "unknown field": (json.dumps(paper_example() | {"SURROGATE": 1}), ""),
}


@pytest.mark.parametrize("case", SURROGATE_BODIES, ids=list(SURROGATE_BODIES))
def test_a_lone_surrogate_in_any_name_is_a_422_naming_the_field(client, assert_problem, case):
    text, field = SURROGATE_BODIES[case]
    response = post_raw(client, text.replace("SURROGATE", SURROGATE))
    problem = assert_problem(response, 422)
    assert problem["type"] == "urn:curveplan:problem:invalid-request"
    assert any(error["field"].startswith(field) for error in problem["errors"]), problem
    response.content.decode("utf-8")  # the answer itself is text
    assert client.get("/plans").json()["total"] == 0


def test_the_surrogate_is_named_in_the_reason_as_an_escape(client):
    text = json.dumps(random_grid(objectives=["SURROGATE"])).replace("SURROGATE", SURROGATE)
    (error,) = post_raw(client, text).json()["errors"]
    assert error["field"] == "weights.random.objectives[0]"
    assert "'\\ud800'" in error["reason"]
    assert "lone surrogate" in error["reason"]


@pytest.mark.parametrize(
    ("random", "field"),
    [
        ({"high": 2**63}, "weights.random.high"),  # numpy's generator stops at 2**63 - 1
        ({"high": 2**64 + 1}, "weights.random.high"),
        ({"low": 2**63, "high": 2**63}, "weights.random.low"),
        ({"low": 5, "high": 4}, "weights.random"),
        ({"seed": 2**80}, "weights.random.seed"),
    ],
)
def test_random_weights_beyond_what_the_planner_represents_are_a_422(
    client, assert_problem, random, field
):
    assert_problem(client.post("/plan", json=random_grid(**random)), 422, field)


def test_the_largest_random_weight_plans_exact_integer_costs(client):
    low = MAX_RANDOM_WEIGHT - 1
    plan = client.post("/plan", json=random_grid(low=low, high=MAX_RANDOM_WEIGHT)).json()
    costs = plan["path"]["costs"]
    # Exact, as the bound promises: four edges of weights low or low + 1, summed in float64.
    assert all(float(c).is_integer() and 4 * low <= c <= 4 * (low + 1) for c in costs.values())


# Sizes the request schema leaves without a bound of its own, each with what bounds it instead.
# A new list, map or text field must get a bound, or a line here saying what bounds it.
BOUNDED_ELSEWHERE = {
    "grid.up_m": "the body size; then checked against rows x cols",
    "grid.up_m[]": "the body size; then checked against cols",
    "weights.edges": "the body size (an edge is some 40 bytes)",
    "weights.arrays.*.*": "the body size; then checked against rows x cols",
    "weights.arrays.*.*[]": "the body size; then checked against cols (or rows, by layer)",
    "weights.arrays.*.*[][]": "the body size; then checked against cols",
    "grid.terrain_m": "the body size; then checked against rows x cols",
    "grid.terrain_m[]": "the body size; then checked against cols",
    "blocked": "the body size (an id is at least 2 bytes)",
}


def _unbounded(schema: dict, defs: dict, path: str, found: list[str]) -> None:
    """The paths in ``schema`` of lists, maps and texts without a maximum size."""
    if "$ref" in schema:
        schema = defs[schema["$ref"].rsplit("/", 1)[1]]
    for branch in schema.get("anyOf", []):
        _unbounded(branch, defs, path, found)
    kind = schema.get("type")
    limit = {"array": "maxItems", "object": "maxProperties", "string": "maxLength"}.get(kind)
    # A model (no additionalProperties map) has the size its fields give it.
    is_map = isinstance(schema.get("additionalProperties"), dict)
    fixed = "enum" in schema or "const" in schema or (kind == "object" and not is_map)
    if limit and limit not in schema and not fixed:
        found.append(path)
    if kind == "array" and "items" in schema:
        _unbounded(schema["items"], defs, path + "[]", found)
    for name, field in schema.get("properties", {}).items():
        _unbounded(field, defs, f"{path}.{name}".lstrip("."), found)
    extra = schema.get("additionalProperties")
    if isinstance(extra, dict):
        _unbounded(extra, defs, path + ".*", found)
    names = schema.get("propertyNames")
    if isinstance(names, dict):
        _unbounded(names, defs, path + ".<name>", found)


def test_every_size_a_request_sets_has_a_bound():
    schema = PlanRequest.model_json_schema()
    found: list[str] = []
    _unbounded(schema, schema.get("$defs", {}), "", found)
    assert sorted(set(found)) == sorted(BOUNDED_ELSEWHERE)


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda r: r["grid"].update(rows="4"), "grid.rows"),
        (lambda r: r["grid"].update(rows=4.5), "grid.rows"),
        (lambda r: r["mission"].update(takeoff=0), "mission.takeoff"),
        (lambda r: r.update(blocked=["7"]), "blocked[0]"),
    ],
)
def test_a_value_of_another_json_type_is_refused_not_coerced(client, assert_problem, edit, field):
    request = paper_example()
    edit(request)
    assert_problem(client.post("/plan", json=request), 422, field)
