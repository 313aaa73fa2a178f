"""The mission item: the fields MISSION_ITEM_INT has, in its order and of its types (pymavlink's
definition is the oracle); the values stored as the wire carries them; equality through NaN."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mavlink.mission.items import (
    FIELDS,
    FLOAT_FIELDS,
    INT_FIELDS,
    MAX_ITEMS,
    STORED_TYPES,
    Frame,
    MissionItem,
    MissionType,
)
from mavlink.protocol.link import mavlink

from .conftest import C_TYPE_RANGES, ITEM_FIELDS, WIRE_TYPES, exact, exact_fields, sendable_items

items = sendable_items(st.integers(0, 65_535), [0, 2, 3, 6])


class TestFields:
    def test_the_fields_are_mission_item_ints_in_its_order(self) -> None:
        assert FIELDS == ITEM_FIELDS

    def test_the_float_fields_are_the_wires_floats_and_the_rest_its_integers(self) -> None:
        assert tuple(n for n in FIELDS if WIRE_TYPES[n] == "float") == FLOAT_FIELDS
        assert tuple(n for n in FIELDS if WIRE_TYPES[n] in C_TYPE_RANGES) == INT_FIELDS
        assert set(FLOAT_FIELDS) | set(INT_FIELDS) == set(FIELDS)

    def test_max_items_is_what_a_mission_count_can_count(self) -> None:
        count_type = dict(
            zip(
                mavlink.MAVLink_mission_count_message.fieldnames,
                mavlink.MAVLink_mission_count_message.fieldtypes,
                strict=True,
            )
        )["count"]
        assert C_TYPE_RANGES[count_type][1] == MAX_ITEMS

    def test_the_stored_types_are_every_mission_type_but_all(self) -> None:
        defined = {
            value
            for value, entry in mavlink.enums["MAV_MISSION_TYPE"].items()
            if not entry.name.endswith("ENUM_END")
        }
        assert set(STORED_TYPES) == defined - {MissionType.ALL}


class TestValues:
    def test_params_and_z_are_stored_as_the_float32_the_wire_carries(self) -> None:
        item = MissionItem(seq=0, frame=2, command=178, param2=0.1, z=1 / 3)
        assert exact(item.param2) == exact(float(np.float32(0.1)))
        assert exact(item.z) == exact(float(np.float32(1 / 3)))

    def test_integer_fields_are_stored_as_plain_integers(self) -> None:
        item = MissionItem(
            seq=np.int64(3), frame=Frame.GLOBAL_RELATIVE_ALT, command=16, x=np.int32(5), y=True
        )
        assert [type(getattr(item, name)) for name in INT_FIELDS] == [int] * len(INT_FIELDS)
        assert (item.seq, item.frame, item.x, item.y) == (3, 3, 5, 1)

    def test_a_param_no_float32_holds_is_refused(self) -> None:
        with pytest.raises(OverflowError):
            MissionItem(seq=0, frame=2, command=178, param2=1e39)

    def test_latitude_and_longitude_in_degrees(self) -> None:
        item = MissionItem(seq=0, frame=3, command=16, x=473977507, y=-85456074)
        assert (item.lat_deg, item.lon_deg) == (47.3977507, -8.5456074)

    def test_with_seq_renumbers_only(self) -> None:
        item = MissionItem(seq=4, frame=3, command=16, param4=math.nan, x=1, y=2, z=3.0)
        assert item.with_seq(7) == dataclasses.replace(item, seq=7)
        assert item.with_seq(7).seq == 7

    @settings(derandomize=True, deadline=None, max_examples=200)
    @given(item=items)
    def test_an_item_remade_from_its_fields_is_the_same_bits(self, item: MissionItem) -> None:
        remade = MissionItem(**{name: getattr(item, name) for name in FIELDS})
        assert exact_fields(remade) == exact_fields(item)


class TestEquality:
    def test_nan_equals_nan_so_an_unset_param_stays_equal(self) -> None:
        a = MissionItem(seq=0, frame=3, command=16, param4=math.nan)
        b = MissionItem(seq=0, frame=3, command=16, param4=float("nan"))
        assert a == b
        assert hash(a) == hash(b)

    def test_every_field_counts(self) -> None:
        a = MissionItem(seq=0, frame=3, command=16)
        for name in FIELDS:
            value = getattr(a, name)
            changed = dataclasses.replace(a, **{name: value + 1})
            assert changed != a, name

    def test_an_item_is_no_tuple(self) -> None:
        item = MissionItem(seq=0, frame=3, command=16)
        assert item != dataclasses.astuple(item)

    @settings(derandomize=True, deadline=None, max_examples=200)
    @given(item=items)
    def test_equal_items_hash_alike(self, item: MissionItem) -> None:
        copy = dataclasses.replace(item)
        assert copy == item
        assert hash(copy) == hash(item)
