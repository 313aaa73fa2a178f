"""The mission builder: item sequences for every option, positions checked against an
independent geodesic oracle through the wire's integer degrees, every bad input with its
message."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from pymap3d.vincenty import vdist

from mavlink.errors import InvalidMission
from mavlink.mission import Mission, MissionError, build_mission
from mavlink.mission.geo import Origin, geodetic_to_enu
from mavlink.mission.items import Command, Frame, MissionItem, MissionType

from .conftest import SQUARE, ZURICH, square_mission

WIRE_TOLERANCE_M = 0.01  # 1e-7 degree on the wire is 1.1 cm at most; half of it by rounding
NAN = math.nan

# Items and parameters compare exactly (==) in this file, and rightly: an item holds lat/lon as
# the wire's int32 and params and z as float32, and every float compared is a caller's value
# float32 holds exactly (30, 7.25, 3.5, ...), a sum of such, or a position on the 1e-7 degree grid.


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


def placed_waypoints(max_lat: float, extent_m: float, most: int) -> dict:
    """Strategies for ``@given``: an origin's latitude and longitude, a rotation, and 2 to
    ``most`` waypoints within ``extent_m`` of the origin."""
    return {
        "lat": st.floats(-max_lat, max_lat),
        "lon": st.floats(-180, 180),
        "rotation": st.floats(-360, 360),
        "waypoints": st.integers(2, most).flatmap(
            lambda n: arrays(np.float64, (n, 2), elements=st.floats(-extent_m, extent_m))
        ),
    }


def flown(waypoints: np.ndarray, origin: Origin, rotation: float) -> tuple[MissionItem, ...]:
    """The items of the waypoints alone (px4, no takeoff, no end): one per waypoint."""
    return build_mission(
        waypoints,
        origin,
        altitude_m=50.0,
        rotation_deg=rotation,
        flavour="px4",
        takeoff=False,
        end="none",
    ).items


class TestPositions:
    @settings(derandomize=True, deadline=None, max_examples=60)
    @given(**placed_waypoints(85, 35_000, 12))
    def test_waypoints_survive_the_wire_within_a_centimetre(
        self, lat: float, lon: float, rotation: float, waypoints: np.ndarray
    ) -> None:
        origin = Origin(lat, lon, 100.0)
        items = flown(waypoints, origin, rotation)
        latlon = np.array([[item.lat_deg, item.lon_deg] for item in items])
        back = geodetic_to_enu(latlon, origin, rotation_deg=rotation)
        assert np.max(np.hypot(*(back - waypoints).T)) < WIRE_TOLERANCE_M

    @settings(derandomize=True, deadline=None, max_examples=60)
    @given(**placed_waypoints(80, 1_000, 8))
    def test_leg_lengths_match_the_geodesic_oracle(
        self, lat: float, lon: float, rotation: float, waypoints: np.ndarray
    ) -> None:
        items = flown(waypoints, Origin(lat, lon, 0.0), rotation)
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
