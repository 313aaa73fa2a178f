"""The builder's shortcut against the plain path: build_mission makes its items and its Mission
without validating each one again (that is what makes a mission of hundreds of waypoints quick
to build), so every item it makes must be exactly (value and type, bit for bit) what the
validating MissionItem and Mission make of the same fields."""

from __future__ import annotations

from dataclasses import fields

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from mavlink.mission import FLAVOURS, Mission, build_mission
from mavlink.mission.geo import Origin
from mavlink.mission.items import MissionItem

from .conftest import exact_fields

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
