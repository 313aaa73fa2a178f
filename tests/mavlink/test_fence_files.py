"""Fences and rally points in the mission files: ``.plan`` (written and read as QGroundControl's
GeoFenceController and RallyPointController do, a real PX4 plan read exactly), GeoJSON (written),
QGC WPL 110 (refused)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mavlink.mission import Mission, MissionError
from mavlink.mission.fence import (
    FenceCircle,
    FencePolygon,
    build_fence,
    build_rally,
    fence_zones,
)
from mavlink.mission.files import (
    MissionFileError,
    PlanFile,
    dumps_plan,
    dumps_waypoints,
    geojson_document,
    loads_plan,
    loads_plan_file,
    plan_document,
    read_plan_file,
    write_mission_file,
)
from mavlink.mission.items import Frame, MissionType

from .conftest import qgc_plan, square_mission
from .test_fence import fences

CORPUS = Path(__file__).parents[1] / "data" / "missions"
GEOFENCE_PLAN = CORPUS / "px4__test__mavsdk_tests__multicopter_mission_geofence_avoid.plan"

SQUARE = [(47.40, 8.54), (47.40, 8.55), (47.39, 8.55), (47.39, 8.54)]


def quiet(warning: object) -> None:
    """An ``on_warning`` for files whose warnings a test does not look at."""


def fence_and_rally(flavour: str = "ardupilot") -> tuple[Mission, Mission]:
    fence = build_fence(
        [FencePolygon(SQUARE), FencePolygon(SQUARE[:3], inclusion=False, group=0)],
        [FenceCircle(47.3975, 8.545, 20.5, inclusion=False), FenceCircle(47.3977, 8.5455, 300.0)],
        return_point=(47.398, 8.546, 30.0),
        flavour=flavour,
    )
    rally = build_rally([(47.3979, 8.5457, 40.0), (47.3981, 8.5459, 45.5)], flavour=flavour)
    return fence, rally


class TestPlanWriting:
    def test_the_sections_are_qgroundcontrols(self) -> None:
        fence, rally = fence_and_rally()
        document = plan_document(square_mission(), fence=fence, rally=rally)
        assert document["geoFence"] == {
            "breachReturn": [47.398, 8.546, 30],
            "circles": [
                {
                    "circle": {"center": [47.3975, 8.545], "radius": 20.5},
                    "inclusion": False,
                    "version": 1,
                },
                {
                    "circle": {"center": [47.3977, 8.5455], "radius": 300},
                    "inclusion": True,
                    "version": 1,
                },
            ],
            "polygons": [
                {"inclusion": True, "polygon": [list(v) for v in SQUARE], "version": 1},
                {"inclusion": False, "polygon": [list(v) for v in SQUARE[:3]], "version": 1},
            ],
            "version": 2,
        }
        assert document["rallyPoints"] == {
            "points": [[47.3979, 8.5457, 40], [47.3981, 8.5459, 45.5]],
            "version": 2,
        }

    def test_without_them_the_sections_are_empty_as_before(self) -> None:
        document = plan_document(square_mission())
        assert document["geoFence"] == {"circles": [], "polygons": [], "version": 2}
        assert document["rallyPoints"] == {"points": [], "version": 2}

    def test_an_inclusion_group_goes_in_a_key_of_its_own(self) -> None:
        fence = build_fence([FencePolygon(SQUARE, group=2)])
        (polygon,) = plan_document(square_mission(), fence=fence)["geoFence"]["polygons"]
        assert polygon["group"] == 2

    @pytest.mark.parametrize(
        ("keywords", "field"),
        [
            ({"fence": build_rally([(47.0, 8.0, 30.0)])}, "fence.mission_type"),
            ({"rally": build_fence([FencePolygon(SQUARE)])}, "rally.mission_type"),
            ({"fence": build_fence([FencePolygon(SQUARE)], flavour="px4")}, "fence.flavour"),
        ],
    )
    def test_a_fence_or_rally_of_the_wrong_kind_is_refused(self, keywords, field) -> None:
        with pytest.raises(MissionError) as caught:
            dumps_plan(square_mission(), **keywords)
        assert caught.value.field == field

    def test_a_fence_is_no_flight_plan(self) -> None:
        fence, _ = fence_and_rally()
        with pytest.raises(MissionError, match=r"go beside one, in a \.plan"):
            dumps_plan(fence)


class TestPlanReading:
    @pytest.mark.parametrize("flavour", ["ardupilot", "px4"])
    def test_all_three_come_back_equal(self, flavour) -> None:
        mission = square_mission(flavour=flavour)
        fence, rally = fence_and_rally(flavour)
        text = dumps_plan(mission, fence=fence, rally=rally)
        assert loads_plan_file(text, on_warning=quiet) == PlanFile(mission, fence, rally)

    def test_a_plan_without_them_reads_none(self) -> None:
        mission = square_mission()
        assert loads_plan_file(dumps_plan(mission)) == PlanFile(mission, None, None)

    def test_loads_plan_still_reads_the_mission_and_says_what_it_left_out(self) -> None:
        fence, rally = fence_and_rally()
        seen: list = []
        text = dumps_plan(square_mission(), fence=fence, rally=rally)
        assert loads_plan(text, on_warning=seen.append) == square_mission()
        assert [str(warning) for warning in seen] == [
            ".plan: geoFence: 2 circles, 2 polygons and a breach return point left out: "
            "curveplan reads the mission only",
            ".plan: rallyPoints: 2 points left out: curveplan reads the mission only",
        ]

    def test_the_real_px4_geofence_plan_reads_exactly(self) -> None:
        plan = read_plan_file(GEOFENCE_PLAN, on_warning=quiet)
        assert plan.rally is None
        assert plan.mission.flavour == plan.fence.flavour == "px4"
        assert [item.command for item in plan.mission.items] == [22, 16, 16, 16, 20]
        document = json.loads(GEOFENCE_PLAN.read_text())["geoFence"]
        zones = fence_zones(plan.fence)
        # Every number as the file writes it, to the wire's 1e-7 degree and float32 radius.
        for polygon, written in zip(zones.polygons, document["polygons"], strict=True):
            assert polygon.inclusion == written["inclusion"]
            assert [(round(a * 1e7), round(b * 1e7)) for a, b in polygon.vertices] == [
                (round(a * 1e7), round(b * 1e7)) for a, b in written["polygon"]
            ]
        (circle,) = zones.circles
        assert circle.inclusion is False
        assert (round(circle.lat * 1e7), round(circle.lon * 1e7)) == (473953064, 85428678)
        assert circle.radius_m == pytest.approx(111.05361447891983, rel=1e-7)
        items = plan.fence.items
        assert [(i.command, i.param1) for i in items] == [(5002, 4.0)] * 4 + [(5001, 4.0)] * 4 + [
            (5004, pytest.approx(111.0536))
        ]
        assert {i.frame for i in items} == {Frame.GLOBAL}
        # And it is written back as it was read.
        again = loads_plan_file(dumps_plan(plan.mission, fence=plan.fence), on_warning=quiet)
        assert again == plan

    @pytest.mark.parametrize(
        ("section", "path", "reason"),
        [
            (
                {"polygons": [{"inclusion": True, "polygon": [[47, 8], [47, 9]], "version": 1}]},
                "geoFence.polygons[0].polygon",
                "at least 3 vertices, got 2",
            ),
            (
                {
                    "polygons": [
                        {"inclusion": True, "polygon": [[47, 8], [99, 9], [46, 8]], "version": 1}
                    ]
                },
                "geoFence.polygons[0].polygon[1]",
                "latitude 99.0 is outside",
            ),
            (
                {
                    "polygons": [
                        {"inclusion": True, "polygon": [[47, 8], [47], [46, 8]], "version": 1}
                    ]
                },
                "geoFence.polygons[0].polygon[1]",
                "expected [lat, lon], got [47]",
            ),
            (
                {"polygons": [{"polygon": [[47, 8], [47, 9], [46, 8]], "version": 1}]},
                "geoFence.polygons[0].inclusion",
                "missing",
            ),
            (
                {
                    "polygons": [
                        {"inclusion": True, "polygon": [[47, 8], [47, 9], [46, 8]], "version": 3}
                    ]
                },
                "geoFence.polygons[0].version",
                "expected 1, got 3",
            ),
            (
                {
                    "circles": [
                        {
                            "circle": {"center": [47, 8], "radius": 0},
                            "inclusion": True,
                            "version": 1,
                        }
                    ]
                },
                "geoFence.circles[0].circle.radius",
                "must be > 0 m",
            ),
            (
                {
                    "circles": [
                        {
                            "circle": {"center": [47, 181], "radius": 5},
                            "inclusion": True,
                            "version": 1,
                        }
                    ]
                },
                "geoFence.circles[0].circle.center",
                "longitude 181.0",
            ),
            ({"breachReturn": [47, 8]}, "geoFence.breachReturn", "expected [lat, lon, alt]"),
            ({"breachReturn": [47, 8, "30"]}, "geoFence.breachReturn[2]", "expected a number"),
        ],
    )
    def test_a_bad_fence_is_named_by_its_json_path(self, section, path, reason) -> None:
        document = qgc_plan([], [47.3977, 8.5456, 488])
        document["geoFence"] = {"circles": [], "polygons": [], "version": 2, **section}
        with pytest.raises(MissionFileError) as caught:
            loads_plan_file(json.dumps(document))
        assert caught.value.field == path
        assert reason in caught.value.reason

    def test_a_bad_rally_point_is_named_by_its_json_path(self) -> None:
        document = qgc_plan([], [47.3977, 8.5456, 488])
        document["rallyPoints"] = {"points": [[47, 8, 30], [47, 8, 1e6]], "version": 2}
        with pytest.raises(MissionFileError) as caught:
            loads_plan_file(json.dumps(document))
        assert caught.value.field == "rallyPoints.points[1]"
        assert "altitude 1000000.0 m is outside" in caught.value.reason

    def test_qgroundcontrols_older_fence_is_left_out_with_a_warning(self) -> None:
        document = qgc_plan([], [47.3977, 8.5456, 488])
        document["geoFence"] = {"polygon": [[47, 8], [47, 9], [46, 8]], "version": 1}
        seen: list = []
        assert loads_plan_file(json.dumps(document), on_warning=seen.append).fence is None
        assert [warning.field for warning in seen] == ["geoFence.version"]
        # The corpus's empty version-1 sections say nothing.
        document["geoFence"] = {"polygon": [], "version": 1}
        document["rallyPoints"] = {"points": [], "version": 1}
        seen.clear()
        assert loads_plan_file(json.dumps(document), on_warning=seen.append).rally is None
        assert seen == []


@settings(max_examples=60, deadline=None)
@given(
    fence=fences(),
    points=st.lists(
        st.tuples(st.floats(-89, 89), st.floats(-179, 179), st.floats(-500, 10_000)), max_size=6
    ),
)
def test_every_fence_and_rally_comes_back_equal_from_a_plan(fence: Mission, points) -> None:
    mission = square_mission(flavour=fence.flavour)
    rally = build_rally(points, flavour=fence.flavour) if points else None
    text = dumps_plan(mission, fence=fence, rally=rally)
    assert loads_plan_file(text, on_warning=quiet) == PlanFile(mission, fence, rally)


class TestGeoJson:
    def test_zones_and_points_are_features(self) -> None:
        fence, rally = fence_and_rally()
        features = geojson_document(square_mission(), fence=fence, rally=rally)["features"]
        extra = [f for f in features if "kind" in f["properties"]]
        kinds = [(f["geometry"]["type"], f["properties"]["kind"]) for f in extra]
        assert kinds == [
            ("Polygon", "inclusion"),
            ("Polygon", "exclusion"),
            ("Point", "exclusion"),
            ("Point", "inclusion"),
            ("Point", "return_point"),
            ("Point", "rally_point"),
            ("Point", "rally_point"),
        ]
        square = extra[0]["geometry"]["coordinates"]
        assert square == [[[lon, lat] for lat, lon in [*SQUARE, SQUARE[0]]]]  # a closed ring
        assert extra[2]["properties"] == {
            "kind": "exclusion",
            "zone": 0,
            "radius_m": 20.5,
            "group": 0,
        }
        assert extra[2]["geometry"]["coordinates"] == [8.545, 47.3975]
        assert extra[4]["properties"] == {"kind": "return_point", "altitude_rel_m": 30.0}
        assert extra[6]["properties"] == {"kind": "rally_point", "zone": 1, "altitude_rel_m": 45.5}
        json.dumps(features, allow_nan=False)

    def test_without_them_nothing_changes(self) -> None:
        features = geojson_document(square_mission())["features"]
        assert all("kind" not in f["properties"] for f in features)


class TestWpl:
    def test_a_fence_in_a_wpl_file_is_refused(self, tmp_path) -> None:
        fence, rally = fence_and_rally()
        with pytest.raises(MissionError, match="a fence or rally points go beside one"):
            dumps_waypoints(fence)
        for keywords in ({"fence": fence}, {"rally": rally}):
            with pytest.raises(MissionFileError, match=r"no fence or rally points: write a \.plan"):
                write_mission_file(tmp_path / "m.waypoints", square_mission(), **keywords)
        assert list(tmp_path.iterdir()) == []

    def test_write_mission_file_puts_them_in_a_plan(self, tmp_path) -> None:
        fence, rally = fence_and_rally()
        path = tmp_path / "m.plan"
        write_mission_file(path, square_mission(), fence=fence, rally=rally)
        assert read_plan_file(path, on_warning=quiet) == PlanFile(square_mission(), fence, rally)


def test_an_empty_fence_section_is_no_fence() -> None:
    """A plan's empty sections are "no fence", not a fence of no items (which has no type)."""
    plan = loads_plan_file(dumps_plan(square_mission()))
    assert (plan.fence, plan.rally) == (None, None)
    assert Mission.from_items([]).mission_type == MissionType.MISSION
