"""Fences and rally points as missions: the builders, the checks a fence mission passes, reading
zones back, and what a read-back is compared by."""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mavlink.errors import InvalidMission
from mavlink.gcs.transfer.upload import plan_differences
from mavlink.mission import Mission, MissionError
from mavlink.mission.checks import check_fence_items
from mavlink.mission.fence import (
    FenceCircle,
    FencePolygon,
    FenceZones,
    as_vehicles_keep,
    build_fence,
    build_rally,
    fence_zones,
    inside_inclusion_zones,
    rally_points,
)
from mavlink.mission.items import Command, Frame, MissionItem, MissionType

SQUARE = [(47.40, 8.54), (47.40, 8.55), (47.39, 8.55), (47.39, 8.54)]
HOME = (47.397742, 8.545594)


def fence_of_everything() -> Mission:
    return build_fence(
        [FencePolygon(SQUARE), FencePolygon(SQUARE[:3], inclusion=False)],
        [FenceCircle(47.3975, 8.545, 20.0, inclusion=False), FenceCircle(*HOME, 500.0, group=1)],
        return_point=(47.398, 8.546, 30.0),
    )


class TestBuildFence:
    def test_the_items_are_those_qgroundcontrol_sends_in_its_order(self) -> None:
        items = fence_of_everything().items
        assert [item.seq for item in items] == list(range(10))
        assert {item.mission_type for item in items} == {MissionType.FENCE}
        assert [item.command for item in items] == [5001] * 4 + [5002] * 3 + [5004, 5003, 5000]
        assert [item.param1 for item in items[:7]] == [4.0] * 4 + [3.0] * 3
        assert [item.param1 for item in items[7:9]] == [20.0, 500.0]
        assert [item.param2 for item in items] == [0.0] * 8 + [1.0, 0.0]
        assert {item.frame for item in items[:9]} == {Frame.GLOBAL}
        assert {item.z for item in items[:9]} == {0.0}
        return_point = items[9]
        assert (return_point.frame, return_point.z) == (Frame.GLOBAL_RELATIVE_ALT, 30.0)
        assert (return_point.x, return_point.y) == (473980000, 85460000)
        assert {(item.current, item.autocontinue) for item in items} == {(0, 1)}

    def test_positions_are_the_wires_integers_to_the_nearest(self) -> None:
        (item, *_) = build_fence(
            [FencePolygon([(47.12345678, -8.5), (47.0, 8.0), (46.0, 8.0)])]
        ).items
        assert (item.x, item.y) == (471234568, -85000000)

    @pytest.mark.parametrize(
        ("arguments", "field", "reason"),
        [
            (([FencePolygon(SQUARE[:2])],), "fence.polygons[0]", "at least 3 vertices, got 2"),
            (
                ([FencePolygon(SQUARE), FencePolygon(SQUARE), FencePolygon([])],),
                "fence.polygons[2]",
                "at least 3 vertices, got 0",
            ),
            (
                ([FencePolygon([(47.0, 8.0), (300.0, 8.0), (47.0, 9.0)])],),
                "fence.polygons[0].vertices[1]",
                "latitude 300.0 is outside [-90, 90]",
            ),
            (
                ([FencePolygon([(47.0, 8.0), (47.0, 181.0), (47.0, 9.0)])],),
                "fence.polygons[0].vertices[1]",
                "longitude 181.0 is outside [-180, 180]",
            ),
            (
                ([FencePolygon([(47.0, 8.0), (47.0,), (47.0, 9.0)])],),
                "fence.polygons[0].vertices[1]",
                "expected [lat, lon]",
            ),
            (
                ([FencePolygon(SQUARE, inclusion="yes")],),  # type: ignore[arg-type]
                "fence.polygons[0].inclusion",
                "expected true or false",
            ),
            (([FencePolygon(SQUARE, group=-1)],), "fence.polygons[0].group", "whole number"),
            (((), [FenceCircle(47.0, 8.0, 0.0)]), "fence.circles[0].radius_m", "must be > 0 m"),
            (((), [FenceCircle(47.0, 8.0, -5.0)]), "fence.circles[0].radius_m", "must be > 0 m"),
            (((), [FenceCircle(47.0, 8.0, 1e-50)]), "fence.circles[0].radius_m", "must be > 0 m"),
            (((), [FenceCircle(47.0, 8.0, 1e39)]), "fence.circles[0].radius_m", "float32 range"),
            (
                ((), [FenceCircle(47.0, 8.0, math.nan)]),
                "fence.circles[0].radius_m",
                "finite number",
            ),
            (((), [FenceCircle(95.0, 8.0, 5.0)]), "fence.circles[0]", "latitude 95.0"),
            ((SQUARE,), "fence.polygons[0]", "expected a FencePolygon, got tuple"),
            ((), "fence", "no zones and no return point"),
        ],
    )
    def test_bad_input_is_named_by_its_field(self, arguments, field, reason) -> None:
        with pytest.raises(MissionError) as caught:
            build_fence(*arguments)
        assert isinstance(caught.value, InvalidMission)
        assert caught.value.field == field
        assert reason in caught.value.reason

    @pytest.mark.parametrize(
        ("return_point", "reason"),
        [
            ((47.0, 8.0), "expected [lat, lon, alt_m]"),
            ((47.0, 8.0, 20000.0), "altitude 20000.0 m is outside"),
            ((-91.0, 8.0, 30.0), "latitude -91.0"),
        ],
    )
    def test_a_bad_return_point_is_named(self, return_point, reason) -> None:
        with pytest.raises(MissionError) as caught:
            build_fence(return_point=return_point)
        assert (caught.value.field, reason in caught.value.reason) == ("fence.return_point", True)

    def test_a_return_point_alone_is_a_fence(self) -> None:
        (item,) = build_fence(return_point=(47.0, 8.0, 25.0)).items
        assert item.command == Command.NAV_FENCE_RETURN_POINT

    def test_capacity_and_flavour_are_checked(self) -> None:
        with pytest.raises(MissionError, match=r"^fence: 4 items exceed the capacity of 3$"):
            build_fence([FencePolygon(SQUARE)], capacity=3)
        with pytest.raises(MissionError, match=r"^rally: 2 items exceed the capacity of 1$"):
            build_rally([(47.0, 8.0, 30.0)] * 2, capacity=1)
        with pytest.raises(MissionError) as caught:
            build_fence([FencePolygon(SQUARE)], flavour="inav")
        assert caught.value.field == "fence.flavour"

    def test_an_ardupilot_fence_has_no_home_item(self) -> None:
        fence = build_fence([FencePolygon(SQUARE)], flavour="ardupilot")
        assert (fence.home, len(fence.items)) == (None, 4)


class TestBuildRally:
    def test_rally_points_are_relative_positions(self) -> None:
        rally = build_rally([(47.3979, 8.5457, 40.0), (47.3981, 8.5459, 45.5)], flavour="px4")
        assert rally.mission_type == MissionType.RALLY
        assert [(i.seq, i.command, i.frame, i.z) for i in rally.items] == [
            (0, 5100, 3, 40.0),
            (1, 5100, 3, 45.5),
        ]

    @pytest.mark.parametrize(
        ("points", "field", "reason"),
        [
            ([], "rally.points", "at least one rally point"),
            ([(47.0, 8.0, 30.0), (47.0, 8.0)], "rally.points[1]", "expected [lat, lon, alt_m]"),
            ([(47.0, 200.0, 30.0)], "rally.points[0]", "longitude 200.0"),
            ([(47.0, 8.0, math.inf)], "rally.points[0]", "finite number"),
            ("47,8,30", "rally.points", "expected a list"),
        ],
    )
    def test_bad_points_are_named(self, points, field, reason) -> None:
        with pytest.raises(MissionError) as caught:
            build_rally(points)
        assert caught.value.field == field
        assert reason in caught.value.reason


class TestAFenceMissionIsAFence:
    """Mission checks its items as MAVLink (and ArduPilot's validate_fence) define a fence."""

    @pytest.mark.parametrize(
        ("change", "field", "reason"),
        [
            (lambda i: i[:3], "mission.items[0].param1", "only 3 items are left"),
            (
                lambda i: [i[0], dataclasses.replace(i[1], param1=3.0), *i[2:]],
                "mission.items[1].param1",
                "vertex count 3.0",
            ),
            (
                lambda i: [i[0], dataclasses.replace(i[1], command=5002), *i[2:]],
                "mission.items[1].command",
                "command 5002",
            ),
            (
                lambda i: [i[0], dataclasses.replace(i[1], param2=1.0), *i[2:]],
                "mission.items[1].param2",
                "group 1.0",
            ),
            (
                lambda i: [dataclasses.replace(x, param1=2.5) for x in i],
                "mission.items[0].param1",
                "whole number",
            ),
            (
                lambda i: [*i, dataclasses.replace(i[0], seq=4, command=16)],
                "mission.items[4].command",
                "expected a fence item",
            ),
            (
                lambda i: [dataclasses.replace(i[0], frame=2), *i[1:]],
                "mission.items[0].frame",
                "global frame",
            ),
        ],
    )
    def test_a_broken_polygon_is_refused(self, change, field, reason) -> None:
        items = list(build_fence([FencePolygon(SQUARE)]).items)
        with pytest.raises(MissionError) as caught:
            Mission.from_items(change(items))
        assert caught.value.field == field
        assert reason in caught.value.reason

    def test_two_return_points_are_refused(self) -> None:
        (point,) = build_fence(return_point=(47.0, 8.0, 30.0)).items
        with pytest.raises(MissionError) as caught:
            Mission.from_items([point, point.with_seq(1)])
        assert caught.value.field == "mission.items[1]"
        assert "at most one return point; item 0 is one" in caught.value.reason

    def test_a_circle_of_no_radius_is_refused(self) -> None:
        (circle,) = build_fence((), [FenceCircle(47.0, 8.0, 5.0)]).items
        with pytest.raises(MissionError, match=r"mission.items\[0\].param1: a circle's radius"):
            Mission.from_items([dataclasses.replace(circle, param1=0.0)])

    def test_rally_items_are_rally_points(self) -> None:
        (point,) = build_rally([(47.0, 8.0, 30.0)]).items
        with pytest.raises(MissionError, match=r"mission.items\[0\].command: expected 5100"):
            Mission.from_items([dataclasses.replace(point, command=16)])

    def test_the_check_names_the_field_it_is_given(self) -> None:
        items = build_fence([FencePolygon(SQUARE)]).items[:2]
        with pytest.raises(MissionError) as caught:
            check_fence_items(items, "fence")
        assert caught.value.field == "fence.items[0].param1"


class TestZonesBack:
    def test_fence_zones_gives_the_builders_input(self) -> None:
        zones = fence_zones(fence_of_everything())
        assert zones == FenceZones(
            (FencePolygon(tuple(SQUARE)), FencePolygon(tuple(SQUARE[:3]), inclusion=False)),
            (
                FenceCircle(47.3975, 8.545, 20.0, inclusion=False),
                FenceCircle(*HOME, 500.0, True, 1),
            ),
            (47.398, 8.546, 30.0),
        )

    def test_only_a_fence_has_zones_and_only_rally_points_have_points(self) -> None:
        rally = build_rally([(47.0, 8.0, 30.0)])
        with pytest.raises(MissionError) as caught:
            fence_zones(rally)
        assert (caught.value.field, caught.value.reason) == (
            "fence.mission_type",
            "expected a fence (1), got rally",
        )
        with pytest.raises(MissionError, match="expected a rally"):
            rally_points(fence_of_everything())


_LAT = st.floats(-89.0, 89.0)
_LON = st.floats(-179.0, 179.0)
_VERTEX = st.tuples(_LAT, _LON)
_POLYGONS = st.builds(
    FencePolygon,
    st.lists(_VERTEX, min_size=3, max_size=8),
    st.booleans(),
    st.integers(0, 3),
)
_CIRCLES = st.builds(FenceCircle, _LAT, _LON, st.floats(0.5, 1e6), st.booleans(), st.integers(0, 3))
_POINTS = st.tuples(_LAT, _LON, st.floats(-500.0, 10_000.0))


@st.composite
def fences(draw: st.DrawFn) -> Mission:
    polygons = draw(st.lists(_POLYGONS, max_size=4))
    circles = draw(st.lists(_CIRCLES, max_size=4))
    needs_point = not (polygons or circles)
    return_point = draw(_POINTS if needs_point else st.none() | _POINTS)
    flavour = draw(st.sampled_from(["ardupilot", "px4"]))
    return build_fence(polygons, circles, return_point=return_point, flavour=flavour)


@settings(max_examples=150, deadline=None)
@given(fence=fences())
def test_every_fence_built_is_its_zones_built_again(fence: Mission) -> None:
    zones = fence_zones(fence)
    again = build_fence(
        zones.polygons, zones.circles, return_point=zones.return_point, flavour=fence.flavour
    )
    assert again == fence
    assert Mission.from_items(fence.items, flavour=fence.flavour) == fence
    assert [item.seq for item in fence.items] == list(range(len(fence.items)))


@settings(max_examples=100, deadline=None)
@given(points=st.lists(_POINTS, min_size=1, max_size=20))
def test_every_rally_built_is_its_points_built_again(points) -> None:
    rally = build_rally(points)
    assert build_rally(rally_points(rally)) == rally
    for (lat, lon, _), item in zip(points, rally.items, strict=True):
        assert (item.x, item.y) == (round(lat * 1e7), round(lon * 1e7))


class TestInsideInclusionZones:
    def test_home_inside_every_inclusion_zone(self) -> None:
        fence = build_fence([FencePolygon(SQUARE)], [FenceCircle(*HOME, 50.0)])
        assert inside_inclusion_zones(fence, *HOME)

    def test_outside_one_polygon_or_circle(self) -> None:
        assert not inside_inclusion_zones(build_fence([FencePolygon(SQUARE)]), 47.41, 8.545)
        far_circle = build_fence((), [FenceCircle(47.3986, 8.545594, 50.0)])  # ~95 m north
        assert not inside_inclusion_zones(far_circle, *HOME)

    def test_exclusion_zones_do_not_count(self) -> None:
        fence = build_fence([FencePolygon(SQUARE, inclusion=False)])
        assert inside_inclusion_zones(fence, 47.0, 8.0)


class TestReadBackComparison:
    def test_what_ardupilot_and_px4_drop_of_a_fence_is_no_difference(self) -> None:
        sent = fence_of_everything().items
        # ArduPilot: frame 0, z 0, no group, autocontinue 0; PX4: GLOBAL_INT.
        ardupilot = [
            dataclasses.replace(i, frame=0, z=0.0, param2=0.0, autocontinue=0) for i in sent
        ]
        px4 = [
            dataclasses.replace(i, frame=5, autocontinue=0, current=int(i.seq == 0)) for i in sent
        ]
        assert plan_differences(sent, ardupilot) == []
        assert plan_differences(sent, px4) == []

    def test_a_moved_vertex_or_a_changed_radius_is_one(self) -> None:
        sent = fence_of_everything().items
        moved = [*sent[:2], dataclasses.replace(sent[2], x=sent[2].x + 1), *sent[3:]]
        assert plan_differences(sent, moved) == [(2, sent[2], moved[2])]
        radius = [*sent[:7], dataclasses.replace(sent[7], param1=21.0), *sent[8:]]
        assert [seq for seq, *_ in plan_differences(sent, radius)] == [7]

    def test_a_rally_point_keeps_its_altitude_and_whether_it_is_relative(self) -> None:
        sent = build_rally([(47.0, 8.0, 30.5)]).items
        assert as_vehicles_keep(dataclasses.replace(sent[0], frame=6)) == as_vehicles_keep(sent[0])
        assert plan_differences(sent, [dataclasses.replace(sent[0], frame=6, autocontinue=0)]) == []
        assert plan_differences(sent, [dataclasses.replace(sent[0], z=30.0)]) != []
        assert plan_differences(sent, [dataclasses.replace(sent[0], frame=0)]) != []

    def test_a_flight_plan_item_is_compared_as_it_is(self) -> None:
        item = MissionItem(seq=0, frame=3, command=16, z=10.0)
        assert as_vehicles_keep(item) is item
