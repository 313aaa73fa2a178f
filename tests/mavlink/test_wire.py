"""An item on the wire: every row of :mod:`mavlink.mission.wire`'s table of what x and y carry,
and round trips through pymavlink's own encoder and decoder, for MISSION_ITEM_INT and for the
legacy float MISSION_ITEM (whose x/y carry params 5/6 unscaled)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mavlink.mission.items import MissionItem
from mavlink.mission.wire import (
    DEG_E7,
    GLOBAL_FRAMES,
    LOCAL_FRAMES,
    METRE_E4,
    POSITION_COMMANDS,
    has_global_position,
    item_from_message,
    item_message,
    wire_xy,
    xy_scale,
    xy_to_wire,
)
from mavlink.protocol.link import mavlink

from .conftest import exact_fields, item_fields, sendable_items

GLOBAL = [0, 3, 5, 6, 10, 11]
LOCAL = [1, 4, 7, 8, 9, *range(12, 22)]
MISSION_FRAME = 2
UNKNOWN_FRAME = 99

_BY_NAME = {entry.name: value for value, entry in mavlink.enums["MAV_CMD"].items()}


def commands(*names: str) -> list[int]:
    return [_BY_NAME[f"MAV_CMD_{name}"] for name in names]


#: The docstring's families: commands whose params 5/6 are a position, and some that are not.
POSITIONS = [
    *commands(
        "NAV_WAYPOINT",
        "NAV_LOITER_UNLIM",
        "NAV_LOITER_TURNS",
        "NAV_LOITER_TIME",
        "NAV_LOITER_TO_ALT",
        "NAV_LAND",
        "NAV_TAKEOFF",
        "NAV_VTOL_TAKEOFF",
        "NAV_VTOL_LAND",
        "NAV_SPLINE_WAYPOINT",
        "NAV_PAYLOAD_PLACE",
        "NAV_ROI",
        "DO_SET_ROI",
        "DO_SET_ROI_LOCATION",
        "DO_SET_HOME",
        "DO_LAND_START",
        "DO_REPOSITION",
        "WAYPOINT_USER_1",
        "SPATIAL_USER_1",
    ),
    *(5000, 5001, 5002, 5003, 5004, 5100),
]
PLAIN = [
    *commands(
        "NAV_RETURN_TO_LAUNCH",
        "NAV_DELAY",
        "NAV_SCRIPT_TIME",
        "DO_CHANGE_SPEED",
        "DO_JUMP",
        "DO_SET_SERVO",
        "DO_SET_RELAY",
        "DO_DIGICAM_CONTROL",
        "DO_MOUNT_CONTROL",
        "SET_CAMERA_MODE",
        "IMAGE_START_CAPTURE",
        "CONDITION_DELAY",
        "CONDITION_YAW",
    ),
    60_000,  # unknown to the dialect
]


class TestTable:
    def test_the_frame_families(self) -> None:
        assert sorted(GLOBAL_FRAMES) == GLOBAL
        assert sorted(LOCAL_FRAMES) == LOCAL

    def test_the_command_families(self) -> None:
        assert set(POSITIONS) <= POSITION_COMMANDS
        assert not set(PLAIN) & POSITION_COMMANDS

    @pytest.mark.parametrize("frame", GLOBAL)
    def test_a_global_position_is_degrees_e7(self, frame: int) -> None:
        assert {xy_scale(frame, command) for command in POSITIONS} == {DEG_E7}
        assert all(has_global_position(frame, command) for command in POSITIONS)

    @pytest.mark.parametrize("frame", LOCAL)
    def test_a_local_position_is_metres_e4(self, frame: int) -> None:
        assert {xy_scale(frame, command) for command in POSITIONS} == {METRE_E4}
        assert not any(has_global_position(frame, command) for command in POSITIONS)

    @pytest.mark.parametrize("frame", [MISSION_FRAME, UNKNOWN_FRAME])
    def test_frame_mission_or_any_other_carries_the_value(self, frame: int) -> None:
        assert {xy_scale(frame, command) for command in [*POSITIONS, *PLAIN]} == {1}
        assert not any(has_global_position(frame, command) for command in POSITIONS)

    @pytest.mark.parametrize("frame", [*GLOBAL, *LOCAL, MISSION_FRAME])
    def test_a_command_without_a_position_carries_the_value(self, frame: int) -> None:
        assert {xy_scale(frame, command) for command in PLAIN} == {1}

    def test_scaled_values_go_to_the_nearest_unit_and_plain_ones_toward_zero(self) -> None:
        assert xy_to_wire(47.39775075, DEG_E7) == 473977508
        assert xy_to_wire(-8.54560745, DEG_E7) == -85456074
        assert xy_to_wire(-12.34567, METRE_E4) == -123457
        assert (xy_to_wire(2.9, 1), xy_to_wire(-2.9, 1)) == (2, -2)

    def test_a_fraction_the_wire_cannot_carry_is_said(self) -> None:
        assert wire_xy(47.5, 3, 16, "x") == (475000000, None)
        assert wire_xy(150.0, 3, 42702, "x") == (150, None)
        assert wire_xy(2.5, 3, 42702, "y") == (
            2,
            "2.5 goes on the wire as the integer 2 (MISSION_ITEM_INT.y): command 42702 has no "
            "position in params 5/6",
        )
        assert wire_xy(-0.5, 2, 16, "x")[1] == (
            "-0.5 goes on the wire as the integer 0 (MISSION_ITEM_INT.x): params 5/6 are no "
            "position in frame 2"
        )


def through_pymavlink(msg: object) -> object:
    """``msg`` packed by one pymavlink codec and parsed back by another."""
    sender, receiver = mavlink.MAVLink(None, 255, 190), mavlink.MAVLink(None, 1, 1)
    (parsed,) = receiver.parse_buffer(msg.pack(sender))  # type: ignore[attr-defined]
    return parsed


every_item = sendable_items(st.integers(0, 65_535), [*GLOBAL, *LOCAL, MISSION_FRAME]).flatmap(
    lambda item: st.sampled_from([0, 1, 2]).map(lambda t: _with_type(item, t))
)


def _with_type(item: MissionItem, mission_type: int) -> MissionItem:
    return MissionItem(**(item_fields(item) | {"mission_type": mission_type}))


class TestRoundTrips:
    @settings(derandomize=True, deadline=None, max_examples=300)
    @given(item=every_item)
    def test_mission_item_int_round_trips_bit_for_bit(self, item: MissionItem) -> None:
        msg = item_message(mavlink.MAVLink(None), item, 1, 1)
        parsed = through_pymavlink(msg)
        assert parsed.get_type() == "MISSION_ITEM_INT"
        assert (parsed.target_system, parsed.target_component) == (1, 1)
        assert exact_fields(item_from_message(parsed)) == exact_fields(item)

    @settings(derandomize=True, deadline=None, max_examples=300)
    @given(item=every_item)
    def test_legacy_mission_item_carries_params_5_and_6_unscaled(self, item: MissionItem) -> None:
        scale = xy_scale(item.frame, item.command)
        legacy = mavlink.MAVLink(None).mission_item_encode(
            1, 1, **item_fields(item, x=item.x / scale, y=item.y / scale)
        )
        parsed = through_pymavlink(legacy)
        assert parsed.get_type() == "MISSION_ITEM"
        got = item_from_message(parsed)
        # The legacy x/y are float32: the wire's integer is what their float32 scales to.
        for name in ("x", "y"):
            carried = float(np.float32(getattr(item, name) / scale))
            expected = round(carried * scale) if scale != 1 else math.trunc(carried)
            assert getattr(got, name) == expected
        assert exact_fields(MissionItem(**item_fields(got, x=item.x, y=item.y))) == exact_fields(
            item
        )

    @pytest.mark.parametrize("value", [math.nan, math.inf])
    def test_a_legacy_plain_value_with_no_integer_is_zero(self, value: float) -> None:
        legacy = mavlink.MAVLink(None).mission_item_encode(
            1, 1, 0, 2, 178, 0, 1, 1.0, 5.0, -1.0, 0.0, value, value, 0.0, 0
        )
        got = item_from_message(through_pymavlink(legacy))
        assert (got.x, got.y) == (0, 0)
