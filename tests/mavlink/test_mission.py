"""The mission builder and the Mission value: item sequences for every option, positions checked
against an independent geodesic oracle through the wire's integer degrees, every bad input with
its message, comparison and plain-dict serialisation."""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from pymap3d.vincenty import vdist

from mavlink.errors import InvalidMission
from mavlink.mission import (
    Mission,
    MissionError,
    build_mission,
    diff_items,
    item_from_dict,
    item_to_dict,
    mission_from_dict,
    mission_to_dict,
)
from mavlink.mission.geo import Origin, geodetic_to_enu
from mavlink.mission.items import Command, Frame, MissionItem, MissionType

from .conftest import SQUARE, ZURICH, sendable_items, square_mission

WIRE_TOLERANCE_M = 0.01  # 1e-7 degree on the wire is 1.1 cm at most; half of it by rounding
NAN = math.nan
NAV_SCRIPT_TIME = 42702  # ArduPilot: params 5/6 are script arguments, not a position

# Items, homes and parameters compare exactly (==) in this file, and rightly: an item holds lat/lon
# as the wire's int32 and params and z as float32, and every float compared is a caller's value
# float32 holds exactly (30, 7.25, 3.5, ...), a sum of such, or a position on the 1e-7 degree grid
# (ZURICH itself, and the square's first waypoint at (0, 0)); JSON gives every float back unchanged.


def commands(mission: Mission) -> list[int]:
    return [item.command for item in mission.items]


class TestItemSequence:
    @pytest.mark.parametrize(
        ("flavour", "takeoff", "speed", "end"),
        list(
            itertools.product(
                ("ardupilot", "px4"), (True, False), (None, 6.5), ("rtl", "land", "none")
            )
        ),
    )
    def test_every_option_combination(
        self, flavour: str, takeoff: bool, speed: float | None, end: str
    ) -> None:
        mission = square_mission(flavour=flavour, takeoff=takeoff, speed_mps=speed, end=end)
        expected = (
            [Command.NAV_WAYPOINT] * (flavour == "ardupilot")
            + [Command.NAV_TAKEOFF] * takeoff
            + [Command.DO_CHANGE_SPEED] * (speed is not None)
            + [Command.NAV_WAYPOINT] * len(SQUARE)
            + {"rtl": [Command.NAV_RETURN_TO_LAUNCH], "land": [Command.NAV_LAND], "none": []}[end]
        )
        assert commands(mission) == expected
        assert [item.seq for item in mission.items] == list(range(len(expected)))
        assert [item.current for item in mission.items] == [1] + [0] * (len(expected) - 1)
        assert all(item.autocontinue == 1 for item in mission.items)
        assert all(item.mission_type == MissionType.MISSION for item in mission.items)
        assert mission.flavour == flavour
        assert mission.speed_mps == speed

    def test_ardupilot_puts_home_at_seq_0_in_frame_global(self) -> None:
        home = square_mission(flavour="ardupilot").items[0]
        assert home == MissionItem(
            seq=0,
            frame=Frame.GLOBAL,
            command=Command.NAV_WAYPOINT,
            current=1,
            x=473977507,
            y=85456074,
            z=488.0,
        )

    def test_px4_has_no_home_item_but_keeps_the_home(self) -> None:
        mission = square_mission(flavour="px4")
        assert mission.items[0].command == Command.NAV_TAKEOFF
        assert mission.home == ZURICH

    def test_takeoff_position_follows_each_autopilot(self) -> None:
        ardupilot = square_mission(flavour="ardupilot").items[1]
        px4 = square_mission(flavour="px4").items[0]
        first_waypoint = square_mission(flavour="px4").items[1]
        assert (ardupilot.x, ardupilot.y) == (0, 0)  # "take off here"
        assert (px4.x, px4.y) == (first_waypoint.x, first_waypoint.y)
        for takeoff in (ardupilot, px4):
            assert takeoff.frame == Frame.GLOBAL_RELATIVE_ALT
            assert takeoff.z == 30.0
            assert math.isnan(takeoff.param4)

    def test_change_speed_sets_ground_speed_and_leaves_throttle(self) -> None:
        speed = square_mission(speed_mps=7.25, flavour="px4").items[1]
        assert (speed.command, speed.frame) == (Command.DO_CHANGE_SPEED, Frame.MISSION)
        assert (speed.param1, speed.param2, speed.param3) == (1.0, 7.25, -1.0)
        assert (speed.x, speed.y, speed.z) == (0, 0, 0.0)

    def test_waypoints_pass_through_with_an_acceptance_radius_and_keep_heading(self) -> None:
        waypoints = square_mission(acceptance_radius_m=3.5, flavour="px4", takeoff=False).items[:4]
        for item in waypoints:
            assert (item.frame, item.param1, item.param2, item.param3) == (3, 0.0, 3.5, 0.0)
            assert math.isnan(item.param4)
            assert item.z == 30.0

    def test_without_pass_through_the_pass_radius_is_the_acceptance_radius(self) -> None:
        item = square_mission(acceptance_radius_m=3.5, pass_through=False, flavour="px4").items[1]
        assert (item.param2, item.param3) == (3.5, 3.5)

    def test_rtl_has_no_position_and_land_is_at_the_last_waypoint(self) -> None:
        rtl = square_mission(end="rtl").items[-1]
        assert rtl == MissionItem(
            seq=rtl.seq, frame=Frame.MISSION, command=Command.NAV_RETURN_TO_LAUNCH
        )
        mission = square_mission(end="land")
        land, last = mission.items[-1], mission.items[-2]
        assert (land.frame, land.x, land.y, land.z) == (
            Frame.GLOBAL_RELATIVE_ALT,
            last.x,
            last.y,
            0.0,
        )
        assert math.isnan(land.param4)

    def test_up_offsets_add_to_the_mission_altitude(self) -> None:
        waypoints = np.column_stack((SQUARE, [0.0, 5.0, -10.0, 2.5]))
        mission = build_mission(
            waypoints, ZURICH, altitude_m=30.0, flavour="px4", takeoff=False, end="none"
        )
        # Exact: sums of halves and whole metres are exact in binary floating point.
        assert [item.z for item in mission.items] == [30.0, 35.0, 20.0, 32.5]
        flat = build_mission(
            SQUARE, ZURICH, altitude_m=30.0, flavour="px4", takeoff=False, end="none"
        )
        # Exact: the builder geo-references the same two columns either way (determinism).
        assert [(i.x, i.y) for i in mission.items] == [(i.x, i.y) for i in flat.items]

    def test_the_callers_waypoints_are_not_modified(self) -> None:
        waypoints = np.column_stack((SQUARE, [1.0, 2.0, 3.0, 4.0]))
        waypoints.flags.writeable = False
        before = waypoints.copy()
        build_mission(waypoints, ZURICH, altitude_m=30.0, rotation_deg=15.0)
        np.testing.assert_array_equal(waypoints, before)  # exact: nothing may write to it

    def test_a_single_waypoint_is_a_mission(self) -> None:
        mission = build_mission(
            [[0.0, 0.0]], ZURICH, altitude_m=10.0, flavour="px4", takeoff=False, end="none"
        )
        assert commands(mission) == [Command.NAV_WAYPOINT]


class TestPositions:
    @settings(derandomize=True, deadline=None, max_examples=60)
    @given(
        lat=st.floats(-85, 85),
        lon=st.floats(-180, 180),
        rotation=st.floats(-360, 360),
        waypoints=st.integers(2, 12).flatmap(
            lambda n: arrays(np.float64, (n, 2), elements=st.floats(-35_000, 35_000))
        ),
    )
    def test_waypoints_survive_the_wire_within_a_centimetre(
        self, lat: float, lon: float, rotation: float, waypoints: np.ndarray
    ) -> None:
        origin = Origin(lat, lon, 100.0)
        mission = build_mission(
            waypoints,
            origin,
            altitude_m=50.0,
            rotation_deg=rotation,
            flavour="px4",
            takeoff=False,
            end="none",
        )
        latlon = np.array([[item.lat_deg, item.lon_deg] for item in mission.items])
        back = geodetic_to_enu(latlon, origin, rotation_deg=rotation)
        assert np.max(np.hypot(*(back - waypoints).T)) < WIRE_TOLERANCE_M

    @settings(derandomize=True, deadline=None, max_examples=60)
    @given(
        lat=st.floats(-80, 80),
        lon=st.floats(-180, 180),
        rotation=st.floats(-360, 360),
        waypoints=st.integers(2, 8).flatmap(
            lambda n: arrays(np.float64, (n, 2), elements=st.floats(-1_000, 1_000))
        ),
    )
    def test_leg_lengths_match_the_geodesic_oracle(
        self, lat: float, lon: float, rotation: float, waypoints: np.ndarray
    ) -> None:
        mission = build_mission(
            waypoints,
            Origin(lat, lon, 0.0),
            altitude_m=50.0,
            rotation_deg=rotation,
            flavour="px4",
            takeoff=False,
            end="none",
        )
        items = mission.items
        for (a, b), (first, second) in zip(
            itertools.pairwise(waypoints), itertools.pairwise(items), strict=True
        ):
            geodesic, _ = vdist(first.lat_deg, first.lon_deg, second.lat_deg, second.lon_deg)
            assert float(geodesic) == pytest.approx(
                float(np.hypot(*(b - a))), abs=2 * WIRE_TOLERANCE_M
            )

    def test_rotation_turns_the_whole_mission_about_the_origin(self) -> None:
        plain = square_mission(flavour="px4", takeoff=False, end="none")
        turned = square_mission(flavour="px4", takeoff=False, end="none", rotation_deg=90.0)
        # Grid west (-east) of 40 m turned counter-clockwise by 90 degrees points south.
        west, south = plain.items[1], turned.items[1]
        # Within one wire quantum (1e-7 degree) of the origin's meridian and parallel.
        assert south.y == pytest.approx(ZURICH.lon * 1e7, abs=1)
        assert south.x < plain.items[0].x
        assert (plain.items[0].x, plain.items[0].y) == (turned.items[0].x, turned.items[0].y)
        assert west.x == pytest.approx(ZURICH.lat * 1e7, abs=1)


class TestBadInputs:
    @pytest.mark.parametrize(
        ("options", "message"),
        [
            ({"flavour": "inav"}, "mission.flavour: expected 'ardupilot' or 'px4', got 'inav'"),
            ({"end": "loiter"}, "mission.end: expected 'rtl', 'land' or 'none', got 'loiter'"),
            ({"speed_mps": 0}, "mission.speed_mps: must be > 0, got 0.0"),
            ({"speed_mps": -2.5}, "mission.speed_mps: must be > 0, got -2.5"),
            ({"speed_mps": NAN}, "mission.speed_mps: must be a finite number, got nan"),
            ({"speed_mps": math.inf}, "mission.speed_mps: must be a finite number, got inf"),
            ({"speed_mps": "fast"}, "mission.speed_mps: expected a number, got 'fast'"),
            (
                {"speed_mps": 1e39},
                "mission.speed_mps: 1e+39 is outside the float32 range of MAVLink",
            ),
            ({"acceptance_radius_m": 0.0}, "mission.acceptance_radius_m: must be > 0, got 0.0"),
            (
                {"acceptance_radius_m": NAN},
                "mission.acceptance_radius_m: must be a finite number, got nan",
            ),
            ({"altitude_m": NAN}, "mission.altitude_m: must be a finite number, got nan"),
            (
                {"altitude_m": 12_000},
                "mission.altitude_m: altitude 12000.0 m is outside [-500, 10000] m",
            ),
            (
                {"altitude_m": -600, "takeoff": False},
                "mission.altitude_m: altitude -600.0 m is outside [-500, 10000] m",
            ),
            (
                {"altitude_m": -5},
                "mission.altitude_m: a takeoff needs an altitude above home (> 0), got -5.0",
            ),
            (
                {"altitude_m": 0},
                "mission.altitude_m: a takeoff needs an altitude above home (> 0), got 0.0",
            ),
            ({"takeoff": "yes"}, "mission.takeoff: expected true or false, got 'yes'"),
            ({"pass_through": 1}, "mission.pass_through: expected true or false, got 1"),
            ({"rotation_deg": NAN}, "rotation_deg: must be a finite number, got nan"),
            ({"capacity": 0}, "capacity: expected a positive whole number, got 0"),
            ({"capacity": 7.0}, "capacity: expected a positive whole number, got 7.0"),
            ({"capacity": 6}, "mission: 7 items exceed the capacity of 6"),
        ],
    )
    def test_each_is_refused_naming_the_field(self, options: dict, message: str) -> None:
        with pytest.raises(MissionError) as caught:
            square_mission(**options)
        assert str(caught.value) == message
        assert caught.value.field == message.split(":")[0]
        assert isinstance(caught.value, ValueError)
        assert isinstance(caught.value, InvalidMission)

    def test_a_mission_at_exactly_the_capacity_is_built(self) -> None:
        assert len(square_mission(capacity=7).items) == 7  # home, takeoff, 4 waypoints, RTL

    def test_below_home_without_takeoff_is_allowed(self) -> None:
        mission = square_mission(altitude_m=-20.0, takeoff=False, flavour="px4")
        assert mission.items[0].z == -20.0

    def test_1200_items_exceed_a_pixhawk(self) -> None:
        waypoints = np.column_stack((np.linspace(0, -1_000, 1_197), np.zeros(1_197)))
        with pytest.raises(MissionError) as caught:
            build_mission(waypoints, ZURICH, altitude_m=30.0, capacity=724)  # home+takeoff+rtl
        assert str(caught.value) == "mission: 1200 items exceed the capacity of 724"

    def test_more_than_the_protocol_can_count_is_refused_without_a_capacity(self) -> None:
        waypoints = np.zeros((65_535, 2))
        with pytest.raises(
            MissionError, match=r"^mission: 65538 items exceed the capacity of 65535$"
        ):
            build_mission(waypoints, ZURICH, altitude_m=30.0)

    @pytest.mark.parametrize(
        ("waypoints", "message"),
        [
            (np.empty((0, 2)), "waypoints: at least one waypoint is needed, got none"),
            ([1.0, 2.0], "waypoints: expected an array of shape (n, 2) or (n, 3), got (2,)"),
            ([[0.0, 0.0], [NAN, 3.0]], "waypoints[1]: coordinates must be finite, got [nan, 3.0]"),
            (
                [[0.0, 0.0, 0.0], [0.0, 0.0, 9_990.0]],
                "waypoints[1]: altitude relative to home (altitude_m + up) 10020.0 m is outside "
                "[-500, 10000] m",
            ),
            (
                [[0.0, 0.0], [0.0, 150_000.0]],
                "waypoints[1]: 150000 m from the origin, beyond the 100000 m within which the "
                "local grid is geo-referenced accurately",
            ),
        ],
    )
    def test_bad_waypoints_are_named(self, waypoints: object, message: str) -> None:
        with pytest.raises(MissionError) as caught:
            build_mission(waypoints, ZURICH, altitude_m=30.0)  # type: ignore[arg-type]
        assert str(caught.value) == message

    def test_the_origin_must_be_an_origin(self) -> None:
        with pytest.raises(MissionError) as caught:
            build_mission(SQUARE, {"lat": 1, "lon": 2, "alt_m": 3}, altitude_m=30.0)  # type: ignore[arg-type]
        assert str(caught.value) == "origin: expected an Origin, got dict"


def item(seq: int, **fields: object) -> MissionItem:
    return MissionItem(
        **{
            "seq": seq,
            "frame": Frame.GLOBAL_RELATIVE_ALT,
            "command": 16,
            "x": 1,
            "y": 1,
            "z": 10.0,
            **fields,
        }
    )  # type: ignore[arg-type]


class TestMissionValue:
    @pytest.mark.parametrize(
        ("items", "message"),
        [
            ([item(0), item(2)], "mission.items[1].seq: expected 1 (contiguous from 0), got 2"),
            (
                [item(0), item(1, mission_type=1)],
                "mission.items[1].mission_type: 1 differs from item 0's 0",
            ),
            ([item(0, x=910_000_000)], "mission.items[0].x: latitude 91.0 is outside [-90, 90]"),
            (
                [item(0, y=-1_800_000_001)],
                "mission.items[0].y: longitude -180.0000001 is outside [-180, 180]",
            ),
            ([item(0, z=NAN)], "mission.items[0].z: altitude nan m is outside [-500, 10000]"),
            (
                [item(0, z=10_500.0)],
                "mission.items[0].z: altitude 10500.0 m is outside [-500, 10000]",
            ),
            ([item(0, frame=300)], "mission.items[0].frame: 300 is outside [0, 255]"),
            ([item(0, command=70_000)], "mission.items[0].command: 70000 is outside [0, 65535]"),
            ([item(0, current=2)], "mission.items[0].current: 2 is outside [0, 1]"),
            (
                [item(0, frame=2, x=2**31)],
                "mission.items[0].x: 2147483648 is outside [-2147483648, 2147483647]",
            ),
            (
                [item(0, param3=math.inf)],
                "mission.items[0].param3: must be finite, or NaN for unset",
            ),
            (
                [item(0, frame=2, z=-math.inf)],
                "mission.items[0].z: must be finite, or NaN for unset",
            ),
            (
                [item(0, mission_type=255)],
                "mission.items[0].mission_type: expected 0, 1 or 2, got 255",
            ),
        ],
    )
    def test_invalid_items_are_refused(self, items: list[MissionItem], message: str) -> None:
        with pytest.raises(MissionError) as caught:
            Mission.from_items(items, flavour="px4")
        assert str(caught.value) == message

    @pytest.mark.parametrize("frame", [Frame.GLOBAL, Frame.GLOBAL_RELATIVE_ALT, Frame.MISSION, 1])
    def test_params_5_to_7_without_a_position_are_not_checked_as_one(self, frame: int) -> None:
        # NAV_SCRIPT_TIME's arguments 150 and -400 and a p7 of NaN or 20 km are no position.
        for z in (NAN, 20_000.0):
            script = item(0, frame=frame, command=NAV_SCRIPT_TIME, x=150, y=-400, z=z)
            assert Mission.from_items([script], flavour="px4").items == (script,)

    def test_a_local_position_is_metres_not_degrees(self) -> None:
        local = item(0, frame=1, x=2_000_000_000, y=-2_000_000_000, z=-50_000.0)  # 200 km NED
        assert Mission.from_items([local], flavour="px4").items == (local,)

    def test_a_latitude_beyond_int32_is_refused_as_a_latitude(self) -> None:
        with pytest.raises(MissionError) as caught:
            Mission.from_items([item(0, x=3_000_000_000)], flavour="px4")
        assert str(caught.value) == "mission.items[0].x: latitude 300.0 is outside [-90, 90]"

    def test_an_ardupilot_mission_starts_with_a_global_home(self) -> None:
        with pytest.raises(MissionError) as caught:
            Mission.from_items([item(0, frame=Frame.MISSION)], flavour="ardupilot")
        assert str(caught.value) == (
            "mission.items[0].frame: an ardupilot mission's item 0 is home, "
            "in a global frame (e.g. GLOBAL, 0); got 2"
        )
        with pytest.raises(MissionError) as caught:
            Mission.from_items([item(0, command=NAV_SCRIPT_TIME)], flavour="ardupilot")
        assert str(caught.value) == (
            "mission.items[0].command: an ardupilot mission's item 0 is home, a command with a "
            "position (e.g. NAV_WAYPOINT, 16); got 42702"
        )
        # In frame 3 too, as ArduPilot's own autotest missions have it (ArduPilot replaces it).
        assert Mission.from_items([item(0, x=-272744390)]).home == Origin(-27.274439, 1e-7, 10)

    def test_an_ardupilot_home_is_item_0(self) -> None:
        mission = square_mission(flavour="ardupilot")
        assert Mission.from_items(mission.items).home == ZURICH
        with pytest.raises(MissionError, match=r"^mission.home: .* differs from item 0"):
            Mission.from_items(mission.items, home=Origin(47.0, 8.0, 0.0))

    def test_home_is_kept_as_the_wire_carries_it(self) -> None:
        mission = Mission.from_items(
            [], flavour="px4", home=Origin(47.123456789, 8.98765432123, 500.123456)
        )
        # Exact: as documented, the home is quantised as the wire does it (int32 over 1e7 is one
        # correctly rounded division; the altitude one float32 rounding).
        assert mission.home == Origin(47.1234568, 8.9876543, float(np.float32(500.123456)))

    def test_an_empty_or_homeless_px4_mission_is_valid(self) -> None:
        assert Mission.from_items([], flavour="px4").home is None
        assert Mission.from_items([], flavour="ardupilot").items == ()

    def test_properties(self) -> None:
        mission = square_mission(speed_mps=4.0, flavour="px4")
        assert mission.mission_type == MissionType.MISSION
        assert mission.speed_mps == 4.0
        assert square_mission().speed_mps is None

    def test_check_capacity(self) -> None:
        mission = square_mission()  # 7 items
        mission.check_capacity(7)
        with pytest.raises(MissionError, match=r"^mission: 7 items exceed the capacity of 6$"):
            mission.check_capacity(6)

    def test_equality_holds_through_nan(self) -> None:
        # Exact: the same build of the same inputs, twice (determinism).
        assert square_mission(speed_mps=3.0) == square_mission(speed_mps=3.0)
        assert square_mission(speed_mps=3.0) != square_mission(speed_mps=3.5)


class TestDiffItems:
    def test_equal_missions_have_no_differences(self) -> None:
        mission = square_mission()  # its yaws are NaN
        assert diff_items(mission.items, square_mission().items) == []

    def test_each_differing_field_is_named(self) -> None:
        sent = square_mission(flavour="px4").items
        received = list(sent)
        received[2] = item(2, param2=5.0, param4=0.0, x=sent[2].x, y=sent[2].y + 3, z=30.0)
        assert diff_items(sent, received) == [
            "seq 2: param2 sent 2.0, received 5.0",
            "seq 2: param4 sent nan, received 0.0",
            f"seq 2: y sent {sent[2].y}, received {sent[2].y + 3}",
        ]

    def test_missing_items_are_counted_and_the_rest_compared(self) -> None:
        sent = square_mission().items
        assert diff_items(sent, sent[:-2]) == ["item count: sent 7, received 5"]

    def test_ardupilot_home_can_be_left_out(self) -> None:
        sent = square_mission().items
        moved_home = (
            MissionItem(seq=0, frame=0, command=16, current=1, x=1, y=2, z=3.0),
            *sent[1:],
        )
        assert len(diff_items(sent, moved_home)) == 3
        assert diff_items(sent, moved_home, ignore_home=True) == []

    def test_fields_can_be_ignored(self) -> None:
        sent = square_mission().items
        received = [i.with_seq(i.seq) for i in sent]
        received[0] = MissionItem(**{**item_to_fields(sent[0]), "current": 0})
        assert diff_items(sent, received) == ["seq 0: current sent 1, received 0"]
        assert diff_items(sent, received, ignore={"current"}) == []
        with pytest.raises(MissionError, match=r"^ignore: not MissionItem fields: \['colour'\]$"):
            diff_items(sent, received, ignore={"colour"})


def item_to_fields(value: MissionItem) -> dict:
    return {name: getattr(value, name) for name in MissionItem.__dataclass_fields__}


items_strategy = sendable_items(st.integers(0, 65_535), [0, 2, 3])


class TestDictionaries:
    @settings(derandomize=True, deadline=None, max_examples=200)
    @given(value=items_strategy)
    def test_an_item_survives_json(self, value: MissionItem) -> None:
        text = json.dumps(item_to_dict(value), allow_nan=False)
        assert item_from_dict(json.loads(text)) == value

    def test_the_dict_names_mission_item_int_fields_and_degrees(self) -> None:
        data = item_to_dict(square_mission(flavour="px4").items[1])
        assert data == {
            "seq": 1,
            "frame": 3,
            "command": 16,
            "current": 0,
            "autocontinue": 1,
            "param1": 0.0,
            "param2": 2.0,
            "param3": 0.0,
            "param4": None,
            "x": 473977507,
            "y": 85456074,
            "z": 30.0,
            "mission_type": 0,
            "lat": 47.3977507,
            "lon": 8.5456074,
        }

    def test_compact_floats_keep_the_float32(self) -> None:
        value = MissionItem(seq=0, frame=2, command=178, param2=0.1)
        assert item_to_dict(value)["param2"] == 0.1  # not 0.10000000149011612
        assert item_from_dict(item_to_dict(value)).param2 == value.param2

    @pytest.mark.parametrize("flavour", ["ardupilot", "px4"])
    def test_a_mission_survives_json(self, flavour: str) -> None:
        mission = square_mission(flavour=flavour, speed_mps=5.5, end="land")
        data = json.loads(json.dumps(mission_to_dict(mission), allow_nan=False))
        assert data["speed_mps"] == 5.5
        assert data["home"] == {"lat": 47.3977507, "lon": 8.5456074, "alt_m": 488.0}
        assert mission_from_dict(data) == mission

    @pytest.mark.parametrize(
        ("change", "message"),
        [
            ({"x": 1.5}, "mission.items[0].x: expected an integer, got 1.5"),
            ({"frame": True}, "mission.items[0].frame: expected an integer, got True"),
            ({"param1": "1"}, "mission.items[0].param1: expected a number or null, got '1'"),
            ({"z": 1e39}, "mission.items[0].z: 1e+39 is outside the float32 range of MAVLink"),
            ({"x": 1_000_000_000}, "mission.items[0].x: latitude 100.0 is outside [-90, 90]"),
        ],
    )
    def test_bad_item_dicts_are_named(self, change: dict, message: str) -> None:
        data = mission_to_dict(square_mission(flavour="px4"))
        data["items"][0].update(change)
        with pytest.raises(MissionError) as caught:
            mission_from_dict(data)
        assert str(caught.value) == message

    def test_a_missing_item_key_is_named(self) -> None:
        data = mission_to_dict(square_mission(flavour="px4"))
        del data["items"][2]["param3"]
        with pytest.raises(MissionError, match=r"^mission.items\[2\].param3: missing$"):
            mission_from_dict(data)

    def test_optional_item_keys_have_defaults(self) -> None:
        data = {
            "seq": 0,
            "frame": 2,
            "command": 20,
            "param1": 0,
            "param2": 0,
            "param3": 0,
            "param4": 0,
            "x": 0,
            "y": 0,
            "z": 0,
        }
        assert item_from_dict(data) == MissionItem(seq=0, frame=2, command=20)

    @pytest.mark.parametrize(
        ("data", "message"),
        [
            ([], "mission: expected an object, got list"),
            ({"items": {}}, "mission.items: expected a list, got {}"),
            (
                {"items": [], "home": {"lat": 1}},
                "mission.home: expected {lat, lon, alt_m} or null, got {'lat': 1}",
            ),
            (
                {"items": [], "flavour": "px4", "home": {"lat": 95, "lon": 0, "alt_m": 0}},
                "mission.home.lat: must be within [-90, 90] degrees, got 95.0",
            ),
            (
                {"items": [], "flavour": "apm"},
                "mission.flavour: expected 'ardupilot' or 'px4', got 'apm'",
            ),
        ],
    )
    def test_bad_mission_dicts_are_named(self, data: object, message: str) -> None:
        with pytest.raises(MissionError) as caught:
            mission_from_dict(data)  # type: ignore[arg-type]
        assert str(caught.value) == message
