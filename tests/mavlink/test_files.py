"""Mission files: exact round trips, known text, files other tools read and write (pymavlink's
MAVWPLoader, the shape of QGroundControl's own .plan files), atomic writes, and malformed files
refused with their line or JSON path."""

from __future__ import annotations

import os

os.environ["MAVLINK20"] = "1"  # before pymavlink.mavutil is imported (by mavwp)

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink import mavwp
from pymavlink.dialects.v20 import common as mavlink2

from mavlink.errors import InvalidMission
from mavlink.mission import Mission, MissionError, build_mission, files
from mavlink.mission.files import (
    MissionFileError,
    dumps_geojson,
    dumps_plan,
    dumps_waypoints,
    geojson_document,
    loads_plan,
    loads_waypoints,
    plan_document,
    read_mission_file,
    read_plan,
    read_waypoints,
    write_geojson,
    write_mission_file,
    write_plan,
    write_waypoints,
)
from mavlink.mission.geo import Origin, enu_to_geodetic
from mavlink.mission.items import Command, Frame, MissionItem
from mavlink.mission.wire import has_global_position

from .conftest import (
    SQUARE,
    ZURICH,
    item_fields,
    item_from,
    qgc_plan,
    sendable_items,
    square_mission,
)

MAVWP_DECIMALS = 6  # MAVWPLoader.save() writes "%f"
#: GeoJSON coordinates are written rounded to 8 decimals (1.1 mm of latitude): a written value is
#: within half of this of the exact one, and two correctly rounded ones differ by 0 or by this.
GEOJSON_QUANTUM_DEG = 1e-8

# Missions and items compare exactly (==) in this file: an item holds lat/lon as the wire's int32
# and params and z as float32, and a mission file must give them back bit for bit (the formats are
# lossless); a number parsed from text this test wrote is the same double as its literal.


missions = st.builds(
    build_mission,
    waypoints_enu=st.integers(1, 30).flatmap(
        lambda n: st.lists(
            st.tuples(st.floats(-20_000, 20_000), st.floats(-20_000, 20_000), st.floats(-100, 100)),
            min_size=n,
            max_size=n,
        )
    ),
    origin=st.builds(
        Origin, lat=st.floats(-89, 89), lon=st.floats(-180, 180), alt_m=st.floats(-400, 5_000)
    ),
    altitude_m=st.floats(1, 500),
    rotation_deg=st.floats(-360, 360),
    takeoff=st.booleans(),
    speed_mps=st.none() | st.floats(0.1, 40),
    end=st.sampled_from(["rtl", "land", "none"]),
    acceptance_radius_m=st.floats(0.05, 50),
    pass_through=st.booleans(),
    flavour=st.sampled_from(["ardupilot", "px4"]),
)
raw_items = st.lists(sendable_items(st.just(0), [2, 3]), max_size=20)

# Commands whose params 5/6 are a position (by pymavlink's dialect), and some that have none.
POSITION_COMMANDS = [16, 17, 21, 22, 82, 201, 5001, 5100]  # waypoint .. ROI, fence, rally
PLAIN_COMMANDS = [20, 93, 177, 178, 203, 206, 530, 2000, 42702]  # RTL .. camera, script time
FLOAT32S = st.floats(width=32, allow_infinity=False)  # NaN included: "not set"
INT32S = st.integers(-(2**31), 2**31 - 1)


@st.composite
def varied_items(
    draw: st.DrawFn, seq: int, frames: tuple[int, ...] = (0, 1, 2, 3, 5, 6, 10)
) -> MissionItem:
    """Any sendable item, its x/y/z drawn for what they are: a position in range where they are
    one (a global frame and a command with a position), any int32 and float32 elsewhere."""
    frame = draw(st.sampled_from(frames))
    command = draw(st.sampled_from(POSITION_COMMANDS + PLAIN_COMMANDS) | st.integers(0, 65_535))
    if has_global_position(frame, command):
        x = draw(st.integers(-900_000_000, 900_000_000))
        y = draw(st.integers(-1_800_000_000, 1_800_000_000))
        z = draw(st.floats(-500, 10_000, width=32))
    else:
        x, y, z = draw(INT32S), draw(INT32S), draw(FLOAT32S)
    return MissionItem(
        seq=seq,
        frame=frame,
        command=command,
        current=draw(st.integers(0, 1)),
        autocontinue=draw(st.integers(0, 1)),
        param1=draw(FLOAT32S),
        param2=draw(FLOAT32S),
        param3=draw(FLOAT32S),
        param4=draw(FLOAT32S),
        x=x,
        y=y,
        z=z,
    )


@st.composite
def varied_missions(draw: st.DrawFn) -> Mission:
    """Missions of :func:`varied_items` for both flavours; an ArduPilot seq 0 is any command
    with a position in frame GLOBAL or GLOBAL_INT, as a Mission allows."""
    count = draw(st.integers(0, 12))
    if draw(st.booleans()):
        home = draw(
            varied_items(0, frames=(0, 5)).filter(lambda i: has_global_position(i.frame, i.command))
        )
        rest = [draw(varied_items(seq)) for seq in range(1, count + 1)]
        return Mission.from_items([home, *rest], flavour="ardupilot")
    origin = draw(
        st.builds(
            Origin, lat=st.floats(-90, 90), lon=st.floats(-180, 180), alt_m=st.floats(-500, 10_000)
        )
    )
    items = [draw(varied_items(seq)) for seq in range(count)]
    return Mission.from_items(items, flavour="px4", home=origin)


def px4_mission_of(items: list[MissionItem]) -> Mission:
    numbered = [item.with_seq(seq) for seq, item in enumerate(items)]
    return Mission.from_items(numbered, flavour="px4", home=Origin(-35.36, 149.16, 584.5))


class TestRoundTrips:
    @settings(derandomize=True, deadline=None, max_examples=60)
    @given(mission=missions)
    def test_built_missions_come_back_equal_from_both_formats(self, mission: Mission) -> None:
        assert loads_waypoints(dumps_waypoints(mission), flavour=mission.flavour) == mission
        assert loads_plan(dumps_plan(mission)) == mission

    @settings(derandomize=True, deadline=None, max_examples=80)
    @given(items=raw_items)
    def test_any_items_come_back_equal_from_wpl(self, items: list[MissionItem]) -> None:
        mission = px4_mission_of(items)
        assert loads_waypoints(dumps_waypoints(mission), flavour="px4") == mission

    @settings(derandomize=True, deadline=None, max_examples=80)
    @given(items=raw_items)
    def test_any_items_come_back_equal_from_plan(self, items: list[MissionItem]) -> None:
        mission = px4_mission_of(items)
        assert loads_plan(dumps_plan(mission)) == mission

    @settings(derandomize=True, deadline=None, max_examples=150)
    @given(mission=varied_missions())
    def test_every_kind_of_mission_comes_back_equal_from_both_formats(
        self, mission: Mission
    ) -> None:
        # Commands with and without a position, global, local and MISSION frames, NaN params,
        # any current flags, and ArduPilot homes that are not the plain NAV_WAYPOINT.
        assert loads_waypoints(dumps_waypoints(mission), flavour=mission.flavour) == mission
        assert loads_plan(dumps_plan(mission)) == mission

    def test_paths_round_trip(self, tmp_path: Path) -> None:
        for flavour in ("ardupilot", "px4"):
            mission = square_mission(flavour=flavour, speed_mps=4.5, end="land")
            write_waypoints(tmp_path / "m.waypoints", mission)
            write_plan(tmp_path / "m.plan", mission)
            assert read_waypoints(tmp_path / "m.waypoints", flavour=flavour) == mission
            assert read_plan(tmp_path / "m.plan") == mission
            write_mission_file(tmp_path / "n.PLAN", mission)
            assert read_mission_file(tmp_path / "n.PLAN") == mission
            write_mission_file(tmp_path / "n.waypoints", mission)
            assert read_mission_file(tmp_path / "n.waypoints", flavour=flavour) == mission


class TestWplText:
    def test_known_answer(self) -> None:
        mission = build_mission(
            [[0.0, 0.0]], ZURICH, altitude_m=30.0, speed_mps=0.1, end="rtl", acceptance_radius_m=2.0
        )
        wp = mission.items[3]
        assert dumps_waypoints(mission) == (
            "QGC WPL 110\n"
            "0\t1\t0\t16\t0.0\t0.0\t0.0\t0.0\t47.39775070\t8.54560740\t488.0\t1\n"
            "1\t0\t3\t22\t0.0\t0.0\t0.0\tNaN\t0.00000000\t0.00000000\t30.0\t1\n"
            "2\t0\t2\t178\t1.0\t0.1\t-1.0\t0.0\t0\t0\t0.0\t1\n"  # no position: plain integers
            f"3\t0\t3\t16\t0.0\t2.0\t0.0\tNaN\t{wp.x / 1e7:.8f}\t{wp.y / 1e7:.8f}\t30.0\t1\n"
            "4\t0\t2\t20\t0.0\t0.0\t0.0\t0.0\t0\t0\t0.0\t1\n"
        )

    def test_px4_files_begin_with_a_home_line_that_is_not_an_item(self) -> None:
        mission = square_mission(flavour="px4")
        lines = dumps_waypoints(mission).splitlines()
        assert lines[1] == "0\t0\t0\t16\t0.0\t0.0\t0.0\t0.0\t47.39775070\t8.54560740\t488.0\t1"
        assert len(lines) == 2 + len(mission.items)
        assert lines[2].startswith("1\t1\t3\t22\t")

    def test_negative_and_small_coordinates_are_exact(self) -> None:
        item = MissionItem(seq=0, frame=3, command=16, x=-1, y=-1_799_999_999, z=5.0)
        text = dumps_waypoints(px4_mission_of([item]))
        assert "\t-0.00000010\t-179.99999990\t" in text
        assert loads_waypoints(text, flavour="px4").items[0] == item

    def test_mission_planner_files_read(self) -> None:
        # Windows line ends, a comment, spaces instead of tabs, and home with command 0.
        text = (
            "QGC WPL 110\r\n"
            "0\t1\t0\t0\t0\t0\t0\t0\t47.660459\t-122.103167\t5.210000\t1\r\n"
            "# survey start\r\n"
            "1 0 3 16 0.000000 0.000000 0.000000 0.000000 47.661298 -122.103274 100.000000 1\r\n"
            "\r\n"
        )
        mission = loads_waypoints(text)
        assert mission.home == Origin(47.660459, -122.103167, float(np.float32(5.21)))
        assert [i.command for i in mission.items] == [16, 16]
        assert (mission.items[1].x, mission.items[1].y, mission.items[1].z) == (
            476612980,
            -1221032740,
            100.0,
        )


def pymavlink_wire(item: MissionItem) -> MissionItem:
    """The item packed as MISSION_ITEM_INT bytes by pymavlink and decoded again.

    An independent oracle on purpose: pymavlink's own message class, packer and decoder, fed
    and read by field name, and not :mod:`mavlink.mission.wire` (whose encoder this would only
    repeat).
    """
    mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
    message = mavlink2.MAVLink_mission_item_int_message(1, 1, **item_fields(item))
    return item_from(mav.decode(bytearray(message.pack(mav))))


def same_float32(a: float, b: float) -> bool:
    # Exact: our files write each float32 with the digits that read back to it, bit for bit.
    return np.float32(a) == np.float32(b) or (math.isnan(a) and math.isnan(b))


class TestPymavlinkInterop:
    @pytest.mark.parametrize("flavour", ["ardupilot", "px4"])
    def test_mavwp_loads_our_files_with_the_same_items(self, tmp_path: Path, flavour: str) -> None:
        mission = square_mission(flavour=flavour, speed_mps=0.3, end="land", rotation_deg=33.0)
        path = tmp_path / "ours.waypoints"
        write_waypoints(path, mission)
        loader = mavwp.MAVWPLoader()
        count = loader.load(str(path))
        expected = (
            list(mission.items)
            if flavour == "ardupilot"
            else [
                MissionItem(seq=0, frame=0, command=16, x=473977507, y=85456074, z=488.0),
                *(item.with_seq(item.seq + 1) for item in mission.items),
            ]
        )
        assert count == len(expected)
        for theirs, ours in zip(loader.wpoints, expected, strict=True):
            assert (theirs.seq, theirs.command, theirs.frame) == (
                ours.seq,
                ours.command,
                ours.frame,
            )
            assert (theirs.current, theirs.autocontinue) == (ours.current, ours.autocontinue)
            for name in ("param1", "param2", "param3", "param4", "z"):
                assert same_float32(getattr(theirs, name), getattr(ours, name)), name
            assert (round(theirs.x * 1e7), round(theirs.y * 1e7)) == (ours.x, ours.y)
            # And what pymavlink would put on the wire is our item, to the bit.
            as_int = MissionItem(
                seq=theirs.seq,
                frame=theirs.frame,
                command=theirs.command,
                current=theirs.current,
                autocontinue=theirs.autocontinue,
                param1=theirs.param1,
                param2=theirs.param2,
                param3=theirs.param3,
                param4=theirs.param4,
                x=round(theirs.x * 1e7),
                y=round(theirs.y * 1e7),
                z=theirs.z,
            )
            assert pymavlink_wire(as_int) == ours

    def test_files_saved_by_mavwp_read_within_its_six_decimals(self, tmp_path: Path) -> None:
        loader = mavwp.MAVWPLoader()
        mission = square_mission(speed_mps=3.3, end="land", rotation_deg=-12.0)
        for item in mission.items:
            # MAVWPLoader keeps the legacy float MISSION_ITEM, which carries degrees
            fields = item_fields(item, x=item.lat_deg, y=item.lon_deg)
            loader.add(mavlink2.MAVLink_mission_item_message(1, 1, **fields))
        path = tmp_path / "mavwp.waypoints"
        loader.save(str(path))
        read = read_waypoints(path)
        half_unit = 0.5 * 10**-MAVWP_DECIMALS
        assert len(read.items) == len(mission.items)
        for theirs, ours in zip(read.items, mission.items, strict=True):
            assert (theirs.seq, theirs.command, theirs.frame, theirs.current) == (
                ours.seq,
                ours.command,
                ours.frame,
                ours.current,
            )
            assert abs(theirs.x - ours.x) <= half_unit * 1e7
            assert abs(theirs.y - ours.y) <= half_unit * 1e7
            for name in ("param1", "param2", "param3", "param4", "z"):
                mine, yours = getattr(ours, name), getattr(theirs, name)
                assert (math.isnan(mine) and math.isnan(yours)) or abs(mine - yours) <= half_unit


# The shape of a .plan as QGroundControl 4 saves it (keys and types, after its file-format page;
# values are curveplan's own). A takeoff with an unset yaw, a waypoint and a speed change.
QGC_SHAPED_PLAN = qgc_plan(
    [
        {
            "AMSLAltAboveTerrain": None,
            "Altitude": 25,
            "AltitudeMode": 1,
            "autoContinue": True,
            "command": 22,
            "doJumpId": 1,
            "frame": 3,
            "params": [0, 0, 0, None, 46.5197, 6.6323, 25],
            "type": "SimpleItem",
        },
        {
            "autoContinue": True,
            "command": 178,
            "doJumpId": 2,
            "frame": 2,
            "params": [1, 6.5, -1, 0, 0, 0, 0],
            "type": "SimpleItem",
        },
        {
            "AMSLAltAboveTerrain": None,
            "Altitude": 40.5,
            "AltitudeMode": 1,
            "autoContinue": True,
            "command": 16,
            "doJumpId": 3,
            "frame": 3,
            "params": [0, 2, 0, None, 46.5203123, 6.6331, 40.5],
            "type": "SimpleItem",
        },
    ],
    home=[46.5197, 6.6323, 372.25],
)


def key_shape(value: object) -> object:
    """The keys of every object, recursively, and the type name of every leaf."""
    if isinstance(value, dict):
        return {key: key_shape(v) for key, v in value.items()}
    if isinstance(value, list):
        return [key_shape(v) for v in value]
    return (
        "number"
        if isinstance(value, int | float) and not isinstance(value, bool)
        else type(value).__name__
    )


class TestPlanStructure:
    def test_a_qgc_shaped_plan_reads_as_expected(self) -> None:
        mission = loads_plan(json.dumps(QGC_SHAPED_PLAN))
        assert mission.flavour == "px4"
        assert mission.home == Origin(46.5197, 6.6323, 372.25)  # on the wire's grid: exact
        takeoff, speed, waypoint = mission.items
        assert (takeoff.command, takeoff.frame, takeoff.current, takeoff.z) == (22, 3, 1, 25.0)
        assert math.isnan(takeoff.param4)
        assert (takeoff.x, takeoff.y) == (465197000, 66323000)
        assert (speed.command, speed.param1, speed.param2, speed.param3, speed.current) == (
            178,
            1.0,
            6.5,
            -1.0,
            0,
        )
        assert (waypoint.x, waypoint.y, waypoint.z, waypoint.param2) == (
            465203123,
            66331000,
            40.5,
            2.0,
        )

    def test_ours_has_the_shape_of_qgcs(self) -> None:
        ours = plan_document(loads_plan(json.dumps(QGC_SHAPED_PLAN)))
        expected = key_shape(QGC_SHAPED_PLAN)
        expected["groundStation"] = "str"
        assert key_shape(ours) == expected
        assert ours["groundStation"] == "curveplan"
        assert ours["mission"]["cruiseSpeed"] == ours["mission"]["hoverSpeed"] == 6.5

    @pytest.mark.parametrize("flavour", ["ardupilot", "px4"])
    def test_field_by_field(self, flavour: str) -> None:
        mission = square_mission(flavour=flavour, speed_mps=5.0, end="rtl")
        document = json.loads(dumps_plan(mission))
        assert set(document) == {
            "fileType",
            "geoFence",
            "groundStation",
            "mission",
            "rallyPoints",
            "version",
        }
        assert (document["fileType"], document["version"], document["groundStation"]) == (
            "Plan",
            1,
            "curveplan",
        )
        assert document["geoFence"] == {"circles": [], "polygons": [], "version": 2}
        assert document["rallyPoints"] == {"points": [], "version": 2}
        plan = document["mission"]
        assert (plan["version"], plan["vehicleType"], plan["globalPlanAltitudeMode"]) == (2, 2, 1)
        assert plan["firmwareType"] == {"ardupilot": 3, "px4": 12}[flavour]
        # ZURICH lies on the 1e-7 degree grid: its int32 over 1e7 is the literal, bit for bit.
        assert plan["plannedHomePosition"] == [47.3977507, 8.5456074, 488]
        # Home is never an item: ArduPilot's seq 0 is plannedHomePosition.
        flown = mission.items[1:] if flavour == "ardupilot" else mission.items
        assert len(plan["items"]) == len(flown)
        for jump_id, (entry, item) in enumerate(zip(plan["items"], flown, strict=True), start=1):
            assert entry["type"] == "SimpleItem"
            assert entry["doJumpId"] == jump_id
            assert (entry["command"], entry["frame"], entry["autoContinue"]) == (
                item.command,
                item.frame,
                True,
            )
            assert len(entry["params"]) == 7
            # One correctly rounded division of the wire's int32: the same double everywhere.
            assert entry["params"][4:6] == [item.x / 1e7, item.y / 1e7]
            if item.frame == Frame.GLOBAL_RELATIVE_ALT:
                assert (entry["AltitudeMode"], entry["Altitude"], entry["AMSLAltAboveTerrain"]) == (
                    1,
                    item.z,
                    None,
                )
            else:
                assert not {"AltitudeMode", "Altitude", "AMSLAltAboveTerrain"} & set(entry)
        waypoint = next(e for e in plan["items"] if e["command"] == Command.NAV_WAYPOINT)
        assert waypoint["params"][:4] == [0, 2, 0, None]  # NaN yaw is null

    def test_text_is_sorted_and_indented_like_qgc(self) -> None:
        text = dumps_plan(square_mission())
        assert text.startswith('{\n    "fileType": "Plan",\n    "geoFence": {')
        assert "NaN" not in text


class TestGeoJson:
    def test_curve_and_waypoints_in_lon_lat_order(self) -> None:
        mission = square_mission(flavour="ardupilot", end="land")
        curve = np.column_stack((np.linspace(0, -40, 9), np.linspace(0, 40, 9)))
        document = json.loads(dumps_geojson(mission, curve_enu=curve, origin=ZURICH))
        assert document["type"] == "FeatureCollection"
        line, *points = document["features"]
        assert line["geometry"]["type"] == "LineString"
        # lon, lat of the curve's first point, (0, 0): the origin, through the geodesy
        assert line["geometry"]["coordinates"][0] == pytest.approx(
            [8.5456074, 47.3977507], rel=0, abs=GEOJSON_QUANTUM_DEG / 2
        )
        expected = enu_to_geodetic(curve, ZURICH)
        np.testing.assert_allclose(
            np.array(line["geometry"]["coordinates"])[:, ::-1],
            expected,
            rtol=0,
            atol=GEOJSON_QUANTUM_DEG,
        )
        assert all(
            len(str(c).split(".")[1]) <= 8 for pair in line["geometry"]["coordinates"] for c in pair
        )
        # Home, four waypoints and the landing; not the takeoff at 0, 0 ("here").
        assert [p["properties"]["seq"] for p in points] == [0, 2, 3, 4, 5, 6]
        home, first = points[0]["properties"], points[1]["properties"]
        # Exact: whole metres in float32 and their sums, and positions from the wire's int32
        # (the first waypoint is at (0, 0): the origin, which lies on the 1e-7 degree grid).
        assert home == {
            "seq": 0,
            "command": 16,
            "name": "NAV_WAYPOINT",
            "frame": 0,
            "altitude_rel_m": 0.0,
            "altitude_amsl_m": 488.0,
        }
        assert (first["altitude_rel_m"], first["altitude_amsl_m"]) == (30.0, 518.0)
        assert points[1]["geometry"] == {"type": "Point", "coordinates": [8.5456074, 47.3977507]}

    def test_a_geo_referenced_curve_and_a_rotation(self, tmp_path: Path) -> None:
        mission = square_mission(flavour="px4", rotation_deg=45.0)
        latlon = np.array([[47.0, 8.0], [47.001, 8.002]])
        direct = geojson_document(mission, curve_latlon=latlon)
        # The caller's coordinates, rounded to 8 decimals they do not have: unchanged, exactly.
        assert direct["features"][0]["geometry"]["coordinates"] == [[8.0, 47.0], [8.002, 47.001]]
        rotated = geojson_document(mission, curve_enu=SQUARE, rotation_deg=45.0)
        corner = rotated["features"][0]["geometry"]["coordinates"][1]
        # The item is the corner quantised to the wire's 1e-7 degree (half of it by rounding),
        # the curve point is the corner rounded to 8 decimals: within 1.1e-7 of each other.
        assert corner == pytest.approx(
            [mission.items[2].lon_deg, mission.items[2].lat_deg], abs=1.1e-7
        )
        write_geojson(tmp_path / "m.geojson", mission, curve_latlon=latlon)
        assert json.loads((tmp_path / "m.geojson").read_text()) == direct

    @pytest.mark.parametrize(
        ("curve", "message"),
        [
            (
                {"curve_enu": SQUARE, "curve_latlon": SQUARE},
                "curve: give curve_enu or curve_latlon, not both",
            ),
            ({"curve_enu": SQUARE[:1]}, "curve: a LineString needs at least 2 points, got 1"),
            (
                {"curve_latlon": [[0.0, math.nan], [1.0, 1.0]]},
                "curve_latlon[0]: coordinates must be finite, got [0.0, nan]",
            ),
        ],
    )
    def test_bad_curves_are_named(self, curve: dict, message: str) -> None:
        with pytest.raises(MissionError) as caught:
            geojson_document(square_mission(), **curve)
        assert str(caught.value) == message

    def test_a_curve_needs_an_origin(self) -> None:
        homeless = Mission.from_items([], flavour="px4")
        with pytest.raises(MissionError, match=r"^origin: curve_enu needs an origin"):
            geojson_document(homeless, curve_enu=SQUARE)


class TestAtomicWrites:
    @pytest.mark.parametrize("write", [write_waypoints, write_plan, write_geojson])
    def test_a_failing_write_leaves_the_previous_file_intact(
        self, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, write: object
    ) -> None:
        path = tmp_path / "mission.out"
        path.write_text("the previous file\n")

        def disk_full(fd: int) -> None:
            raise OSError(28, "No space left on device")

        monkeypatch.setattr(files.os, "fsync", disk_full)
        with pytest.raises(OSError, match="No space left"):
            write(path, square_mission())  # type: ignore[operator]
        assert path.read_text() == "the previous file\n"
        assert [p.name for p in tmp_path.iterdir()] == ["mission.out"]

    def test_a_failing_rename_leaves_no_temporary_file(
        self, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
    ) -> None:
        path = tmp_path / "m.plan"
        write_plan(path, square_mission())
        before = path.read_text()

        def refuse(source: object, target: object) -> None:
            raise PermissionError(13, "Permission denied")

        monkeypatch.setattr(files.os, "replace", refuse)
        with pytest.raises(PermissionError):
            write_plan(path, square_mission(speed_mps=9.0))
        assert path.read_text() == before
        assert [p.name for p in tmp_path.iterdir()] == ["m.plan"]

    def test_an_unwritable_mission_touches_nothing(self, tmp_path: Path) -> None:
        path = tmp_path / "m.waypoints"
        path.write_text("old\n")
        with pytest.raises(
            MissionError, match=r"^mission.home: unknown: a mission file needs a home"
        ):
            write_waypoints(path, Mission.from_items([], flavour="px4"))
        assert path.read_text() == "old\n"
        assert len(list(tmp_path.iterdir())) == 1

    def test_a_new_file_gets_the_usual_permissions(self, tmp_path: Path) -> None:
        umask = os.umask(0o022)
        os.umask(umask)
        write_waypoints(tmp_path / "m.waypoints", square_mission())
        assert (tmp_path / "m.waypoints").stat().st_mode & 0o777 == 0o666 & ~umask


GOOD_WPL = dumps_waypoints(square_mission(speed_mps=5.0))


def with_line(text: str, number: int, line: str) -> str:
    lines = text.splitlines()
    lines[number - 1] = line
    return "\n".join(lines) + "\n"


class TestMalformedWpl:
    @pytest.mark.parametrize(
        ("text", "message"),
        [
            ("", "line 1: expected the header 'QGC WPL 110', got an empty file"),
            ("QGC WPL 100\n", "line 1: expected the header 'QGC WPL 110', got 'QGC WPL 100'"),
            (
                with_line(GOOD_WPL, 4, "2\t0\t2\t178\t1.0\t5.0\t-1.0\t0.0\t0\t0\t0.0"),
                "line 4: expected 12 tab-separated fields, got 11",
            ),
            (
                with_line(GOOD_WPL, 3, "1\t0\t3\t22\tabc\t0\t0\tNaN\t0\t0\t30\t1"),
                "line 3: P1: expected a number, got 'abc'",
            ),
            (
                with_line(GOOD_WPL, 3, "1\t0\t3.5\t22\t0\t0\t0\tNaN\t0\t0\t30\t1"),
                "line 3: FRAME: expected an integer, got '3.5'",
            ),
            (
                with_line(GOOD_WPL, 5, "3\t0\t3\t16\t0\t2\t0\tNaN\t95.0\t8.5\t30\t1"),
                "line 5: LAT: latitude 95.0 is outside [-90, 90]",
            ),
            (
                with_line(GOOD_WPL, 5, "3\t0\t3\t16\t0\t2\t0\tNaN\tinf\t8.5\t30\t1"),
                "line 5: LAT: must be a finite number, got inf",
            ),
            (
                with_line(GOOD_WPL, 5, "3\t0\t3\t16\t0\t1e39\t0\tNaN\t47\t8.5\t30\t1"),
                "line 5: P2: 1e+39 is outside the float32 range of MAVLink",
            ),
            (
                with_line(GOOD_WPL, 5, "3\t0\t3\t16\t0\t2\t0\tNaN\t47\t8.5\t12000\t1"),
                "line 5: ALT: altitude 12000.0 m is outside [-500, 10000] m",
            ),
            (
                with_line(GOOD_WPL, 5, "3\t2\t3\t16\t0\t2\t0\tNaN\t47\t8.5\t30\t1"),
                "line 5: CURRENT: 2 is outside [0, 1]",
            ),
            (
                with_line(GOOD_WPL, 2, "0\t1\t2\t16\t0\t0\t0\t0\t47\t8.5\t30\t1"),
                "line 2: FRAME: an ardupilot mission's item 0 is home, in a global frame "
                "(e.g. GLOBAL, 0); got 2",
            ),
        ],
    )
    def test_refused_with_the_line(self, text: str, message: str) -> None:
        with pytest.raises(MissionFileError) as caught:
            loads_waypoints(text)
        assert str(caught.value) == message
        assert caught.value.line == int(message.split()[1].rstrip(":"))
        assert isinstance(caught.value, ValueError)
        assert isinstance(caught.value, InvalidMission)

    def test_a_px4_home_line_must_be_global(self) -> None:
        px4 = dumps_waypoints(square_mission(flavour="px4"))
        text = with_line(px4, 2, "0\t0\t3\t16\t0\t0\t0\t0\t47\t8\t0\t1")
        with pytest.raises(MissionFileError) as caught:
            loads_waypoints(text, flavour="px4")
        assert str(caught.value) == "line 2: FRAME: the home line is in frame GLOBAL (0), got 3"

    def test_the_path_leads_the_message(self, tmp_path: Path) -> None:
        path = tmp_path / "bad.waypoints"
        path.write_text("QGC WPL 110\n0\t1\t0\t16\n")
        with pytest.raises(MissionFileError) as caught:
            read_mission_file(path)
        assert str(caught.value) == f"{path}: line 2: expected 12 tab-separated fields, got 4"

    def test_binary_files_are_refused(self, tmp_path: Path) -> None:
        path = tmp_path / "bad.waypoints"
        path.write_bytes(b"QGC WPL 110\n\xff\xfe\n")
        with pytest.raises(MissionFileError, match=r"not UTF-8 text \(byte 12\)$"):
            read_waypoints(path)


GOOD_PLAN = json.loads(dumps_plan(square_mission(speed_mps=5.0)))


def changed(edit: object) -> str:
    document = json.loads(json.dumps(GOOD_PLAN))
    edit(document)  # type: ignore[operator]
    return json.dumps(document)


def items_of(document: dict) -> list:
    return document["mission"]["items"]


class TestMalformedPlan:
    @pytest.mark.parametrize(
        ("text", "message"),
        [
            (
                '{"fileType": "Plan" "version": 1}',
                ".plan: not valid JSON: Expecting ',' delimiter (line 1, column 21)",
            ),
            (
                '{"fileType": "Plan", "version": NaN}',
                ".plan: not valid JSON: NaN is not a JSON number",
            ),
            ("[]", ".plan: expected an object, got []"),
            (
                changed(lambda d: d.update(fileType="Mission")),
                ".plan: fileType: expected 'Plan', got 'Mission'",
            ),
            (changed(lambda d: d.update(version=2)), ".plan: version: expected 1, got 2"),
            (changed(lambda d: d.pop("mission")), ".plan: mission: missing"),
            (changed(lambda d: d["mission"].pop("items")), ".plan: mission.items: missing"),
            (
                changed(lambda d: d["mission"].update(version=1)),
                ".plan: mission.version: expected 2, got 1",
            ),
            (
                changed(lambda d: d["mission"].update(firmwareType=0)),
                ".plan: mission.firmwareType: expected 3 (ArduPilot) or 12 (PX4), got 0",
            ),
            (
                changed(lambda d: d["mission"].update(hoverSpeed="5")),
                '.plan: mission.hoverSpeed: expected a number, got "5"',
            ),
            (
                changed(lambda d: d["mission"].update(plannedHomePosition=[47, 8])),
                ".plan: mission.plannedHomePosition: expected [lat, lon, alt], got 2 values",
            ),
            (
                changed(lambda d: d["mission"].update(plannedHomePosition=[91, 8, 0])),
                ".plan: mission.plannedHomePosition[0]: latitude 91.0 is outside [-90, 90]",
            ),
            (
                changed(lambda d: items_of(d)[2]["params"].pop()),
                ".plan: mission.items[2].params: expected 7 values, got 6",
            ),
            (
                changed(lambda d: items_of(d)[0]["params"].__setitem__(1, "x")),
                '.plan: mission.items[0].params[1]: expected a number or null, got "x"',
            ),
            (
                changed(lambda d: items_of(d)[2]["params"].__setitem__(4, None)),
                ".plan: mission.items[2].params[4]: expected a number, got null",
            ),
            (
                changed(lambda d: items_of(d)[3]["params"].__setitem__(4, 95.0)),
                ".plan: mission.items[3].params[4]: latitude 95.0 is outside [-90, 90]",
            ),
            (
                changed(lambda d: items_of(d)[3]["params"].__setitem__(1, 1e39)),
                ".plan: mission.items[3].params[1]: 1e+39 is outside the float32 range of MAVLink",
            ),
            (
                changed(lambda d: items_of(d)[0].update(type="Waypoint")),
                ".plan: mission.items[0].type: expected 'SimpleItem' or 'ComplexItem', "
                "got 'Waypoint'",
            ),
            (
                changed(lambda d: items_of(d)[0].pop("autoContinue")),
                ".plan: mission.items[0].autoContinue: missing",
            ),
            (
                changed(lambda d: items_of(d)[0].update(command=True)),
                ".plan: mission.items[0].command: expected an integer, got true",
            ),
            (
                changed(lambda d: items_of(d)[0].update(frame=300)),
                ".plan: mission.items[0].frame: 300 is outside [0, 255]",
            ),
            (
                changed(lambda d: items_of(d).__setitem__(1, [])),
                ".plan: mission.items[1]: expected an object, got []",
            ),
        ],
    )
    def test_refused_with_the_json_path(self, text: str, message: str) -> None:
        with pytest.raises(MissionFileError) as caught:
            loads_plan(text)
        assert str(caught.value) == message

    def test_the_flavour_can_be_given(self) -> None:
        text = changed(lambda d: d["mission"].update(firmwareType=0))
        mission = loads_plan(text, flavour="ardupilot")
        assert mission == square_mission(speed_mps=5.0)

    def test_the_path_leads_the_message(self, tmp_path: Path) -> None:
        path = tmp_path / "bad.plan"
        path.write_text(changed(lambda d: items_of(d)[2]["params"].pop()))
        with pytest.raises(MissionFileError) as caught:
            read_mission_file(path)
        assert str(caught.value) == f"{path}: mission.items[2].params: expected 7 values, got 6"

    def test_an_unknown_extension_is_refused_for_writing(self, tmp_path: Path) -> None:
        # Reading goes by content (tests/mavlink/test_files_real.py); writing needs a format.
        with pytest.raises(MissionFileError) as caught:
            write_mission_file(tmp_path / "mission.json", square_mission())
        assert str(caught.value) == (
            f"{tmp_path / 'mission.json'}: unknown mission file type '.json': "
            "expected .waypoints, .txt or .plan"
        )
        assert list(tmp_path.iterdir()) == []

    def test_a_txt_is_written_as_ardupilot_writes_its_missions(self, tmp_path: Path) -> None:
        mission = square_mission()
        write_mission_file(tmp_path / "mission.txt", mission)
        assert (tmp_path / "mission.txt").read_text().startswith("QGC WPL 110")
        assert read_mission_file(tmp_path / "mission.txt") == mission
