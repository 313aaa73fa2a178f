"""Mission files other tools open: QGC WPL 110 (``.waypoints``), QGroundControl ``.plan``, GeoJSON.

Every writer has a string form (``dumps_*``) and a path form (``write_*``) that writes atomically:
the text goes to a temporary file in the same folder, is flushed to disk, and replaces the old
file with ``os.replace``, so a crash leaves either the old file or the new one, never half of
one. The readers (``loads_*`` / ``read_*``) return a whole :class:`~mavlink.mission.Mission` or
raise :class:`MissionFileError` with the line (WPL) or JSON path (``.plan``) of the first fault;
``write`` then ``read`` gives back an equal mission (``==``).

QGC WPL 110 (Mission Planner, MAVProxy, QGroundControl)
    ``QGC WPL 110`` then one tab-separated line per item: ``INDEX CURRENT FRAME COMMAND P1 P2 P3
    P4 LAT LON ALT AUTOCONTINUE``. Line 0 is always the home position, as ArduPilot tools expect
    (QGroundControl too reads line 0 of a 110 file as the planned home): for ``ardupilot`` it is
    the mission's item 0; for ``px4``, which has no home item, a home line is written from
    ``mission.home`` and the items follow from index 1 (they get their seq back, from 0, on
    reading). Latitude and longitude are written as the exact decimal of the wire's integer
    degrees x 1e7 (8 decimals, like Mission Planner), so they read back to the same integer;
    params and altitude as the shortest decimal of their float32 value. NaN is written ``NaN``:
    pymavlink and MAVProxy read it with ``float()``, Mission Planner with ``double.Parse``, and
    QGroundControl with ``QString::toDouble``, all of which take that spelling.

QGroundControl ``.plan`` (JSON, ``version 1``, mission ``version 2``)
    ``plannedHomePosition`` is the home, never an item (for both flavours): reading an
    ``ardupilot`` plan rebuilds seq 0 from it. Items are ``SimpleItem`` with ``params`` [p1..p4,
    lat, lon, alt] (``null`` for NaN), ``doJumpId`` numbered from 1, and, for items with a
    position (a global frame), ``Altitude`` / ``AltitudeMode`` / ``AMSLAltAboveTerrain`` as
    QGroundControl writes them; non-positional items (speed, RTL) carry none, as in QGC's own
    files. The file keeps no ``current`` flag: reading sets it on the first item, as the builder
    does. Fence and rally points are not read: a plan that holds any is refused rather than
    half-loaded.

GeoJSON (RFC 7946)
    A FeatureCollection: the flown curve as a LineString and each positioned item as a Point,
    ``[lon, lat]`` with 8 decimals (about 1 mm); altitudes are properties, not a third
    coordinate, because RFC 7946 heights are above the ellipsoid and mission heights are not.
    A curve that crosses the antimeridian is not cut in two (RFC 7946 section 3.1.9 asks for it);
    missions there are rare enough that this is left to the viewer.
"""

from __future__ import annotations

import json
import math
import os
import re
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from mavlink.errors import InvalidMission
from mavlink.geo import GeoError, Origin, as_points, enu_to_geodetic
from mavlink.items import Command, Frame, MissionItem, MissionType
from mavlink.mission import (
    FLAVOURS,
    Mission,
    MissionError,
    check_float32,
    check_item,
    compact_float32,
    home_item,
)
from mavlink.wire import GLOBAL_FRAMES

__all__ = [
    "MissionFileError",
    "dumps_geojson",
    "dumps_plan",
    "dumps_waypoints",
    "geojson_document",
    "loads_plan",
    "loads_waypoints",
    "plan_document",
    "read_mission_file",
    "read_plan",
    "read_waypoints",
    "write_geojson",
    "write_mission_file",
    "write_plan",
    "write_waypoints",
]

WPL_HEADER = "QGC WPL 110"
# fmt: off
WPL_COLUMNS = ("INDEX", "CURRENT", "FRAME", "COMMAND", "P1", "P2", "P3", "P4",
               "LAT", "LON", "ALT", "AUTOCONTINUE")
# The MissionItem field each column holds, in the same order.
_WPL_FIELDS = ("seq", "current", "frame", "command", "param1", "param2", "param3", "param4",
               "x", "y", "z", "autocontinue")
# fmt: on
_WPL_COLUMN_OF = dict(zip(_WPL_FIELDS, WPL_COLUMNS, strict=True))
_FLOAT_FIELDS = frozenset({"param1", "param2", "param3", "param4", "z"})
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
_DEG_E7 = 10**7

# Where each MissionItem field lives in a .plan item, for error messages.
_PLAN_KEY_OF = {
    "autocontinue": "autoContinue",
    **{name: f"params[{i}]" for i, name in enumerate(_WPL_FIELDS[4:11])},  # param1 .. z
}


class MissionFileError(InvalidMission):
    """A mission file that cannot be read (a ``ValueError`` in :mod:`mavlink.errors`' tree).

    ``field`` is where: ``line 4`` in a WPL file, a JSON path such as ``mission.items[2].params``
    in a ``.plan``; ``line`` is the 1-based line number when known; the message starts with the
    file (or ``.plan``) it came from.
    """

    def __init__(self, source: str | None, where: str, reason: str, *, line: int | None = None):
        prefix = f"{source}: " if source else ""
        message = f"{prefix}{where}: {reason}" if where else f"{prefix}{reason}"
        super().__init__(message, field=where)
        self.reason = reason
        self.line = line


def _check_writable(mission: Mission) -> Origin:
    """Files hold missions (not fences) and always carry a home; return it."""
    if mission.mission_type != MissionType.MISSION:
        raise MissionError("mission.mission_type", "mission files hold missions (type 0) only")
    if mission.home is None:
        raise MissionError("mission.home", "unknown: a mission file needs a home position")
    return mission.home


# --- QGC WPL 110 --------------------------------------------------------------------------------


def _wpl_float(value: float) -> str:
    return "NaN" if math.isnan(value) else str(np.float32(value))


def _wpl_degrees(value_e7: int) -> str:
    """The exact decimal of ``value_e7 / 1e7`` with 8 decimals: ``-1234567`` -> ``-0.12345670``."""
    whole, fraction = divmod(abs(value_e7), _DEG_E7)
    return f"{'-' if value_e7 < 0 else ''}{whole}.{fraction:07d}0"


def dumps_waypoints(mission: Mission) -> str:
    """The mission as a QGC WPL 110 file (see the module docstring for line 0)."""
    home = _check_writable(mission)
    items = mission.items
    if mission.flavour == "px4":
        items = (home_item(home, current=0), *(item.with_seq(item.seq + 1) for item in items))
    lines = [WPL_HEADER]
    lines.extend("\t".join(_wpl_text(item, name) for name in _WPL_FIELDS) for item in items)
    return "\n".join(lines) + "\n"


def _wpl_text(item: MissionItem, name: str) -> str:
    value = getattr(item, name)
    if name in ("x", "y"):
        return _wpl_degrees(value)
    return _wpl_float(value) if name in _FLOAT_FIELDS else str(value)


def _parse_wpl_line(fields: list[str], error: Callable[[str], MissionFileError]) -> dict[str, Any]:
    """The MissionItem fields of one line (numbers parsed, ranges not yet checked)."""
    if len(fields) != len(WPL_COLUMNS):
        raise error(f"expected {len(WPL_COLUMNS)} tab-separated fields, got {len(fields)}")
    values: dict[str, Any] = {}
    for name, column, text in zip(_WPL_FIELDS, WPL_COLUMNS, fields, strict=True):
        if name in ("x", "y"):
            number = _parse_float(text, column, error)
            if not math.isfinite(number):
                raise error(f"{column}: expected a finite number, got {text!r}")
            values[name] = round(number * _DEG_E7)
        elif name in _FLOAT_FIELDS:
            values[name] = _parse_float(text, column, error)
            try:
                check_float32(values[name], column)
            except MissionError as exc:
                raise error(f"{column}: {exc.reason}") from exc
        else:
            try:
                values[name] = int(text)
            except ValueError:
                raise error(f"{column}: expected an integer, got {text!r}") from None
    return values


def _parse_float(text: str, column: str, error: Callable[[str], MissionFileError]) -> float:
    try:
        return float(text)
    except ValueError:
        raise error(f"{column}: expected a number, got {text!r}") from None


def loads_waypoints(text: str, *, flavour: str = "ardupilot", source: str | None = None) -> Mission:
    """Read a QGC WPL 110 file. Line 0 is home: item 0 for ``ardupilot``, ``mission.home`` (and
    not an item) for ``px4``. Blank lines and ``#`` comments are skipped, fields may be separated
    by any whitespace (as pymavlink reads them), and Mission Planner's home with command 0 is
    read as NAV_WAYPOINT, as pymavlink does."""
    if flavour not in FLAVOURS:
        raise MissionError("mission.flavour", f"expected 'ardupilot' or 'px4', got {flavour!r}")
    lines = text.removeprefix("\ufeff").splitlines()
    header = lines[0].strip() if lines else ""
    if header != WPL_HEADER:
        got = repr(header) if lines else "an empty file"
        raise MissionFileError(
            source, "line 1", f"expected the header {WPL_HEADER!r}, got {got}", line=1
        )
    items: list[MissionItem] = []
    line_of: list[int] = []
    home: Origin | None = None
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip() or line.lstrip().startswith("#"):
            continue

        def error(reason: str, number: int = number) -> MissionFileError:
            return MissionFileError(source, f"line {number}", reason, line=number)

        values = _parse_wpl_line(line.split(), error)
        index = len(items) + (home is not None)
        if values["seq"] != index:
            raise error(f"INDEX: expected {index} (lines are numbered from 0), got {values['seq']}")
        if index == 0 and values["command"] == 0:  # Mission Planner's home line
            values["command"] = Command.NAV_WAYPOINT
        if index == 0 and flavour == "px4":
            home = _wpl_home(MissionItem(**values), error)
            continue
        values["seq"] = len(items)
        items.append(MissionItem(**values))
        line_of.append(number)
    try:
        return Mission.from_items(items, flavour=flavour, home=home)
    except MissionError as exc:
        # The Mission names the item and field; the reader names the line and column.
        index, name = _item_and_field(exc.field)
        if index is None:
            raise MissionFileError(source, "", exc.reason) from exc
        number = line_of[index]
        reason = f"{_WPL_COLUMN_OF[name]}: {exc.reason}" if name in _WPL_COLUMN_OF else exc.reason
        raise MissionFileError(source, f"line {number}", reason, line=number) from exc


def _item_and_field(field: str) -> tuple[int | None, str | None]:
    """``mission.items[3].x`` -> ``(3, "x")``; ``mission`` -> ``(None, None)``."""
    found = re.fullmatch(r"mission\.items\[(\d+)\](?:\.(\w+))?", field)
    return (int(found.group(1)), found.group(2)) if found else (None, None)


def _wpl_home(item: MissionItem, error: Callable[[str], MissionFileError]) -> Origin:
    """The home of a px4 file, from its line 0 (which is not a mission item)."""
    try:
        check_item(item, "home")
    except MissionError as exc:
        name = exc.field.rsplit(".", 1)[-1]
        raise error(f"{_WPL_COLUMN_OF[name]}: {exc.reason}") from exc
    if item.frame not in (Frame.GLOBAL, Frame.GLOBAL_INT):
        raise error(f"FRAME: the home line is in frame GLOBAL (0), got {item.frame}")
    return Origin(item.lat_deg, item.lon_deg, item.z)  # in range: check_item passed


def write_waypoints(path: str | os.PathLike[str], mission: Mission) -> None:
    """Write :func:`dumps_waypoints` to ``path`` atomically."""
    write_atomically(Path(path), dumps_waypoints(mission))


def read_waypoints(path: str | os.PathLike[str], *, flavour: str = "ardupilot") -> Mission:
    """Read a ``.waypoints`` file with :func:`loads_waypoints`; errors start with the path."""
    return loads_waypoints(_read_text(Path(path)), flavour=flavour, source=str(path))


# --- QGroundControl .plan -----------------------------------------------------------------------


def _json_number(value: float) -> float | int | None:
    """A float32 (or degrees) value as QGroundControl writes it: integral values as integers,
    others as their shortest float32 decimal, NaN as ``null``."""
    compact = compact_float32(value)
    if compact is not None and compact.is_integer() and abs(compact) < 2**53:
        return int(compact)
    return compact


def _json_degrees(value_e7: int) -> float | int:
    degrees = value_e7 / _DEG_E7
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
    home = _check_writable(mission)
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
    elif flavour not in FLAVOURS:
        raise MissionError("mission.flavour", f"expected 'ardupilot' or 'px4', got {flavour!r}")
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
        index, name = _item_and_field(exc.field)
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
        x=round(lat * _DEG_E7),
        y=round(lon * _DEG_E7),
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
    return loads_plan(_read_text(Path(path)), flavour=flavour, source=str(path))


# --- GeoJSON -------------------------------------------------------------------------------------


def _lonlat(lat: float, lon: float) -> list[float]:
    return [round(float(lon), 8), round(float(lat), 8)]


def geojson_document(
    mission: Mission,
    *,
    curve_enu: ArrayLike | None = None,
    origin: Origin | None = None,
    rotation_deg: float = 0.0,
    curve_latlon: ArrayLike | None = None,
) -> dict[str, Any]:
    """The mission (and the flown curve) as an RFC 7946 FeatureCollection.

    The curve is given either as ``curve_enu`` ``(m, 2|3)`` grid metres around ``origin``
    (default: ``mission.home``) turned by ``rotation_deg``, or as ``curve_latlon`` ``(m, 2)``
    ``[lat, lon]`` degrees; it becomes a LineString feature (``"name": "curve"``). Every item
    with a position becomes a Point with properties ``seq``, ``command`` (number), ``name``
    (e.g. ``NAV_WAYPOINT``), ``frame``, ``altitude_rel_m`` (above home) and ``altitude_amsl_m``;
    ArduPilot's takeoff at 0, 0 ("here") is left out, it has no position.
    """
    if curve_enu is not None and curve_latlon is not None:
        raise MissionError("curve", "give curve_enu or curve_latlon, not both")
    features = []
    if curve_enu is not None or curve_latlon is not None:
        try:
            if curve_enu is not None:
                reference = origin if origin is not None else mission.home
                if reference is None:
                    raise MissionError(
                        "origin", "curve_enu needs an origin; the mission has no home"
                    )
                latlon = enu_to_geodetic(
                    as_points(curve_enu, "curve_enu")[:, :2], reference, rotation_deg=rotation_deg
                )
            else:
                latlon = as_points(curve_latlon, "curve_latlon")[:, :2]
        except GeoError as exc:
            raise MissionError(exc.field, exc.reason) from exc
        if len(latlon) < 2:
            raise MissionError("curve", f"a LineString needs at least 2 points, got {len(latlon)}")
        features.append(
            {
                "type": "Feature",
                "geometry": {
                    "type": "LineString",
                    "coordinates": [_lonlat(lat, lon) for lat, lon in latlon],
                },
                "properties": {"name": "curve"},
            }
        )
    features.extend(
        _point_feature(item, mission.home)
        for item in mission.items
        if item.frame in GLOBAL_FRAMES and (item.x, item.y) != (0, 0)
    )
    return {"type": "FeatureCollection", "features": features}


def _point_feature(item: MissionItem, home: Origin | None) -> dict[str, Any]:
    relative = amsl = None
    if item.frame in (Frame.GLOBAL_RELATIVE_ALT, Frame.GLOBAL_RELATIVE_ALT_INT):
        relative = item.z
        amsl = None if home is None else home.alt_m + item.z
    elif item.frame in (Frame.GLOBAL, Frame.GLOBAL_INT):
        amsl = item.z
        relative = None if home is None else item.z - home.alt_m
    try:
        name = Command(item.command).name
    except ValueError:
        name = None
    return {
        "type": "Feature",
        "geometry": {"type": "Point", "coordinates": _lonlat(item.lat_deg, item.lon_deg)},
        "properties": {
            "seq": item.seq,
            "command": item.command,
            "name": name,
            "frame": item.frame,
            "altitude_rel_m": relative,
            "altitude_amsl_m": amsl,
        },
    }


def dumps_geojson(mission: Mission, **curve: Any) -> str:
    """:func:`geojson_document` as JSON text (same keyword arguments)."""
    return json.dumps(geojson_document(mission, **curve), indent=2, allow_nan=False) + "\n"


def write_geojson(path: str | os.PathLike[str], mission: Mission, **curve: Any) -> None:
    """Write :func:`dumps_geojson` to ``path`` atomically."""
    write_atomically(Path(path), dumps_geojson(mission, **curve))


# --- by extension, and the file system ----------------------------------------------------------


def read_mission_file(path: str | os.PathLike[str], *, flavour: str | None = None) -> Mission:
    """Read a ``.waypoints`` or ``.plan`` file, chosen by extension (for ``curveplan upload``).
    ``flavour`` defaults to ``ardupilot`` for ``.waypoints`` and to the plan's firmware type."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".waypoints":
        return read_waypoints(path, flavour=flavour or "ardupilot")
    if suffix == ".plan":
        return read_plan(path, flavour=flavour)
    raise _unknown_file_type(path)


def write_mission_file(path: str | os.PathLike[str], mission: Mission) -> None:
    """Write a ``.waypoints`` or ``.plan`` file, chosen by extension, atomically."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".waypoints":
        write_waypoints(path, mission)
    elif suffix == ".plan":
        write_plan(path, mission)
    else:
        raise _unknown_file_type(path)


def _unknown_file_type(path: Path) -> MissionFileError:
    return MissionFileError(
        str(path), "", f"unknown mission file type {path.suffix!r}: expected .waypoints or .plan"
    )


def _read_text(path: Path) -> str:
    try:
        return path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise MissionFileError(str(path), "", f"not UTF-8 text (byte {exc.start})") from exc


def write_atomically(path: Path, text: str) -> None:
    """Write ``text`` to a new file beside ``path``, flush it to disk, then ``os.replace`` it over
    ``path``: readers see the old file or the new one, never a part. The temporary file is
    created with mode 0o666 so the umask applies, as for any new file."""
    temporary = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    data = text.encode("utf-8")
    fd = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    if os.name == "posix":
        # The rename itself is durable only once the folder's entry is on disk.
        folder = os.open(path.parent, os.O_RDONLY | os.O_DIRECTORY)
        try:
            os.fsync(folder)
        finally:
            os.close(folder)
