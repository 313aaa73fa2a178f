"""Missions as plain JSON-ready data: the plan document's ``"mission"`` and the API's items.

An item is its MISSION_ITEM_INT fields by name (params and z as their shortest float32 decimal,
NaN as ``null``), plus ``lat``/``lon`` in degrees for readers; reading it back checks every
field as :class:`~mavlink.mission.model.Mission` does, naming ``mission.items[i].<field>``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from mavlink.mission.checks import MissionError, check_float32, check_item, is_integer, is_number
from mavlink.mission.float32 import compact_float32
from mavlink.mission.geo import GeoError, Origin
from mavlink.mission.items import FLOAT_FIELDS, INT_FIELDS, MissionItem, MissionType
from mavlink.mission.model import Mission

__all__ = ["item_from_dict", "item_to_dict", "mission_from_dict", "mission_to_dict"]

#: The integer fields a dict may leave out, and what they then are.
_OPTIONAL = {"current": 0, "autocontinue": 1, "mission_type": int(MissionType.MISSION)}


def item_to_dict(item: MissionItem) -> dict[str, Any]:
    """One item as JSON-ready data: the MISSION_ITEM_INT field names (the integers, then the
    floats), plus ``lat``/``lon`` in degrees for readers (``x``/``y`` stay the truth); NaN
    becomes ``None``."""
    data: dict[str, Any] = {name: getattr(item, name) for name in INT_FIELDS}
    for name in FLOAT_FIELDS:
        data[name] = compact_float32(getattr(item, name))
    data["lat"], data["lon"] = item.lat_deg, item.lon_deg
    return data


def item_from_dict(data: Mapping[str, Any], field: str = "item") -> MissionItem:
    """The inverse of :func:`item_to_dict` (``lat``/``lon`` are ignored: ``x``/``y`` rule;
    ``current``, ``autocontinue`` and ``mission_type`` may be left out). Errors name
    ``field.<key>``."""
    if not isinstance(data, Mapping):
        raise MissionError(field, f"expected an object, got {type(data).__name__}")
    values: dict[str, Any] = {}
    for name in INT_FIELDS:
        value = data.get(name, _OPTIONAL.get(name))
        if not is_integer(value):
            raise MissionError(f"{field}.{name}", f"expected an integer, got {value!r}")
        values[name] = value
    for name in FLOAT_FIELDS:
        if name not in data:
            raise MissionError(f"{field}.{name}", "missing")
        value = data[name]
        if value is None:
            values[name] = math.nan
        elif not is_number(value):
            raise MissionError(f"{field}.{name}", f"expected a number or null, got {value!r}")
        else:
            values[name] = check_float32(float(value), f"{field}.{name}")
    item = MissionItem(**values)
    check_item(item, field)
    return item


def mission_to_dict(mission: Mission) -> dict[str, Any]:
    """``{"flavour", "home": {"lat", "lon", "alt_m"} | None, "speed_mps", "items": [...]}``;
    ``speed_mps`` is informative (it is read from the items)."""
    home = mission.home
    return {
        "flavour": mission.flavour,
        "home": None if home is None else {"lat": home.lat, "lon": home.lon, "alt_m": home.alt_m},
        "speed_mps": mission.speed_mps,
        "items": [item_to_dict(item) for item in mission.items],
    }


def mission_from_dict(data: Mapping[str, Any]) -> Mission:
    """The inverse of :func:`mission_to_dict`; errors name ``mission.<key>``."""
    if not isinstance(data, Mapping):
        raise MissionError("mission", f"expected an object, got {type(data).__name__}")
    items = data.get("items")
    if not isinstance(items, list):
        raise MissionError("mission.items", f"expected a list, got {items!r}")
    home = data.get("home")
    if home is not None:
        if not isinstance(home, Mapping) or set(home) != {"lat", "lon", "alt_m"}:
            raise MissionError("mission.home", f"expected {{lat, lon, alt_m}} or null, got {home}")
        try:
            home = Origin(home["lat"], home["lon"], home["alt_m"])
        except GeoError as exc:
            raise MissionError(exc.field.replace("origin", "mission.home"), exc.reason) from exc
    return Mission.from_items(
        (item_from_dict(item, f"mission.items[{i}]") for i, item in enumerate(items)),
        flavour=data.get("flavour", "ardupilot"),
        home=home,
    )
