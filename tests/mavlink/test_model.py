"""The Mission value: every item checked as it is made (the field and the reason named),
ArduPilot's home at item 0, the home quantised as the wire carries it, capacity."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mavlink.mission import Mission, MissionError
from mavlink.mission.geo import Origin
from mavlink.mission.items import Frame, MissionItem, MissionType

from .conftest import ZURICH, square_mission, waypoint

NAN = math.nan
NAV_SCRIPT_TIME = 42702  # ArduPilot: params 5/6 are script arguments, not a position


class TestMissionValue:
    @pytest.mark.parametrize(
        ("items", "message"),
        [
            (
                [waypoint(0), waypoint(2)],
                "mission.items[1].seq: expected 1 (contiguous from 0), got 2",
            ),
            (
                [waypoint(0), waypoint(1, mission_type=1)],
                "mission.items[1].mission_type: 1 differs from item 0's 0",
            ),
            (
                [waypoint(0, x=910_000_000)],
                "mission.items[0].x: latitude 91.0 is outside [-90, 90]",
            ),
            (
                [waypoint(0, y=-1_800_000_001)],
                "mission.items[0].y: longitude -180.0000001 is outside [-180, 180]",
            ),
            ([waypoint(0, z=NAN)], "mission.items[0].z: altitude nan m is outside [-500, 10000] m"),
            (
                [waypoint(0, z=10_500.0)],
                "mission.items[0].z: altitude 10500.0 m is outside [-500, 10000] m",
            ),
            ([waypoint(0, frame=300)], "mission.items[0].frame: 300 is outside [0, 255]"),
            (
                [waypoint(0, command=70_000)],
                "mission.items[0].command: 70000 is outside [0, 65535]",
            ),
            ([waypoint(0, current=2)], "mission.items[0].current: 2 is outside [0, 1]"),
            (
                [waypoint(0, frame=2, x=2**31)],
                "mission.items[0].x: 2147483648 is outside [-2147483648, 2147483647]",
            ),
            (
                [waypoint(0, param3=math.inf)],
                "mission.items[0].param3: must be finite, or NaN for unset",
            ),
            (
                [waypoint(0, frame=2, z=-math.inf)],
                "mission.items[0].z: must be finite, or NaN for unset",
            ),
            (
                [waypoint(0, mission_type=255)],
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
            script = waypoint(0, frame=frame, command=NAV_SCRIPT_TIME, x=150, y=-400, z=z)
            assert Mission.from_items([script], flavour="px4").items == (script,)

    def test_a_local_position_is_metres_not_degrees(self) -> None:
        local = waypoint(0, frame=1, x=2_000_000_000, y=-2_000_000_000, z=-50_000.0)  # 200 km NED
        assert Mission.from_items([local], flavour="px4").items == (local,)

    def test_a_latitude_beyond_int32_is_refused_as_a_latitude(self) -> None:
        with pytest.raises(MissionError) as caught:
            Mission.from_items([waypoint(0, x=3_000_000_000)], flavour="px4")
        assert str(caught.value) == "mission.items[0].x: latitude 300.0 is outside [-90, 90]"

    def test_an_ardupilot_mission_starts_with_a_global_home(self) -> None:
        with pytest.raises(MissionError) as caught:
            Mission.from_items([waypoint(0, frame=Frame.MISSION)], flavour="ardupilot")
        assert str(caught.value) == (
            "mission.items[0].frame: an ardupilot mission's item 0 is home, "
            "in a global frame (e.g. GLOBAL, 0); got 2"
        )
        with pytest.raises(MissionError) as caught:
            Mission.from_items([waypoint(0, command=NAV_SCRIPT_TIME)], flavour="ardupilot")
        assert str(caught.value) == (
            "mission.items[0].command: an ardupilot mission's item 0 is home, a command with a "
            "position (e.g. NAV_WAYPOINT, 16); got 42702"
        )
        # In frame 3 too, as ArduPilot's own autotest missions have it (ArduPilot replaces it).
        assert Mission.from_items([waypoint(0, x=-272744390)]).home == Origin(-27.274439, 1e-7, 10)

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
