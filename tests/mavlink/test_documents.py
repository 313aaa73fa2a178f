"""Missions as plain JSON-ready data: every item survives JSON, the keys are MISSION_ITEM_INT's,
every bad key is named."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mavlink.mission import (
    MissionError,
    item_from_dict,
    item_to_dict,
    mission_from_dict,
    mission_to_dict,
)
from mavlink.mission.items import MissionItem

from .conftest import sendable_items, square_mission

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

    def test_the_keys_are_the_integers_then_the_floats_then_degrees(self) -> None:
        item = square_mission(flavour="px4", speed_mps=5.5).items[1]
        assert list(item_to_dict(item)) == [
            "seq",
            "frame",
            "command",
            "current",
            "autocontinue",
            "x",
            "y",
            "mission_type",
            "param1",
            "param2",
            "param3",
            "param4",
            "z",
            "lat",
            "lon",
        ]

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
                "mission.home.lat: latitude 95.0 is outside [-90, 90]",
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
