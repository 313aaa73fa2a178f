"""Climb and descent angles of the flown curve, and the vehicle's limits checked on them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.bezier import BezierCurve
from planner.climb import check_climb
from planner.curvature import summarize_curvature
from planner.curve import CurveError, make_curve
from planner.tiebreak import CurveReport

#: Angles read from the polished extremes of the climb angle's pieces: exact to rounding.
ANGLE_ATOL_DEG = 1e-9


@pytest.mark.parametrize(("rise", "run"), [(3.0, 4.0), (1.0, 10.0), (10.0, 0.5)])
def test_a_straight_climbing_line_climbs_at_atan_rise_over_run(rise: float, run: float) -> None:
    line = BezierCurve([[0.0, 0.0, 0.0], [0.6 * run, 0.8 * run, rise]])
    space = summarize_curvature(line).space
    assert space.max_climb_deg == pytest.approx(math.degrees(math.atan(rise / run)),
                                                abs=ANGLE_ATOL_DEG)
    assert space.max_descent_deg == 0.0  # exact: it never descends
    assert space.max_descent_at_m is None
    assert 0.0 <= space.max_climb_at_m <= line.length
    down = BezierCurve(line.control_points[::-1])
    space = summarize_curvature(down).space
    assert space.max_descent_deg == pytest.approx(math.degrees(math.atan(rise / run)),
                                                  abs=ANGLE_ATOL_DEG)
    assert space.max_climb_deg == 0.0


def test_vertical_legs_climb_at_ninety_degrees_exactly_at_most() -> None:
    nodes = np.array([[0.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 2.0, 2.0], [0.0, 4.0, 2.0]])
    space = summarize_curvature(make_curve(nodes, "piecewise", cell_size_m=1.0)).space
    assert space.max_climb_deg == pytest.approx(90.0, abs=ANGLE_ATOL_DEG)
    assert space.max_climb_deg <= 90.0


def test_the_worst_point_is_where_the_curve_is_steepest() -> None:
    # Level, then a 45-degree climb of 4 m, then a 30-degree descent of 2 m, then level.
    nodes = np.array([
        [0.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 8.0, 4.0], [0.0, 8.0 + 2 * math.sqrt(3), 2.0],
        [0.0, 14.0 + 2 * math.sqrt(3), 2.0],
    ])
    report = CurveReport(nodes, "piecewise", cell_size_m=1.0)
    check = check_climb(report, 40.0, 45.0)
    assert check.climb_deg == pytest.approx(45.0, abs=ANGLE_ATOL_DEG)
    assert check.descent_deg == pytest.approx(30.0, abs=ANGLE_ATOL_DEG)
    assert (check.ok, check.exceeded) == (False, ("climb",))
    # Along the climbing leg (4 * sqrt(2) m, from some 4 m in) and the descending one.
    assert 4.0 - 0.6 < check.climb_at_m < 4.0 + 4 * math.sqrt(2) + 0.6
    assert check.climb_at_m < check.descent_at_m < report.length_m - 6.0 + 0.6
    document = check.as_dict()
    assert document == {
        "max_climb_deg": 40.0, "max_descent_deg": 45.0,
        "curve_max_climb_deg": check.climb_deg, "curve_max_descent_deg": check.descent_deg,
        "climb_at_m": check.climb_at_m, "descent_at_m": check.descent_at_m,
        "ok": False, "exceeded": ["climb"],
    }


def test_limits_each_side_and_no_limit() -> None:
    line = BezierCurve([[0.0, 0.0, 10.0], [0.0, 10.0, 0.0]])  # a 45-degree descent
    assert check_climb(line, 10.0, 50.0).ok
    assert check_climb(line, 10.0, 40.0).exceeded == ("descent",)
    assert check_climb(line, None, None).ok
    assert check_climb(line, 90.0, 90.0).ok


def test_a_2d_curve_is_level() -> None:
    check = check_climb(make_curve([[0.0, 0.0], [0.0, 5.0], [-5.0, 5.0]], cell_size_m=1.0),
                        5.0, 5.0)
    assert (check.climb_deg, check.descent_deg, check.climb_at_m, check.ok) == (
        0.0, 0.0, None, True,
    )


@pytest.mark.parametrize("field", ["vehicle.max_climb_deg", "vehicle.max_descent_deg"])
@pytest.mark.parametrize(
    ("value", "message"),
    [(0.0, "must be a positive finite number"), (-5.0, "must be a positive finite number"),
     (math.nan, "must be a positive finite number"), (math.inf, "must be a positive finite"),
     (90.5, "must be at most 90 degrees, got 90.5"), (True, "expected a number"),
     ("30", "expected a number")],
)
def test_bad_limits_name_the_field(field: str, value: object, message: str) -> None:
    line = BezierCurve([[0.0, 0.0, 0.0], [0.0, 1.0, 1.0]])
    limits = {"vehicle.max_climb_deg": 30.0, "vehicle.max_descent_deg": 30.0, field: value}
    with pytest.raises(CurveError, match=rf"^{field}: {message}"):
        check_climb(line, limits["vehicle.max_climb_deg"], limits["vehicle.max_descent_deg"])
