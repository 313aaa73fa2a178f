"""The flown curve against the zones and the vehicle (planner.clearance): clearance against an
independent brute force (the curve evaluated densely, each point measured alone), the corner a
Bézier curve cuts into a zone and the fallback that flies clear of it, and turn radii."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import make_curve, rank_by_curvature
from planner.clearance import (
    Violation,
    check_samples,
    check_turns,
    chord_deviation,
    curve_clearance,
    fly_clear,
    report_clearance,
    turn_radius,
)
from planner.errors import ZoneError
from planner.tiebreak import CurveReport
from planner.zones import Zone, circle_zone, polygon_zone

#: An L: three cells north, then three west (1 m cells): the Bézier through these nodes cuts
#: the inner corner by half a metre, the piecewise curve by at most 0.2 m.
L_PATH = np.array([(0, 0), (0, 1), (0, 2), (0, 3), (-1, 3), (-2, 3), (-3, 3)], dtype=float)
#: A square inside the corner: 0.3 m from the grid path, in the Bézier curve's way.
INNER_CORNER = polygon_zone("zones[0]", "exclusion",
                            [(-1.2, 1.8), (-0.3, 1.8), (-0.3, 2.7), (-1.2, 2.7)])


def brute_clearance(curve, zone: Zone) -> float:
    """The smallest distance from 50,001 points of the curve to the zone, one at a time."""
    points = curve.evaluate(np.linspace(0.0, 1.0, 50_001))
    return float(shapely.distance(shapely.points(points), zone.shape).min())


@settings(max_examples=15, deadline=None)
@given(st.floats(-3.0, 1.0), st.floats(0.0, 4.0), st.floats(0.2, 1.5),
       st.sampled_from(["bezier", "piecewise"]))
def test_clearance_is_a_lower_bound_within_a_centimetre_of_the_brute_force(x, y, radius, kind
                                                                           ) -> None:
    zone = circle_zone("zones[0]", "exclusion", (x, y), radius)
    report = CurveReport(L_PATH, kind, cell_size_m=1.0)
    measured = report_clearance(report, [zone], cell_size_m=1.0).clearance_m
    truth = brute_clearance(report.curve, zone)
    assert measured <= truth + 1e-9
    assert measured >= truth - 0.01


def test_the_bezier_curve_cuts_the_corner_and_the_piecewise_curve_is_flown_instead() -> None:
    tie_break = rank_by_curvature([L_PATH], kind="bezier", cell_size_m=1.0)
    assert report_clearance(tie_break.reports[0], [INNER_CORNER], cell_size_m=1.0).violations
    flight = fly_clear(tie_break, [L_PATH], [INNER_CORNER], kind="bezier", cell_size_m=1.0,
                       profile_samples=101)
    assert flight.fallback == "piecewise"
    assert [(a.kind, a.violated) for a in flight.attempts] == [
        ("bezier", ("zones[0]",)), ("piecewise", ())]
    assert flight.clearance.clearance_m == pytest.approx(
        brute_clearance(flight.report.curve, INNER_CORNER), abs=0.01)


def test_another_tied_path_is_flown_when_neither_kind_clears_the_first() -> None:
    other = np.array([(0, 0), (-1, 0), (-2, 0), (-3, 0), (-3, 1), (-3, 2), (-3, 3)], dtype=float)
    on_the_l = circle_zone("zones[4]", "exclusion", (0.0, 1.5), 0.2)
    tie_break = rank_by_curvature([L_PATH, other], kind="piecewise", cell_size_m=1.0)
    flight = fly_clear(tie_break, [L_PATH, other], [on_the_l], kind="piecewise",
                       cell_size_m=1.0, profile_samples=101)
    assert np.array_equal(flight.report.nodes, other)
    assert flight.attempts[-1].violated == ()
    assert flight.fallback in (None, "bezier")


def test_nothing_clear_is_refused_naming_the_zone() -> None:
    on_the_path = circle_zone("zones[2]", "exclusion", (0.0, 1.5), 0.2)
    tie_break = rank_by_curvature([L_PATH], kind="bezier", cell_size_m=1.0)
    with pytest.raises(ZoneError, match="no curve through the planned paths") as raised:
        fly_clear(tie_break, [L_PATH], [on_the_path], kind="bezier", cell_size_m=1.0,
                  profile_samples=101)
    assert raised.value.field == "zones[2]"


def test_what_else_the_caller_measures_decides_too_and_names_its_field_if_none_clears() -> None:
    # Only the piecewise curve passes the caller's own check (as the terrain's in 3-D would).
    def bezier_dips(report: CurveReport) -> tuple[Violation, ...]:
        if report.curve.kind == "piecewise":
            return ()
        return (Violation("grid.terrain_m", "terrain", 3.0, 1.5),)

    tie_break = rank_by_curvature([L_PATH], kind="bezier", cell_size_m=1.0)
    flight = fly_clear(tie_break, [L_PATH], [], kind="bezier", cell_size_m=1.0,
                       profile_samples=101, also=bezier_dips)
    assert [(a.kind, a.violated) for a in flight.attempts] == [
        ("bezier", ("grid.terrain_m",)), ("piecewise", ())]
    with pytest.raises(ZoneError, match="no curve through the planned paths") as raised:
        fly_clear(tie_break, [L_PATH], [], kind="bezier", cell_size_m=1.0, profile_samples=101,
                  also=lambda report: (Violation("grid.terrain_m", "terrain", 3.0, 1.5),))
    assert raised.value.field == "grid.terrain_m"


def test_leaving_the_inclusion_zone_is_a_violation_and_inside_it_the_boundary_counts() -> None:
    inside = polygon_zone("zones[0]", "inclusion", [(0.5, -0.5), (0.5, 3.5), (-3.5, 3.5),
                                                    (-3.5, -0.5)])
    curve = make_curve(L_PATH, "piecewise", cell_size_m=1.0)
    samples = curve.sample(spacing_m=0.01)
    clear = curve_clearance(samples.position, samples.s, 0.0, [inside])
    assert clear.violations == ()
    assert clear.clearance_m == pytest.approx(0.5, abs=1e-9)
    tight = curve_clearance(samples.position, samples.s, 0.0, [inside], margin_m=0.6)
    assert [v.zone for v in tight.violations] == ["zones[0]"]
    small = polygon_zone("zones[1]", "inclusion", [(0.5, -0.5), (0.5, 2.0), (-3.5, 2.0),
                                                   (-3.5, -0.5)])
    left = curve_clearance(samples.position, samples.s, 0.0, [small])
    assert left.violations[0].clearance_m == 0.0  # the curve crosses the fence


def test_the_turn_radius_of_a_banked_turn() -> None:
    # v^2 / (g tan phi), independently: 30 m/s at 30 degrees of bank.
    assert turn_radius(30.0, 30.0) == pytest.approx(900.0 / (9.80665 * math.tan(math.pi / 6)))


def test_turns_tighter_than_the_vehicle_are_located_on_the_curve() -> None:
    report = CurveReport(L_PATH, "piecewise", cell_size_m=1.0)
    radius = report.summary.min_radius_m
    loose = check_turns(report, radius * 0.9, cell_size_m=1.0)
    assert loose.ok
    assert loose.tighter == ()
    tight = check_turns(report, radius * 1.5, cell_size_m=1.0)
    assert not tight.ok
    # The one corner, three metres along the path.
    ((start, stop, worst),) = tight.tighter
    assert start < 3.0 < stop
    # Sampled every eighth of a cell: no tighter than the exact figure, and near it.
    assert radius <= worst <= radius * 1.05


@pytest.mark.parametrize("kind", ["bezier", "piecewise"])
def test_the_chord_bound_holds_the_measured_deviation_from_the_samples(kind: str) -> None:
    report = CurveReport(L_PATH, kind, cell_size_m=1.0)
    samples = check_samples(report.curve, 1.0)
    measured = report.curve.max_deviation(samples.position)
    bound = chord_deviation(report, samples)
    assert measured <= bound <= measured * 1.5 + 1e-12
