"""Comparing item lists: one comparison (compare_items), in words for people (diff_items)."""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mavlink.mission import MissionError, diff_items
from mavlink.mission.diff import ItemDifference, compare_items
from mavlink.mission.items import FIELDS, MissionItem

from .conftest import sendable_items, square_mission, waypoint


class TestDiffItems:
    def test_equal_missions_have_no_differences(self) -> None:
        mission = square_mission()  # its yaws are NaN
        assert diff_items(mission.items, square_mission().items) == []

    def test_each_differing_field_is_named(self) -> None:
        sent = square_mission(flavour="px4").items
        received = list(sent)
        received[2] = waypoint(2, param2=5.0, param4=0.0, x=sent[2].x, y=sent[2].y + 3, z=30.0)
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
        received = list(sent)
        received[0] = dataclasses.replace(sent[0], current=0)
        assert diff_items(sent, received) == ["seq 0: current sent 1, received 0"]
        assert diff_items(sent, received, ignore={"current"}) == []
        with pytest.raises(MissionError, match=r"^ignore: not MissionItem fields: \['colour'\]$"):
            diff_items(sent, received, ignore={"colour"})


item_lists = st.lists(sendable_items(st.just(0), [0, 2, 3]), max_size=8).map(
    lambda items: [dataclasses.replace(item, seq=seq) for seq, item in enumerate(items)]
)


def other(value: float) -> float:
    """A value that differs from ``value`` as a float32 does (NaN included)."""
    if isinstance(value, int):
        return value + 1
    return 1.0 if math.isnan(value) or value == 0 else 0.0


class TestCompareItems:
    @settings(derandomize=True, deadline=None, max_examples=100)
    @given(items=item_lists)
    def test_a_list_is_the_same_as_a_copy_of_itself(self, items: list[MissionItem]) -> None:
        assert compare_items(items, [dataclasses.replace(item) for item in items]) == []

    @settings(derandomize=True, deadline=None, max_examples=200)
    @given(items=item_lists.filter(bool), data=st.data())
    def test_a_changed_field_is_the_one_named(self, items: list[MissionItem], data) -> None:
        seq = data.draw(st.integers(0, len(items) - 1))
        name = data.draw(st.sampled_from([n for n in FIELDS if n != "seq"]))
        changed = list(items)
        changed[seq] = dataclasses.replace(items[seq], **{name: other(getattr(items[seq], name))})
        assert compare_items(items, changed) == [
            ItemDifference(seq, items[seq], changed[seq], (name,))
        ]
        assert compare_items(items, changed, ignore={name}) == []

    def test_an_item_one_side_lacks_has_no_fields(self) -> None:
        items = square_mission().items
        assert compare_items(items[:2], items[:3]) == [ItemDifference(2, None, items[2], ())]
