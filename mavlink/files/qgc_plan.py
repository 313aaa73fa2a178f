"""QGroundControl ``.plan`` files (JSON, ``version 1``, mission ``version 2``).

``plannedHomePosition`` is the home, never an item (for both flavours): reading an
``ardupilot`` plan rebuilds seq 0 from it. Items are ``SimpleItem`` with ``params`` [p1..p4,
lat, lon, alt] (``null`` for NaN), ``doJumpId`` numbered from 1, and, for items with a
position (a global frame), ``Altitude`` / ``AltitudeMode`` / ``AMSLAltAboveTerrain`` as
QGroundControl writes them; non-positional items (speed, RTL) carry none, as in QGC's own
files. The file keeps no ``current`` flag: reading sets it on the first item, as the builder
does. Fence and rally points are not read: a plan that holds any is refused rather than
half-loaded.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from mavlink.files.common import (
    DEG_E7,
    NUMBER_FIELDS,
    MissionFileError,
    check_flavour,
    check_writable,
    e7_from_degrees,
    item_and_field,
    read_text,
    write_atomically,
)
from mavlink.geo import GeoError, Origin
from mavlink.items import Frame, MissionItem
from mavlink.mission import Mission, MissionError, check_float32, compact_float32, home_item
from mavlink.wire import GLOBAL_FRAMES

__all__ = ["dumps_plan", "loads_plan", "plan_document", "read_plan", "write_plan"]

PLAN_FIRMWARE = {"ardupilot": 3, "px4": 12}  # MAV_AUTOPILOT_ARDUPILOTMEGA, MAV_AUTOPILOT_PX4
PLAN_VEHICLE_QUADROTOR = 2  # MAV_TYPE_QUADROTOR
PLAN_DEFAULT_SPEEDS = {"cruiseSpeed": 15, "hoverSpeed": 5}  # QGroundControl's own defaults
# QGroundControl's AltitudeMode for each altitude frame: 1 relative, 2 absolute, 4 terrain.
PLAN_ALTITUDE_MODES = {
    Frame.GLOBAL_RELATIVE_ALT: 1,
    Frame.GLOBAL_RELATIVE_ALT_INT: 1,
    Frame.GLOBAL: 2,
    Frame.GLOBAL_INT: 2,
    Frame.GLOBAL_TERRAIN_ALT: 4,
    Frame.GLOBAL_TERRAIN_ALT_INT: 4,
}

# Where each MissionItem field lives in a .plan item, for error messages.
_PLAN_KEY_OF = {
    "autocontinue": "autoContinue",
    **{name: f"params[{i}]" for i, name in enumerate(NUMBER_FIELDS)},  # param1 .. z
}


def _json_number(value: float) -> float | int | None:
    """A float32 (or degrees) value as QGroundControl writes it: integral values as integers,
    others as their shortest float32 decimal, NaN as ``null``."""
    compact = compact_float32(value)
    if compact is not None and compact.is_integer() and abs(compact) < 2**53:
        return int(compact)
    return compact


def _json_degrees(value_e7: int) -> float | int:
    degrees = value_e7 / DEG_E7
    return int(degrees) if degrees.is_integer() else degrees


def _plan_item(item: MissionItem, jump_id: int) -> dict[str, Any]:
    entry: dict[str, Any] = {
        "autoContinue": bool(item.autocontinue),
        "command": item.command,
        "doJumpId": jump_id,
        "frame": item.frame,
        "params": [
            _json_number(item.param1),
            _json_number(item.param2),
            _json_number(item.param3),
            _json_number(item.param4),
            _json_degrees(item.x),
            _json_degrees(item.y),
            _json_number(item.z),
        ],
        "type": "SimpleItem",
    }
    if item.frame in GLOBAL_FRAMES:
        entry.update(
            {
                "AMSLAltAboveTerrain": None,
                "Altitude": _json_number(item.z),
                "AltitudeMode": PLAN_ALTITUDE_MODES[Frame(item.frame)],
            }
        )
    return entry


def plan_document(mission: Mission) -> dict[str, Any]:
    """The ``.plan`` JSON document as Python data (see :func:`dumps_plan`)."""
    home = check_writable(mission)
    items = mission.items[1:] if mission.flavour == "ardupilot" else mission.items
    speed = mission.speed_mps
    speeds = (
        PLAN_DEFAULT_SPEEDS
        if speed is None
        else dict.fromkeys(PLAN_DEFAULT_SPEEDS, _json_number(speed))
    )
    home_wire = home_item(home)
    return {
        "fileType": "Plan",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "groundStation": "curveplan",
        "mission": {
            **speeds,
            "firmwareType": PLAN_FIRMWARE[mission.flavour],
            "globalPlanAltitudeMode": 1,
            "items": [_plan_item(item, jump_id) for jump_id, item in enumerate(items, start=1)],
            "plannedHomePosition": [
                _json_degrees(home_wire.x),
                _json_degrees(home_wire.y),
                _json_number(home_wire.z),
            ],
            "vehicleType": PLAN_VEHICLE_QUADROTOR,
            "version": 2,
        },
        "rallyPoints": {"points": [], "version": 2},
        "version": 1,
    }


def dumps_plan(mission: Mission) -> str:
    """The mission as a QGroundControl ``.plan`` file (keys sorted and indented as QGC does)."""
    return json.dumps(plan_document(mission), indent=4, sort_keys=True, allow_nan=False) + "\n"


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


_JSON_KINDS: dict[str, Callable[[Any], bool]] = {
    "object": lambda value: isinstance(value, dict),
    "list": lambda value: isinstance(value, list),
    "bool": lambda value: isinstance(value, bool),
    "int": lambda value: isinstance(value, int) and not isinstance(value, bool),
    "number": _is_number,
    "number or null": lambda value: value is None or _is_number(value),
}


class _PlanReader:
    """Walks a parsed ``.plan`` document, naming the JSON path of anything wrong."""

    def __init__(self, source: str | None) -> None:
        self.source = source or ".plan"

    def error(self, path: str, reason: str) -> MissionFileError:
        return MissionFileError(self.source, path, reason)

    def get(self, obj: dict[str, Any], key: str, path: str, kind: str) -> Any:
        where = f"{path}.{key}" if path else key
        if key not in obj:
            raise self.error(where, "missing")
        return self.expect(obj[key], where, kind)

    def expect(self, value: Any, where: str, kind: str) -> Any:
        if not _JSON_KINDS[kind](value):
            raise self.error(where, f"expected {_a(kind)}, got {json.dumps(value)}")
        return value

    def equal(self, obj: dict[str, Any], key: str, path: str, expected: int) -> None:
        value = self.get(obj, key, path, "int")
        if value != expected:
            where = f"{path}.{key}" if path else key
            raise self.error(where, f"expected {expected!r}, got {value!r}")


def _a(kind: str) -> str:
    return {"object": "an object", "list": "a list", "int": "an integer"}.get(kind, f"a {kind}")


def _parse_json(text: str, reader: _PlanReader) -> Any:
    def refuse_constant(name: str) -> None:
        raise reader.error("", f"not valid JSON: {name} is not a JSON number")

    try:
        return json.loads(text, parse_constant=refuse_constant)
    except json.JSONDecodeError as exc:
        raise MissionFileError(
            reader.source,
            "",
            f"not valid JSON: {exc.msg} (line {exc.lineno}, column {exc.colno})",
            line=exc.lineno,
        ) from exc


# The lists of fence shapes and rally points, in the current and the older plan formats.
_FENCE_AND_RALLY_LISTS = {
    "geoFence": ("circles", "polygons", "polygon"),
    "rallyPoints": ("points",),
}


def _check_no_fence_or_rally(document: dict[str, Any], reader: _PlanReader) -> None:
    for section, keys in _FENCE_AND_RALLY_LISTS.items():
        if section not in document:
            continue
        content = reader.expect(document[section], section, "object")
        for key in keys:
            value = content.get(key)
            if isinstance(value, list) and value:
                raise reader.error(
                    f"{section}.{key}",
                    f"is not empty ({len(value)} in the list): curveplan reads the mission "
                    "only and would drop it",
                )


def loads_plan(text: str, *, flavour: str | None = None, source: str | None = None) -> Mission:
    """Read a QGroundControl ``.plan``. The flavour comes from ``mission.firmwareType`` (3
    ArduPilot, 12 PX4) unless ``flavour`` overrides it."""
    reader = _PlanReader(source)
    document = reader.expect(_parse_json(text, reader), "", "object")
    if document.get("fileType") != "Plan":
        raise reader.error("fileType", f"expected 'Plan', got {document.get('fileType')!r}")
    reader.equal(document, "version", "", 1)
    mission = reader.get(document, "mission", "", "object")
    reader.equal(mission, "version", "mission", 2)
    firmware = reader.get(mission, "firmwareType", "mission", "int")
    if flavour is None:
        by_code = {code: name for name, code in PLAN_FIRMWARE.items()}
        if firmware not in by_code:
            raise reader.error(
                "mission.firmwareType", f"expected 3 (ArduPilot) or 12 (PX4), got {firmware}"
            )
        flavour = by_code[firmware]
    else:
        check_flavour(flavour)
    for key in ("cruiseSpeed", "hoverSpeed"):
        if key in mission:
            reader.expect(mission[key], f"mission.{key}", "number")
    _check_no_fence_or_rally(document, reader)

    position = reader.get(mission, "plannedHomePosition", "mission", "list")
    if len(position) != 3:
        raise reader.error(
            "mission.plannedHomePosition", f"expected [lat, lon, alt], got {len(position)} values"
        )
    for index, value in enumerate(position):
        reader.expect(value, f"mission.plannedHomePosition[{index}]", "number")
    try:
        home = Origin(*position)
    except GeoError as exc:
        index = ("origin.lat", "origin.lon", "origin.alt_m").index(exc.field)
        raise reader.error(f"mission.plannedHomePosition[{index}]", exc.reason) from exc

    entries = reader.get(mission, "items", "mission", "list")
    items = [home_item(home)] if flavour == "ardupilot" else []
    offset = len(items)  # ArduPilot's seq 0 is plannedHomePosition, not an entry
    for index, entry in enumerate(entries):
        items.append(_read_plan_item(entry, f"mission.items[{index}]", index + offset, reader))
    try:
        return Mission.from_items(items, flavour=flavour, home=home)
    except MissionError as exc:
        index, name = item_and_field(exc.field)
        if index is None:
            raise reader.error("mission.items", exc.reason) from exc
        where = f"mission.items[{index - offset}]"
        raise reader.error(f"{where}.{_PLAN_KEY_OF.get(name, name)}", exc.reason) from exc


def _read_plan_item(entry: Any, path: str, seq: int, reader: _PlanReader) -> MissionItem:
    entry = reader.expect(entry, path, "object")
    kind = entry.get("type")
    if kind != "SimpleItem":
        raise reader.error(
            f"{path}.type",
            f"expected 'SimpleItem', got {kind!r} (complex items "
            "such as surveys are not supported)",
        )
    params = reader.get(entry, "params", path, "list")
    if len(params) != 7:
        raise reader.error(f"{path}.params", f"expected 7 values, got {len(params)}")
    for index, value in enumerate(params):
        kind = "number" if index in (4, 5) else "number or null"
        reader.expect(value, f"{path}.params[{index}]", kind)
    lat, lon = params[4], params[5]
    for index, degrees in ((4, lat), (5, lon)):
        if not math.isfinite(degrees):  # json.loads may give inf for 1e999
            raise reader.error(f"{path}.params[{index}]", f"expected finite degrees, got {degrees}")
    for index in (0, 1, 2, 3, 6):
        if params[index] is not None:
            try:
                check_float32(params[index], f"{path}.params[{index}]")
            except MissionError as exc:
                raise reader.error(exc.field, exc.reason) from exc
    item = MissionItem(
        seq=seq,
        frame=reader.get(entry, "frame", path, "int"),
        command=reader.get(entry, "command", path, "int"),
        current=int(seq == 0),
        autocontinue=int(reader.get(entry, "autoContinue", path, "bool")),
        param1=_nan_if_null(params[0]),
        param2=_nan_if_null(params[1]),
        param3=_nan_if_null(params[2]),
        param4=_nan_if_null(params[3]),
        x=e7_from_degrees(lat),
        y=e7_from_degrees(lon),
        z=_nan_if_null(params[6]),
    )
    return item


def _nan_if_null(value: float | None) -> float:
    return math.nan if value is None else float(value)


def write_plan(path: str | os.PathLike[str], mission: Mission) -> None:
    """Write :func:`dumps_plan` to ``path`` atomically."""
    write_atomically(Path(path), dumps_plan(mission))


def read_plan(path: str | os.PathLike[str], *, flavour: str | None = None) -> Mission:
    """Read a ``.plan`` file with :func:`loads_plan`; errors start with the path."""
    return loads_plan(read_text(Path(path)), flavour=flavour, source=str(path))
