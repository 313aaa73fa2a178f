"""The plan document's fence and rally points: which zones become the vehicle's fence, where
their vertices land on the map, and errors that name the request's own fields."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mavlink.mission import MissionError, fence_zones, mission_from_dict, rally_points
from mavlink.mission.geo import geodetic_to_enu
from mavlink.mission.items import Command, MissionType
from service.pipeline import make_plan
from service.schemas import PlanRequest
from service.zones import FenceSources, rally_field, request_fence, request_rally

from .zoned_requests import (
    AROUND_GRID,
    COST_M,
    EXCLUDED_CIRCLE_M,
    HOME,
    RALLY,
    RETURN_POINT,
    lat_lon,
    with_flavour,
    zoned_body,
)

#: The wire holds degrees x 1e7: a vertex moves by at most half of that in latitude (5.6 mm)
#: and in longitude (5.6 mm x cos(lat)) at once, under 8 mm in any axes.
WIRE_ROUNDING_M = 0.008


def request_of(body: dict) -> PlanRequest:
    return PlanRequest.model_validate(body)


def test_the_plan_carries_the_fence_of_its_boundaries_and_its_rally_points():
    document = make_plan(request_of(zoned_body()))
    fence = mission_from_dict(document["fence"])
    rally = mission_from_dict(document["rally"])
    assert (fence.mission_type, rally.mission_type) == (MissionType.FENCE, MissionType.RALLY)
    assert fence.flavour == rally.flavour == "ardupilot"
    zones = fence_zones(fence)
    # The inclusion polygon in WGS84, its vertices as given (to the wire's 1e-7 degree); the
    # cost zone is the planner's alone; the circle in metres placed on the map.
    (polygon,) = zones.polygons
    assert polygon.inclusion is True
    assert [(round(lat * 1e7), round(lon * 1e7)) for lat, lon in polygon.vertices] == [
        (round(lat * 1e7), round(lon * 1e7)) for lat, lon in AROUND_GRID
    ]
    (circle,) = zones.circles
    assert circle.inclusion is False
    assert circle.radius_m == EXCLUDED_CIRCLE_M["radius_m"]
    east_north = geodetic_to_enu(np.array([[circle.lat, circle.lon]]), HOME)[0]
    assert east_north == pytest.approx(EXCLUDED_CIRCLE_M["center"], abs=WIRE_ROUNDING_M)
    assert zones.return_point == tuple(RETURN_POINT)
    assert rally_points(rally) == [tuple(point) for point in RALLY]
    assert fence.items[-1].command == Command.NAV_FENCE_RETURN_POINT


def test_a_px4_plan_has_a_px4_fence_and_rally_points():
    document = make_plan(request_of(with_flavour(zoned_body(), "px4")))
    assert document["fence"]["flavour"] == document["rally"]["flavour"] == "px4"


@pytest.mark.parametrize(
    "changes",
    [
        {"zones": [{"kind": "cost", "polygon_m": COST_M, "factor": {"time": 2}}], "rally": [],
         "fence": {}},
        {"zones": [], "rally": [], "fence": {}},
    ],
    ids=["cost zones only", "nothing"],
)
def test_without_a_boundary_return_point_or_rally_point_both_are_null(changes):
    document = make_plan(request_of(zoned_body(**changes)))
    assert document["fence"] is None
    assert document["rally"] is None
    assert document["mission"] is not None


def test_without_an_origin_there_is_no_fence_and_no_rally():
    body = zoned_body(origin=None)
    body["zones"] = [z for z in body["zones"] if "polygon" not in z]  # WGS84 needs the origin
    document = make_plan(request_of(body))
    assert (document["mission"], document["fence"], document["rally"]) == (None, None, None)


def test_a_return_point_alone_is_a_fence():
    fence = request_fence(request_of(zoned_body(zones=[])))
    assert [item.command for item in fence.items] == [Command.NAV_FENCE_RETURN_POINT]


metres = st.floats(-500, 500, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    rotation=st.floats(-180, 180, allow_nan=False),
    vertices=st.lists(st.tuples(metres, metres), min_size=3, max_size=8),
    center=st.tuples(metres, metres),
    radius=st.floats(0.5, 1000, allow_nan=False),
)
def test_zones_in_metres_land_where_the_waypoints_of_that_place_would(
    rotation, vertices, center, radius
):
    # Placed with the origin and the rotation: the map's point, taken back into the grid's
    # axes, is the zone's (the waypoints' own conversion is mavlink's geodetic_to_enu too).
    body = zoned_body(rotation_deg=rotation, zones=[
        {"kind": "exclusion", "polygon_m": vertices},
        {"kind": "inclusion", "circle_m": {"center": center, "radius_m": radius}},
    ])
    zones = fence_zones(request_fence(request_of(body)))
    (polygon,) = zones.polygons
    back = geodetic_to_enu(np.array(polygon.vertices), HOME, rotation_deg=rotation)
    assert back == pytest.approx(np.array(vertices), abs=WIRE_ROUNDING_M)
    (circle,) = zones.circles
    back = geodetic_to_enu(np.array([[circle.lat, circle.lon]]), HOME, rotation_deg=rotation)
    assert back[0] == pytest.approx(center, abs=WIRE_ROUNDING_M)
    assert (polygon.inclusion, circle.inclusion) == (False, True)


SHAPES = {
    "polygon": {"polygon": AROUND_GRID[:3]},
    "polygon_m": {"polygon_m": COST_M},
    "circle": {"circle": {"center": lat_lon(-20, 10), "radius_m": 2.0}},
    "circle_m": {"circle_m": EXCLUDED_CIRCLE_M},
}
zone_specs = st.tuples(
    st.sampled_from(["exclusion", "inclusion", "cost"]), st.sampled_from(sorted(SHAPES))
)


@settings(max_examples=80, deadline=None)
@given(before=st.lists(zone_specs, max_size=6), after=st.lists(zone_specs, max_size=6),
       kind=st.sampled_from(["exclusion", "inclusion"]),
       shape=st.sampled_from(["circle", "circle_m"]))
def test_a_circle_the_wire_cannot_carry_is_named_by_its_place_in_the_request(
    before, after, kind, shape
):
    # 1e-50 m is a radius the request's schema takes (> 0) but float32 rounds to 0, which no
    # fence circle may have: the builder refuses its `fence.circles[k].radius_m`, and the user
    # reads the request's own `zones[i].<shape>.radius_m` whatever zones come before it.
    def spec(kind: str, shape: str) -> dict:
        return {"kind": kind, **copy.deepcopy(SHAPES[shape])} | (
            {"factor": {"time": 2}} if kind == "cost" else {}
        )

    bad = {"kind": kind, shape: {"center": SHAPES[shape][shape]["center"], "radius_m": 1e-50}}
    zones = [spec(*z) for z in before] + [bad] + [spec(*z) for z in after]
    with pytest.raises(MissionError) as refused:
        request_fence(request_of(zoned_body(zones=zones)))
    assert refused.value.field == f"zones[{len(before)}].{shape}.radius_m"
    assert "radius" in refused.value.reason


def test_a_rally_point_the_builder_refuses_is_named_as_the_request_places_it():
    # The schema refuses such a point first (its ranges are the builder's); past it, the
    # builder's `rally.points[1]` is still told as the request's `rally[1]`.
    request = request_of(zoned_body()).model_copy(update={"rally": [RALLY[0], (91.0, 8.5, 30)]})
    with pytest.raises(MissionError) as refused:
        request_rally(request)
    assert refused.value.field == "rally[1]"
    assert "latitude" in refused.value.reason


@settings(max_examples=100, deadline=None)
@given(polygons=st.lists(st.sampled_from(["polygon", "polygon_m"]), min_size=1, max_size=5),
       circles=st.lists(st.sampled_from(["circle", "circle_m"]), min_size=1, max_size=5),
       data=st.data())
def test_every_field_the_fence_builder_names_is_told_as_the_request_names_it(
    polygons, circles, data
):
    # The zones' places in the request, interleaved with cost zones the fence skips.
    places = data.draw(st.permutations(range(len(polygons) + len(circles) + 3)))
    polygon_fields = tuple(f"zones[{i}].{s}" for i, s in zip(places, polygons, strict=False))
    circle_fields = tuple(
        f"zones[{i}].{s}" for i, s in zip(places[len(polygons):], circles, strict=False)
    )
    sources = FenceSources(polygon_fields, circle_fields)
    k = data.draw(st.integers(0, len(polygons) - 1))
    j = data.draw(st.integers(0, 1000))
    c = data.draw(st.integers(0, len(circles) - 1))
    assert sources.request_field(f"fence.polygons[{k}]") == polygon_fields[k]
    assert sources.request_field(f"fence.polygons[{k}].vertices[{j}]") == (
        f"{polygon_fields[k]}[{j}]"
    )
    assert sources.request_field(f"fence.circles[{c}]") == f"{circle_fields[c]}.center"
    assert sources.request_field(f"fence.circles[{c}].radius_m") == (
        f"{circle_fields[c]}.radius_m"
    )
    assert sources.request_field(f"fence.circles[{c}].group") == (
        circle_fields[c].rpartition(".")[0]
    )
    assert sources.request_field("fence.return_point") == "fence.return_point"
    assert sources.request_field("fence.flavour") == "mission.flavour"
    assert sources.request_field("fence") == "zones"


@pytest.mark.parametrize(
    ("field", "named"),
    [("rally.points[4]", "rally[4]"), ("rally.points", "rally"), ("rally", "rally"),
     ("rally.flavour", "mission.flavour")],
)
def test_the_rally_builders_fields_are_the_requests(field, named):
    assert rally_field(field) == named


def test_a_fence_of_more_items_than_mavlink_counts_is_a_422_naming_the_zones(
    client, assert_problem
):
    # 65 535 items is what a MISSION_COUNT holds; the request's vertex limit allows more. The
    # fence is built before planning, so the plan's time is not spent on it.
    ring = [[float(x), float(y)] for x, y in np.column_stack(
        [np.cos(np.linspace(0, 2 * np.pi, 70_000, endpoint=False)) * 3 - 20,
         np.sin(np.linspace(0, 2 * np.pi, 70_000, endpoint=False)) * 3 + 10]).tolist()]
    body = zoned_body(zones=[{"kind": "exclusion", "polygon_m": ring}])
    problem = assert_problem(client.post("/plan", json=body), 422, "zones")
    assert "65535" in problem["detail"], problem


def test_a_circle_the_wire_cannot_carry_is_a_422_naming_it(client, assert_problem):
    circle = {"center": [-20.0, 10.0], "radius_m": 1e-50}
    body = zoned_body(zones=[{"kind": "cost", "polygon_m": COST_M, "factor": {"time": 2}},
                             {"kind": "exclusion", "circle_m": circle}])
    assert_problem(client.post("/plan", json=body), 422, "zones[1].circle_m.radius_m")


def test_post_plan_answers_the_fence_and_rally_of_the_document(client):
    response = client.post("/plan", json=zoned_body())
    assert response.status_code == 201, response.text
    plan = response.json()
    stored = client.get(f"/plans/{plan['id']}").json()
    assert stored["fence"] == plan["fence"] == make_plan(request_of(zoned_body()))["fence"]
    assert stored["rally"] == plan["rally"]
    assert "fence" in plan["timings_ms"]
