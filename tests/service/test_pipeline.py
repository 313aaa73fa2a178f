"""The pipeline's own choices: heights that make a 3-D plan, and the shape they must have."""

from __future__ import annotations

import pytest

import planner
from service.pipeline import make_plan
from service.schemas import PlanRequest, paper_example

NAV_WAYPOINT = 16
#: Heights here are a few metres, computed through the Bézier and arc-length numerics: their
#: rounding is ~1e-15 m, and a wrong height is off by centimetres at least.
HEIGHT_TOLERANCE_M = 1e-9
#: A mission item's z is the float32 the wire carries: float32s are 4e-6 m apart at 30-40 m.
FLOAT32_Z_TOLERANCE_M = 1e-4


def hill(rows: int, cols: int) -> list[list[float]]:
    """A ridge rising northward: node (r, c) stands 3 r metres above node 1."""
    return [[3.0 * r for _ in range(cols)] for r in range(rows)]


def test_heights_put_up_m_on_every_waypoint_and_raise_the_mission():
    body = paper_example()
    body["grid"]["up_m"] = hill(4, 4)
    document = make_plan(PlanRequest.model_validate(body))
    waypoints = document["waypoints"]
    # The curve runs from node 1 (0 m) to node 16 (9 m): its ends are control points.
    assert waypoints[0]["up_m"] == pytest.approx(0.0, abs=HEIGHT_TOLERANCE_M)
    assert waypoints[-1]["up_m"] == pytest.approx(9.0, abs=HEIGHT_TOLERANCE_M)
    # Along a northward ridge the height is 3 m per cell of northing, as the curve is the
    # Bézier of points whose height is a linear function of their northing.
    for waypoint in waypoints:
        assert waypoint["up_m"] == pytest.approx(
            0.3 * waypoint["north_m"], abs=HEIGHT_TOLERANCE_M
        )
    flown = [i for i in document["mission"]["items"] if i["command"] == NAV_WAYPOINT][1:]
    altitude = body["mission"]["altitude_m"]
    assert [i["z"] for i in flown] == pytest.approx(
        [altitude + w["up_m"] for w in waypoints], abs=FLOAT32_Z_TOLERANCE_M
    )


def test_without_heights_the_plan_stays_flat():
    document = make_plan(PlanRequest.model_validate(paper_example()))
    assert all("up_m" not in w for w in document["waypoints"])


@pytest.mark.parametrize("up", [hill(3, 4), [*hill(4, 4)[:3], [0.0, 1.0]]])
def test_heights_of_the_wrong_shape_name_the_field(up):
    body = paper_example()
    body["grid"]["up_m"] = up
    with pytest.raises(planner.GridError, match=r"^grid\.up_m: expected 4 rows of 4 heights"):
        make_plan(PlanRequest.model_validate(body))
