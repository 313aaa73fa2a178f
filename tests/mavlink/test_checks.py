"""What an item and a mission's inputs may hold: every integer field up to what its wire type
carries (pymavlink's definition is the oracle), positions on the globe, params finite or NaN;
each refusal names the field and says why."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mavlink.errors import InvalidMission
from mavlink.mission.checks import (
    MissionError,
    check_float32,
    check_item,
    finite_number,
    is_integer,
    is_number,
    within,
)
from mavlink.mission.geo import GeoError
from mavlink.mission.items import INT_FIELDS, MissionItem
from mavlink.mission.wire import item_message
from mavlink.protocol.link import mavlink

from .conftest import C_TYPE_RANGES, WIRE_TYPES, sendable_items

#: The flags MAVLink defines as booleans (0 or 1), and the type: MISSION, FENCE or RALLY.
_NARROWER = {"current": (0, 1), "autocontinue": (0, 1), "mission_type": (0, 2)}
#: Each integer field's range: its wire type's, or the narrower one MAVLink gives it.
BOUNDS = {name: _NARROWER.get(name, C_TYPE_RANGES[WIRE_TYPES[name]]) for name in INT_FIELDS}


def plain(**fields: float) -> MissionItem:
    """A DO_CHANGE_SPEED in frame MISSION: params 5 to 7 are plain numbers, no position."""
    return MissionItem(**{"seq": 0, "frame": 2, "command": 178, **fields})  # type: ignore[arg-type]


def refusal(item: MissionItem, field: str = "mission.items[0]") -> str:
    with pytest.raises(MissionError) as caught:
        check_item(item, field)
    return str(caught.value)


class TestItemFields:
    @pytest.mark.parametrize("name", INT_FIELDS)
    def test_each_integer_field_holds_its_whole_range_and_no_more(self, name: str) -> None:
        low, high = BOUNDS[name]
        for value in (low, high):
            item = plain(**{name: value})
            check_item(item, "mission.items[0]")
            item_message(mavlink.MAVLink(None), item, 1, 1).pack(mavlink.MAVLink(None))
        for value in (low - 1, high + 1):
            message = refusal(plain(**{name: value}))
            assert message.startswith(f"mission.items[0].{name}: ")
            assert str(value) in message

    @pytest.mark.parametrize("name", ["param1", "param2", "param3", "param4", "z"])
    def test_params_are_finite_or_nan_for_unset(self, name: str) -> None:
        check_item(plain(**{name: math.nan}), "item")
        for value in (math.inf, -math.inf):
            assert refusal(plain(**{name: value}), "item") == (
                f"item.{name}: must be finite, or NaN for unset"
            )

    @pytest.mark.parametrize(
        ("fields", "message"),
        [
            ({"x": 900_000_001}, "item.x: latitude 90.0000001 is outside [-90, 90]"),
            ({"y": -1_800_000_001}, "item.y: longitude -180.0000001 is outside [-180, 180]"),
            ({"z": 10_000.5}, "item.z: altitude 10000.5 m is outside [-500, 10000] m"),
            ({"z": math.nan}, "item.z: altitude nan m is outside [-500, 10000] m"),
            ({"x": 3_000_000_000}, "item.x: latitude 300.0 is outside [-90, 90]"),
        ],
    )
    def test_a_position_is_on_the_globe_and_at_a_sane_altitude(
        self, fields: dict, message: str
    ) -> None:
        waypoint = MissionItem(**{"seq": 0, "frame": 3, "command": 16, **fields})
        assert refusal(waypoint, "item") == message

    @settings(derandomize=True, deadline=None, max_examples=200)
    @given(item=sendable_items(st.integers(0, 65_535), [0, 1, 2, 3, 5, 6, 10, 11]))
    def test_every_sendable_item_passes_and_packs(self, item: MissionItem) -> None:
        check_item(item, "item")
        item_message(mavlink.MAVLink(None), item, 1, 1).pack(mavlink.MAVLink(None))


class TestNumbers:
    @pytest.mark.parametrize("value", [0, -3, 2.5, np.float32(1.5), np.int64(7)])
    def test_real_numbers(self, value: object) -> None:
        assert is_number(value)
        assert finite_number(value, "f") == float(value)  # type: ignore[arg-type]

    @pytest.mark.parametrize("value", [True, "3", None, [1.0], 1j])
    def test_what_is_no_number_is_named(self, value: object) -> None:
        assert not is_number(value)
        with pytest.raises(MissionError) as caught:
            finite_number(value, "mission.speed_mps")
        assert str(caught.value) == f"mission.speed_mps: expected a number, got {value!r}"

    @pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
    def test_one_message_for_a_number_that_is_not_finite(self, value: float) -> None:
        for error in (MissionError, GeoError):
            with pytest.raises(error) as caught:
                finite_number(value, "origin.lat", error)
            assert str(caught.value) == f"origin.lat: must be a finite number, got {value!r}"
            assert isinstance(caught.value, InvalidMission)

    def test_integers_are_ints_but_not_bools(self) -> None:
        assert is_integer(3)
        assert not is_integer(True)
        assert not is_integer(3.0)

    def test_within_names_what_and_the_bounds(self) -> None:
        assert within(5.0, "f", "altitude", (-500.0, 10_000.0), unit=" m") == 5.0
        with pytest.raises(MissionError) as caught:
            within(-501.0, "f", "altitude", (-500.0, 10_000.0), unit=" m")
        assert str(caught.value) == "f: altitude -501.0 m is outside [-500, 10000] m"

    def test_float32_range(self) -> None:
        assert check_float32(3.4028235e38, "p") == 3.4028235e38
        assert math.isinf(check_float32(math.inf, "p"))
        with pytest.raises(MissionError) as caught:
            check_float32(-1e39, "mission.items[1].param2")
        assert str(caught.value) == (
            "mission.items[1].param2: -1e+39 is outside the float32 range of MAVLink"
        )
