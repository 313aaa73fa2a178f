"""Mission files as they are found in the wild: what params 5 and 6 mean, QGroundControl's nulls,
surveys, fences and older item formats, files named ``.txt``, gaps in the numbering, and the
warnings a reader gives when it changes or leaves out part of a file."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path
from typing import Any

import pytest

from mavlink.mission import Mission
from mavlink.mission.files import (
    MissionFileError,
    MissionFileWarning,
    dumps_plan,
    dumps_waypoints,
    geojson_document,
    loads_mission_file,
    loads_plan,
    loads_waypoints,
    read_mission_file,
)
from mavlink.mission.items import MissionItem
from mavlink.mission.wire import item_from_message
from mavlink.protocol.link import mavlink

# Items compare exactly (==) here: x and y are the wire's int32, params and z its float32, and
# every value below is a short decimal that a file gives back bit for bit.

DIGICAM_CONTROL = 203  # p5 "shooting command": an integer, in frame MISSION
NAV_SCRIPT_TIME = 42702  # ArduPilot reads params 5/6 (arguments 3 and 4) as int16_t(x)
SET_CAMERA_MODE = 530  # QGroundControl's first item of camera and survey plans
HOME = "0\t1\t0\t16\t0\t0\t0\t0\t-35.36326200\t149.16523700\t584.09\t1"


def wpl(*rows: str) -> str:
    return "QGC WPL 110\n" + "".join(row + "\n" for row in rows)


def collect(read: Any, text: str, **options: Any) -> tuple[Mission, list[str]]:
    """The mission ``read`` makes of ``text`` and the warnings it gave, as text."""
    seen: list[MissionFileWarning] = []
    mission = read(text, on_warning=seen.append, **options)
    return mission, [str(warning) for warning in seen]


def simple(command: int, frame: int, params: list, **extra: Any) -> dict[str, Any]:
    return {
        "autoContinue": True,
        "command": command,
        "doJumpId": 1,
        "frame": frame,
        "params": params,
        "type": "SimpleItem",
        **extra,
    }


def plan(*items: dict, firmware: int = 12, **sections: Any) -> str:
    document = {
        "fileType": "Plan",
        "groundStation": "QGroundControl",
        "mission": {
            "cruiseSpeed": 15,
            "firmwareType": firmware,
            "globalPlanAltitudeMode": 1,
            "hoverSpeed": 5,
            "items": list(items),
            "plannedHomePosition": [47.3977507, 8.5456074, 488],
            "vehicleType": 2,
            "version": 2,
        },
        "version": 1,
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "rallyPoints": {"points": [], "version": 2},
        **sections,
    }
    return json.dumps(document)


class TestParams5And6:
    def test_commands_without_a_position_keep_params_5_and_6_as_plain_integers_in_wpl(
        self,
    ) -> None:
        mission = loads_waypoints(
            wpl(
                HOME,
                f"1\t0\t2\t{DIGICAM_CONTROL}\t0\t0\t0\t0\t1\t0\t0\t1",
                f"2\t0\t3\t{NAV_SCRIPT_TIME}\t0\t0\t0\t0\t13\t17\t0\t1",
                f"3\t0\t2\t{DIGICAM_CONTROL}\t0\t0\t0\t0\t300\t0\t0\t1",
            )
        )
        assert [(item.x, item.y) for item in mission.items[1:]] == [(1, 0), (13, 17), (300, 0)]

    def test_commands_without_a_position_keep_params_5_and_6_as_plain_integers_in_plan(
        self,
    ) -> None:
        mission = loads_plan(
            plan(
                simple(DIGICAM_CONTROL, 2, [0, 0, 0, 0, 1, 0, 0]),
                simple(NAV_SCRIPT_TIME, 3, [0, 0, 0, 0, 13, 17, 0]),
                simple(DIGICAM_CONTROL, 2, [0, 0, 0, 0, 300, 0, 0]),
            )
        )
        assert [(item.x, item.y) for item in mission.items] == [(1, 0), (13, 17), (300, 0)]

    def test_plain_values_are_written_back_as_they_were_read(self) -> None:
        text = wpl(HOME, f"1\t0\t3\t{NAV_SCRIPT_TIME}\t0\t0\t0\t0\t13\t17\t0\t1")
        assert dumps_waypoints(loads_waypoints(text)).splitlines()[2] == (
            f"1\t0\t3\t{NAV_SCRIPT_TIME}\t0.0\t0.0\t0.0\t0.0\t13\t17\t0.0\t1"
        )
        document = json.loads(dumps_plan(loads_waypoints(text)))
        assert document["mission"]["items"][0]["params"] == [0, 0, 0, 0, 13, 17, 0]

    def test_positions_stay_degrees_times_1e7(self) -> None:
        mission = loads_waypoints(wpl(HOME, "1\t0\t3\t16\t0\t0\t0\t0\t47.5\t-8.25\t30\t1"))
        assert (mission.items[1].x, mission.items[1].y) == (475_000_000, -82_500_000)

    def test_local_frames_carry_metres_times_1e4(self) -> None:
        text = wpl(HOME, "1\t0\t1\t16\t0\t0\t0\t0\t12.5\t-3.25\t-10\t1")
        item = loads_waypoints(text).items[1]
        assert (item.x, item.y, item.z) == (125_000, -32_500, -10.0)
        assert "\t12.5000\t-3.2500\t" in dumps_waypoints(loads_waypoints(text))
        assert json.loads(dumps_plan(loads_waypoints(text)))["mission"]["items"][0]["params"][
            4:6
        ] == [12.5, -3.25]

    def test_a_fraction_where_the_wire_has_an_integer_is_dropped_with_a_warning(self) -> None:
        text = wpl(HOME, f"1\t0\t2\t{DIGICAM_CONTROL}\t0\t0\t0\t0\t1.7\t-2.5\t0\t1")
        mission, seen = collect(loads_waypoints, text)
        # Toward zero, as MAVProxy (int()), QGroundControl and MAVSDK's .plan import send it.
        assert (mission.items[1].x, mission.items[1].y) == (1, -2)
        assert seen == [
            "line 3: P5: 1.7 goes on the wire as the integer 1 (MISSION_ITEM_INT.x): command 203 "
            "has no position in params 5/6",
            "line 3: P6: -2.5 goes on the wire as the integer -2 (MISSION_ITEM_INT.y): command "
            "203 has no position in params 5/6",
        ]

    def test_a_legacy_mission_item_is_scaled_by_the_same_rule(self) -> None:
        def received(frame: int, command: int, x: float, y: float) -> tuple[int, int]:
            message = mavlink.MAVLink_mission_item_message(
                1, 1, 0, frame, command, 0, 1, 0, 0, 0, 0, x, y, 0, 0
            )
            item = item_from_message(message)
            return item.x, item.y

        assert received(2, DIGICAM_CONTROL, 1.0, 0.0) == (1, 0)
        assert received(3, NAV_SCRIPT_TIME, 13.0, 17.0) == (13, 17)
        assert received(1, 16, 12.5, -3.25) == (125_000, -32_500)
        assert received(3, 16, 47.5, -8.25) == (475_000_000, -82_500_000)

    def test_messages_name_params_5_to_7_where_they_are_no_position(self) -> None:
        text = wpl(HOME, f"1\t0\t3\t{DIGICAM_CONTROL}\t0\t0\t0\t0\t3e9\t0\t0\t1")
        with pytest.raises(MissionFileError) as caught:
            loads_waypoints(text)
        assert str(caught.value) == "line 3: P5: 3000000000 is outside [-2147483648, 2147483647]"


class TestNullParams:
    CAMERA_MODE = simple(SET_CAMERA_MODE, 2, [0, 2, None, None, None, None, None])

    def test_nulls_read_as_nan_and_unset_integers_as_zero(self) -> None:
        (item,) = loads_plan(plan(self.CAMERA_MODE)).items
        assert (item.command, item.param1, item.param2) == (SET_CAMERA_MODE, 0.0, 2.0)
        assert math.isnan(item.param3)
        assert math.isnan(item.param4)
        assert math.isnan(item.z)
        assert (item.x, item.y) == (0, 0)  # MISSION_ITEM_INT.x is an integer: MAVSDK sends 0

    def test_nan_is_written_back_as_null(self) -> None:
        document = json.loads(dumps_plan(loads_plan(plan(self.CAMERA_MODE))))
        assert document["mission"]["items"][0]["params"] == [0, 2, None, None, 0, 0, None]


class TestPositionChecks:
    def test_a_global_frame_item_without_a_position_may_hold_any_number(self) -> None:
        text = wpl(HOME, f"1\t0\t3\t{NAV_SCRIPT_TIME}\t0\t0\t0\t0\t150\t-400\t20000\t1")
        item = loads_waypoints(text).items[1]
        assert (item.x, item.y, item.z) == (150, -400, 20000.0)

    def test_only_positions_are_drawn_on_the_map(self) -> None:
        text = wpl(HOME, f"1\t0\t3\t{NAV_SCRIPT_TIME}\t0\t0\t0\t0\t13\t17\t0\t1")
        points = geojson_document(loads_waypoints(text))["features"]
        assert [point["properties"]["seq"] for point in points] == [0]  # home, not the script

    def test_positions_are_still_checked(self) -> None:
        with pytest.raises(MissionFileError) as caught:
            loads_waypoints(wpl(HOME, "1\t0\t3\t16\t0\t0\t0\t0\t150\t0\t20\t1"))
        assert str(caught.value) == "line 3: LAT: latitude 150.0 is outside [-90, 90]"


class TestPlanRoundTrips:
    def test_the_home_items_current_flag_comes_back(self) -> None:
        home = MissionItem(seq=0, frame=0, command=16, current=0, x=473977507, y=85456074, z=488)
        waypoint = MissionItem(seq=1, frame=3, command=16, current=1, x=473977000, y=85456000)
        mission = Mission.from_items([home, waypoint])
        assert loads_plan(dumps_plan(mission)) == mission

    def test_an_ardupilot_item_0_that_is_not_a_plain_waypoint_comes_back(self) -> None:
        takeoff = MissionItem(seq=0, frame=5, command=22, current=1, param1=15, x=1, y=2, z=10)
        mission = Mission.from_items([takeoff])
        assert loads_plan(dumps_plan(mission)) == mission

    def test_plain_files_carry_no_extra_keys(self) -> None:
        document = json.loads(dumps_plan(loads_waypoints(wpl(HOME))))
        assert set(document["mission"]) == {
            "cruiseSpeed",
            "firmwareType",
            "globalPlanAltitudeMode",
            "hoverSpeed",
            "items",
            "plannedHomePosition",
            "vehicleType",
            "version",
        }


class TestFormatByContent:
    def test_an_ardupilot_autotest_txt_is_read_as_wpl(self, tmp_path: Path) -> None:
        path = tmp_path / "mission.txt"
        path.write_text(wpl(HOME, "1\t0\t3\t22\t0\t0\t0\t0\t0\t0\t20\t1"))
        assert [item.command for item in read_mission_file(path).items] == [16, 22]

    def test_a_plan_is_known_by_its_json(self, tmp_path: Path) -> None:
        path = tmp_path / "survey.json"
        path.write_text(plan(simple(16, 3, [0, 0, 0, None, 47.4, 8.5, 30])))
        assert read_mission_file(path).flavour == "px4"

    @pytest.mark.parametrize(
        ("text", "reason"),
        [
            ("", "an empty file"),
            ("<kml/>\n", "'<kml/>'"),
            ("QGC WPL 100\n", "'QGC WPL 100'"),
            ('[{"fileType": "Plan"}]', '\'[{"fileType": "Plan"}]\''),
        ],
    )
    def test_anything_else_is_refused_saying_what_was_expected(
        self, text: str, reason: str
    ) -> None:
        with pytest.raises(MissionFileError) as caught:
            loads_mission_file(text, source="m.txt")
        assert str(caught.value) == (
            "m.txt: not a mission file: expected a QGC WPL 110 file (first line 'QGC WPL 110') "
            f'or a QGroundControl plan (a JSON object with "fileType": "Plan"); got {reason}'
        )


class TestNumbering:
    GAP = wpl(HOME, *(f"{i}\t0\t3\t16\t0\t0\t0\t0\t47.{i}\t8.5\t30\t1" for i in (1, 2, 4)))

    def test_gaps_in_index_are_renumbered_with_a_warning(self) -> None:
        mission, seen = collect(loads_waypoints, self.GAP)
        assert [item.seq for item in mission.items] == [0, 1, 2, 3]
        assert mission.items[3].x == 474_000_000
        assert seen == [
            "line 5: INDEX: 4 read as 3: the items are numbered in file order, as pymavlink "
            "and MAVSDK read them"
        ]

    def test_jumps_are_named_in_the_warning(self) -> None:
        text = self.GAP + "5\t0\t2\t177\t1\t-1\t0\t0\t0\t0\t0\t1\n"
        _, seen = collect(loads_waypoints, text)
        assert seen[0].endswith("; DO_JUMP targets (P1) are left as written")

    def test_without_a_listener_warnings_are_python_warnings(self) -> None:
        with pytest.warns(MissionFileWarning, match=r"^m.txt: line 5: INDEX: 4 read as 3"):
            loads_waypoints(self.GAP, source="m.txt")


SURVEY = {
    "type": "ComplexItem",
    "complexItemType": "survey",
    "version": 5,
    "polygon": [[47.39, 8.54], [47.40, 8.54], [47.40, 8.55]],
    "TransectStyleComplexItem": {
        "Items": [
            simple(16, 3, [0, 0, 0, None, 47.3977060, 8.5463397, 50]),
            simple(206, 2, [25, 0, 1, 0, 0, 0, 0]),
            simple(16, 3, [0, 0, 0, None, 47.3977060, 8.5462068, 50]),
        ],
        "version": 1,
    },
}


class TestQgcItemFormats:
    def test_a_survey_flies_the_items_qgc_stored_in_it(self) -> None:
        camera = simple(SET_CAMERA_MODE, 2, [0, 2, None, None, None, None, None])
        rtl = simple(20, 2, [0, 0, 0, 0, 0, 0, 0])
        mission = loads_plan(plan(camera, SURVEY, rtl))
        assert [(i.seq, i.command) for i in mission.items] == [
            (0, 530),
            (1, 16),
            (2, 206),
            (3, 16),
            (4, 20),
        ]
        assert (mission.items[3].x, mission.items[3].y, mission.items[3].z) == (
            473977060,
            85462068,
            50.0,
        )

    def test_a_structure_scan_is_refused_saying_why(self) -> None:
        scan = {"type": "ComplexItem", "complexItemType": "StructureScan", "version": 3}
        with pytest.raises(MissionFileError) as caught:
            loads_plan(plan(scan))
        assert str(caught.value) == (
            ".plan: mission.items[0]: a 'StructureScan' complex item holds no mission items "
            "(TransectStyleComplexItem.Items): QGroundControl makes them when it opens the plan"
        )

    def test_the_older_coordinate_format_reads(self) -> None:
        older = {
            "autoContinue": True,
            "command": 16,
            "coordinate": [47.3977, 8.5456, 30],
            "doJumpId": 1,
            "frame": 3,
            "params": [0, 2, 0, None],
            "type": "SimpleItem",
        }
        (item,) = loads_plan(plan(older)).items
        assert (item.param2, item.x, item.y, item.z) == (2.0, 473977000, 85456000, 30.0)
        assert math.isnan(item.param4)


class TestFenceAndRally:
    def test_a_plan_with_fences_and_rally_points_reads_its_mission_and_says_what_is_left(
        self,
    ) -> None:
        text = plan(
            simple(16, 3, [0, 0, 0, None, 47.4, 8.5, 30]),
            geoFence={
                "circles": [{"circle": {"center": [47.4, 8.5], "radius": 50}, "inclusion": True}],
                "polygons": [{"inclusion": False, "polygon": [[47.4, 8.5]] * 3, "version": 1}],
                "version": 2,
            },
            rallyPoints={"points": [[47.4, 8.5, 30], [47.5, 8.5, 30]], "version": 2},
        )
        mission, seen = collect(loads_plan, text)
        assert len(mission.items) == 1
        assert seen == [
            ".plan: geoFence: 1 circle and 1 polygon left out: curveplan reads the mission only",
            ".plan: rallyPoints: 2 points left out: curveplan reads the mission only",
        ]

    def test_empty_sections_say_nothing(self) -> None:
        _, seen = collect(loads_plan, plan(simple(16, 3, [0, 0, 0, None, 47.4, 8.5, 30])))
        assert seen == []


class TestWhatRealFilesContain:
    def test_crlf_bom_spaces_comments_and_no_final_newline(self) -> None:
        text = (
            "\ufeffQGC WPL 110\r\n"
            "# made by hand\r\n"
            "0 1 0 16 0 0 0 0 -35.363262 149.165237 584.09 1\r\n"
            "1  0  3  22  0  0  0  0  0  0  20  1"
        )
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # nothing here is worth a warning
            mission = loads_mission_file(text)
        assert [item.command for item in mission.items] == [16, 22]

    def test_a_plan_with_a_bom_reads(self) -> None:
        text = "\ufeff" + plan(simple(16, 3, [0, 0, 0, None, 47.4, 8.5, 30]))
        assert len(loads_plan(text).items) == len(loads_mission_file(text).items) == 1

    def test_an_unreadable_path_is_a_file_error(self, tmp_path: Path) -> None:
        with pytest.raises(MissionFileError) as caught:
            read_mission_file(tmp_path / "missing.txt")
        assert str(caught.value) == (
            f"{tmp_path / 'missing.txt'}: cannot read: No such file or directory"
        )


def test_an_ardupilot_home_line_may_be_in_any_global_frame() -> None:
    # As in ArduPlane's GyroFFT autotest mission; ArduPilot replaces item 0 with its own home.
    text = wpl("0\t0\t3\t16\t0\t0\t0\t0\t-27.274439\t151.29006\t343\t1")
    mission = loads_waypoints(text)
    assert (mission.items[0].frame, mission.items[0].current) == (3, 0)
    assert loads_plan(dumps_plan(mission)) == mission


def test_an_altitude_qgc_would_look_up_in_terrain_data_is_refused_saying_so() -> None:
    waypoint = simple(16, 0, [0, 0, 0, None, -35.39, 149.19, None], AltitudeMode=3, Altitude=80)
    with pytest.raises(MissionFileError) as caught:
        loads_plan(plan(waypoint))
    assert str(caught.value) == (
        ".plan: mission.items[0].params[6]: null: QGroundControl works this altitude out from "
        "terrain data when it uploads (AltitudeMode 3, calculated above terrain), and the plan "
        "holds none to fly"
    )


def test_a_home_is_needed_only_where_ardupilot_keeps_it() -> None:
    # An ardupilot item 0 is home: a command with a position, or the mission would have none.
    with pytest.raises(MissionFileError) as caught:
        loads_waypoints(wpl(f"0\t1\t0\t{NAV_SCRIPT_TIME}\t0\t0\t0\t0\t13\t17\t0\t1"))
    assert str(caught.value) == (
        "line 2: COMMAND: an ardupilot mission's item 0 is home, a command with a position "
        "(e.g. NAV_WAYPOINT, 16); got 42702"
    )
    home = loads_waypoints(wpl(HOME), flavour="px4").home
    assert (home.lat, home.lon) == (-35.363262, 149.165237)  # on the wire's 1e-7 degree grid
