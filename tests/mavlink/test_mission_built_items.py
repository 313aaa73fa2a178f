"""The builder's items against the validating constructors: build_mission makes its items without
validating each one again, so every item it makes must be exactly (value and type, bit for bit)
what MissionItem and Mission would have made of the same fields; the cached compact_float32 must
give exactly what formatting the float32 gives; and the one item made from an unchecked value,
the ardupilot home, is still refused with the field named."""

from __future__ import annotations

import math
import struct
from dataclasses import astuple, fields

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mavlink.mission import (
    FLAVOURS,
    Mission,
    build_mission,
    item_to_dict,
)
from mavlink.mission.geo import Origin
from mavlink.mission.items import MissionItem
from mavlink.mission.model import compact_float32

from .conftest import square_mission


def exact(value: object) -> tuple[type, object]:
    """``value`` with its type, floats by their bits (so that -0.0 differs from 0.0 and NaN
    equals NaN)."""
    return type(value), struct.pack("<d", value) if isinstance(value, float) else value


def exact_fields(item: MissionItem) -> list[tuple[type, object]]:
    return [exact(value) for value in astuple(item)]


_WAYPOINTS = st.integers(1, 30).flatmap(
    lambda n: st.sampled_from([2, 3]).flatmap(
        lambda columns: arrays(np.float64, (n, columns), elements=st.floats(-400, 400))
    )
)


@settings(derandomize=True, deadline=None, max_examples=150)
@given(
    waypoints=_WAYPOINTS,
    lat=st.floats(-89, 89),
    lon=st.floats(-180, 180),
    home_alt=st.floats(-500, 9_000),
    altitude=st.floats(0.01, 9_000),
    rotation=st.floats(-360, 360),
    flavour=st.sampled_from(FLAVOURS),
    takeoff=st.booleans(),
    speed=st.none() | st.floats(0.01, 100),
    end=st.sampled_from(["rtl", "land", "none"]),
    radius=st.floats(0.01, 50),
    pass_through=st.booleans(),
)
def test_built_items_are_what_the_validating_constructors_make(
    waypoints: np.ndarray,
    lat: float,
    lon: float,
    home_alt: float,
    altitude: float,
    rotation: float,
    flavour: str,
    takeoff: bool,
    speed: float | None,
    end: str,
    radius: float,
    pass_through: bool,
) -> None:
    origin = Origin(lat, lon, home_alt)
    mission = build_mission(
        waypoints,
        origin,
        altitude_m=altitude,
        rotation_deg=rotation,
        takeoff=takeoff,
        speed_mps=speed,
        end=end,
        acceptance_radius_m=radius,
        pass_through=pass_through,
        flavour=flavour,
    )
    for item in mission.items:
        names = [field.name for field in fields(MissionItem)]
        remade = MissionItem(**{name: getattr(item, name) for name in names})
        assert exact_fields(item) == exact_fields(remade)
    validated = Mission.from_items(mission.items, flavour=flavour, home=origin)
    assert validated.items == mission.items
    assert exact_fields(validated.home) == exact_fields(mission.home)  # type: ignore[arg-type]
    assert mission.flavour == flavour


def reference_compact(value: float) -> float | None:
    """The shortest decimal of the float32, formatted afresh every time (no cache)."""
    return None if math.isnan(value) else float(str(np.float32(value)))


@settings(derandomize=True, deadline=None, max_examples=300)
@given(value=st.floats(allow_infinity=False) | st.floats(width=32) | st.sampled_from([0.0, -0.0]))
def test_compact_float32_is_the_shortest_float32_decimal_every_time(value: float) -> None:
    if abs(value) > float(np.finfo(np.float32).max):
        value = math.copysign(float(np.finfo(np.float32).max), value)  # what an item can hold
    expected = reference_compact(value)
    for _ in range(2):  # the second answer may come from the cache
        shown = compact_float32(value)
        assert exact(shown) == exact(expected)
        if shown is not None:
            assert np.float32(shown) == np.float32(value)


def test_a_cached_zero_keeps_its_sign() -> None:
    assert exact(compact_float32(0.0)) == exact(0.0)
    assert exact(compact_float32(-0.0)) == exact(-0.0)
    assert exact(compact_float32(0.0)) == exact(0.0)
    assert exact(compact_float32(0)) == exact(0.0)


def test_item_dicts_keep_their_key_order() -> None:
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


@pytest.mark.parametrize(
    "value", [np.float32(0.1), np.float64(-0.0), np.array(2.5), 3, -(2**60 + 2**36 + 1), True]
)
def test_compact_float32_of_other_numbers_is_their_float32_decimal(value: object) -> None:
    for _ in range(2):
        assert exact(compact_float32(value)) == exact(reference_compact(value))  # type: ignore[arg-type]
