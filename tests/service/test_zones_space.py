"""The request's zones on a lattice with layers (service.zones): ``floor_m`` / ``ceiling_m`` make
a zone act between two altitudes above home; such a zone is planned around in 3-D, left out of
the vehicle's fence (which has no altitudes) and listed as such; and every bad bound is an error
naming its field."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

import planner
from mavlink.mission import fence_zones
from planner.space.zones import ZonedSpace
from planner.tiebreak import CurveReport
from service.pipeline import build_grid, make_plan
from service.schemas import PlanRequest, paper_example
from service.validation_messages import validation_messages
from service.zone_specs import zones_from_geojson
from service.zones import (
    apply_request_zones,
    banded_check,
    clear_of,
    request_fence,
    solve_around,
    zone_bands,
    zones_document,
)

ORIGIN = {"lat": 47.397742, "lon": 8.545594, "alt_m": 488.0}
#: Across the corridor below at row 2 (north 20 m), in the plan's metres.
WALL_M = [[5, 18], [-5, 18], [-5, 22], [5, 22]]
#: Off the corridor: a zone the fence keeps.
ASIDE_M = [[-20, 0], [-30, 0], [-30, 10], [-20, 10]]
LIMIT = 10_000_000


def corridor(*zones: dict, **changes: object) -> dict:
    """Five voxels northward, three layers of 10 m from 20 m above home, every edge of the six
    face moves costing 1; start at node 1 (layer 0, row 0), goal node 5 (layer 0, row 4)."""
    grid = {"rows": 5, "cols": 1, "layers": 3, "cell_size_m": 10, "layer_height_m": 10,
            "base_alt_m": 20}
    return {"grid": grid, "moves": "6", "goal": 5, "origin": ORIGIN,
            "weights": {"random": {"objectives": ["distance"], "low": 1, "high": 1}},
            "zones": list(zones)} | changes


def wall(**bounds: float) -> dict:
    return {"kind": "exclusion", "polygon_m": WALL_M, **bounds}


def zoned(body: dict) -> tuple[PlanRequest, ZonedSpace]:
    request = PlanRequest.model_validate(body)
    result = apply_request_zones(request, build_grid(request), LIMIT)
    assert isinstance(result, ZonedSpace)
    return request, result


def layers_of(nodes: tuple[int, ...]) -> list[int]:
    return [(node - 1) // 5 for node in nodes]


def solved(body: dict) -> planner.Solution:
    request, space = zoned(body)
    return solve_around(space, request, objective="distance", method="auto", tie_cap=16,
                        max_permutation_paths=LIMIT)


def test_a_wall_with_a_ceiling_is_climbed_over() -> None:
    # Ceiling 35 m: layers at 20 and 30 m closed at the wall, the one at 40 m open.
    solution = solved(corridor(wall(ceiling_m=35)))
    assert solution.path.costs["distance"] == 8
    row_2 = [layer for node, layer in zip(solution.path.nodes, layers_of(solution.path.nodes),
                                          strict=True) if (node - 1) % 5 == 2]
    assert row_2 == [2]


def test_a_wall_with_a_floor_is_flown_under() -> None:
    solution = solved(corridor(wall(floor_m=25)))
    assert solution.path.nodes == (1, 2, 3, 4, 5)


def test_a_wall_without_bounds_closes_every_layer_and_is_named() -> None:
    with pytest.raises(planner.ZoneError) as caught:
        solved(corridor(wall()))
    assert caught.value.field == "zones[0]"


def test_the_start_inside_a_banded_zone_is_named() -> None:
    body = corridor({"kind": "exclusion", "circle_m": {"center": [0, 0], "radius_m": 3},
                     "ceiling_m": 25})
    with pytest.raises(planner.ZoneError) as caught:
        zoned(body)
    assert caught.value.field == "zones[0]"
    zoned(body | {"start": 6})  # the start one layer up, above the ceiling


def test_the_fence_leaves_banded_zones_out_and_the_document_lists_them() -> None:
    body = corridor(wall(ceiling_m=35), {"kind": "exclusion", "polygon_m": ASIDE_M},
                    {"kind": "cost", "polygon_m": ASIDE_M, "factor": {"distance": 2},
                     "floor_m": 0})
    request, space = zoned(body)
    fence = fence_zones(request_fence(request))
    assert len(fence.polygons) == 1
    assert len(fence.polygons[0].vertices) == len(ASIDE_M)
    assert [zone.name for zone in clear_of(space)] == ["zones[1]"]
    document = zones_document(space, None, request.margin_m)
    assert document["not_in_fence"] == ["zones[0]"]  # a cost zone is never in the fence
    assert document["banded_violations"] == []
    assert document["closed_nodes"] == 2


def test_a_flat_plan_lists_no_zone_out_of_its_fence() -> None:
    request = PlanRequest.model_validate(paper_example() | {
        "zones": [{"kind": "exclusion", "circle_m": {"center": [-20, 10], "radius_m": 3}}]})
    flat = apply_request_zones(request, build_grid(request), LIMIT)
    document = zones_document(flat, None, request.margin_m)
    assert (document["not_in_fence"], document["banded_violations"]) == ([], [])


def test_the_banded_check_reports_a_curve_through_a_band_and_not_one_above_it() -> None:
    _, space = zoned(corridor(wall(floor_m=25, ceiling_m=35)))

    def at(up_m: float) -> CurveReport:  # straight north along the corridor
        nodes = np.array([[0.0, 10.0 * row, up_m] for row in range(5)])
        return CurveReport(nodes, "bezier", cell_size_m=10.0, profile_samples=50)

    found = banded_check(space, at(10.0))  # 30 m above home
    assert [(v.zone, v.clearance_m) for v in found] == [("zones[0]", 0.0)]
    assert found[0].at_m == pytest.approx(18.0, abs=1.3)
    assert banded_check(space, at(20.0)) == ()  # 40 m: above the ceiling


def test_zones_in_many_bands_are_held_to_one_bound_in_all(make_client, assert_problem) -> None:
    # A 16-voxel limit lets the zones' work cover 10 x 16 voxels in all. Each band is folded
    # into the plane (5 voxels) of every layer it meets: a cost zone over the corridor from
    # floor_m up meets all 3 layers, 15 voxels a band: 10 bands cover 150, 11 more than 160.
    client = make_client(max_grid_nodes=16)
    dearer = {"kind": "cost", "factor": {"distance": 2},
              "polygon_m": [[5, -5], [-5, -5], [-5, 45], [5, 45]]}
    bands = [dearer | {"floor_m": floor} for floor in range(11)]
    assert client.post("/plan", json=corridor(*bands[:10])).status_code == 201
    problem = assert_problem(client.post("/plan", json=corridor(*bands)), 422, "zones")
    assert "11 altitude bands cover 165 voxels in all" in problem["detail"]
    assert "more than the limit of 160" in problem["detail"]


@pytest.mark.parametrize(("zone", "field"), [
    ({"kind": "inclusion", "polygon_m": WALL_M, "floor_m": 10}, "zones[0].floor_m"),
    ({"kind": "inclusion", "polygon_m": WALL_M, "ceiling_m": 10}, "zones[0].ceiling_m"),
    (wall(floor_m=30, ceiling_m=30), "zones[0].ceiling_m"),
    (wall(floor_m=40, ceiling_m=30), "zones[0].ceiling_m"),
    (wall(floor_m=-600), "zones[0].floor_m"),
    (wall(ceiling_m=20_000), "zones[0].ceiling_m"),
])
def test_bad_bounds_are_refused_naming_their_field(zone: dict, field: str) -> None:
    with pytest.raises(ValidationError) as caught:
        PlanRequest.model_validate(corridor(zone))
    assert [name for name, _ in validation_messages(caught.value)] == [field]


def test_bounds_without_layers_are_refused_naming_their_field() -> None:
    body = paper_example() | {"zones": [
        {"kind": "exclusion", "circle_m": {"center": [-20, 10], "radius_m": 3}},
        {"kind": "exclusion", "circle_m": {"center": [-20, 10], "radius_m": 3},
         "ceiling_m": 50}]}
    request = PlanRequest.model_validate(body)
    with pytest.raises(planner.ZoneError) as caught:
        zone_bands(request)
    assert caught.value.field == "zones[1].ceiling_m"
    assert "grid.layers" in caught.value.reason
    with pytest.raises(planner.ZoneError) as planned:
        make_plan(request)
    assert planned.value.field == "zones[1].ceiling_m"


def test_a_geojson_zone_carries_its_bounds() -> None:
    feature = {"type": "Feature",
               "properties": {"kind": "exclusion", "radius_m": 5, "floor_m": 30, "ceiling_m": 60},
               "geometry": {"type": "Point", "coordinates": [8.5456, 47.3978]}}
    zones = zones_from_geojson({"type": "FeatureCollection", "features": [feature]})
    assert (zones[0]["floor_m"], zones[0]["ceiling_m"]) == (30, 60)
