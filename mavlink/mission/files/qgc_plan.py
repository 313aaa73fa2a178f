"""QGroundControl ``.plan`` files (JSON, ``version 1``, mission ``version 2``).

``plannedHomePosition`` is the home, never an item (for both flavours): reading an
``ardupilot`` plan rebuilds seq 0 from it. Items are ``SimpleItem`` with ``params`` [p1..p4,
p5, p6, p7] (``null`` for NaN), ``doJumpId`` numbered from 1, and, for items with a position
in a global frame, ``Altitude`` / ``AltitudeMode`` / ``AMSLAltAboveTerrain`` as QGroundControl
writes them; other items (speed, RTL, camera) carry none, as in QGC's own files. Params 5 and 6
are degrees for a position in a global frame, metres in a local frame, and otherwise the plain
value the wire carries as an integer (see :mod:`mavlink.mission.wire`).

QGroundControl keeps no ``current`` flag and rebuilds ArduPilot's seq 0 from
``plannedHomePosition``, so a reader sets ``current`` on seq 0 and makes seq 0 a plain
NAV_WAYPOINT home. Where a mission differs from that, the writer says so in keys QGroundControl
and MAVSDK ignore, so that every mission comes back equal: ``"current"`` on an item whose flag
differs, and ``mission.ardupilotHomeItem`` (a SimpleItem) when ArduPilot's seq 0 is not the plain
home (a ``px4`` reading has no home item and ignores it). Ordinary files carry neither.

Reading also takes what QGroundControl wrote in other versions and plans: items in the older
form (``coordinate`` [lat, lon, alt] and four ``params``); survey and corridor-scan
``ComplexItem``\\ s, flown as the simple items QGroundControl stored in them
(``TransectStyleComplexItem.Items``), as MAVSDK's importer flies them. A complex item that stores
none (a structure scan) is refused.

Fences and rally points
    ``geoFence`` (``version`` 2) holds ``polygons`` (``{"inclusion", "polygon": [[lat, lon],
    ...], "version": 1}``), ``circles`` (``{"circle": {"center": [lat, lon], "radius"},
    "inclusion", "version": 1}``) and, if there is one, ``breachReturn`` ``[lat, lon, alt]``;
    ``rallyPoints`` (``version`` 2) holds ``points`` ``[[lat, lon, alt], ...]``; altitudes are
    above home. That is what QGroundControl's ``GeoFenceController`` (with ``QGCFencePolygon``,
    ``QGCFenceCircle``) and ``RallyPointController`` save and load. :func:`plan_document` writes
    them from a fence and a rally :class:`~mavlink.mission.model.Mission` (empty sections
    without); :func:`loads_plan_file` reads all three into a :class:`PlanFile`, the fence and
    rally points as :mod:`mavlink.mission.fence` builds them (``None`` for an empty section),
    so a fence written and read back is equal to one that module built. An inclusion group
    other than 0 is written as ``"group"`` in its polygon or circle, a key QGroundControl
    does not read (it has no groups). A section of another version (QGroundControl's older
    ``geoFence`` version 1, which it no longer loads) is left out with a warning.
    :func:`loads_plan` reads the mission alone and says what it left out.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from mavlink.mission.checks import (
    MissionError,
    check_float32,
    finite_number,
    is_integer,
    is_number,
)
from mavlink.mission.fence import (
    FenceCircle,
    FencePolygon,
    build_fence,
    build_rally,
    fence_zones,
    rally_points,
)
from mavlink.mission.files.common import (
    FileReader,
    MissionFileError,
    OnWarning,
    check_writable,
    python_warning,
)
from mavlink.mission.float32 import compact_float32
from mavlink.mission.geo import GeoError, Origin
from mavlink.mission.items import Frame, MissionItem
from mavlink.mission.model import Mission, check_flavour, home_item
from mavlink.mission.wire import DEG_E7, PARAM_FIELDS, has_global_position, wire_xy, xy_scale

__all__ = ["PlanFile", "dumps_plan", "loads_plan", "loads_plan_file", "plan_document"]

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
# QGroundControl's AltitudeMode whose AMSL altitude it looks up in terrain data at upload time.
_CALCULATED_ABOVE_TERRAIN = 3
HOME_ITEM_KEY = "ardupilotHomeItem"  # ArduPilot's seq 0 when it is not the plain home

# Where each MissionItem field lives in a .plan item, for error messages: params[0..6], and in
# the older form coordinate[0..2] for params 5-7.
_PLAN_KEY_OF = {
    "autocontinue": "autoContinue",
    **{name: f"params[{i}]" for i, name in enumerate(PARAM_FIELDS)},  # param1 .. z
}
_OLDER_KEY_OF = {**_PLAN_KEY_OF, "x": "coordinate[0]", "y": "coordinate[1]", "z": "coordinate[2]"}


def _json_number(value: float) -> float | int | None:
    """A float32 value as QGroundControl writes it: integral values as integers, others as their
    shortest float32 decimal, NaN as ``null``."""
    compact = compact_float32(value)
    if compact is not None and compact.is_integer() and abs(compact) < 2**53:
        return int(compact)
    return compact


def _json_xy(value: int, scale: int) -> float | int:
    """Param 5 or 6 from the wire's integer: degrees or metres (one correctly rounded division,
    which reads back to the same integer), or the plain integer."""
    number = value / scale
    return int(number) if number.is_integer() else number


def _plan_item(item: MissionItem) -> dict[str, Any]:
    """The SimpleItem of ``item``, but for its ``doJumpId``."""
    scale = xy_scale(item.frame, item.command)
    entry: dict[str, Any] = {
        "autoContinue": bool(item.autocontinue),
        "command": item.command,
        "frame": item.frame,
        "params": [
            _json_number(item.param1),
            _json_number(item.param2),
            _json_number(item.param3),
            _json_number(item.param4),
            _json_xy(item.x, scale),
            _json_xy(item.y, scale),
            _json_number(item.z),
        ],
        "type": "SimpleItem",
    }
    if has_global_position(item.frame, item.command):
        entry.update(
            {
                "AMSLAltAboveTerrain": None,
                "Altitude": _json_number(item.z),
                "AltitudeMode": PLAN_ALTITUDE_MODES[Frame(item.frame)],
            }
        )
    if item.current != _default_current(item.seq):
        entry["current"] = item.current
    return entry


def _default_current(seq: int) -> int:
    """The ``current`` flag a reader gives an item that does not carry one: set on seq 0."""
    return int(seq == 0)


@dataclass(frozen=True, slots=True)
class PlanFile:
    """What a ``.plan`` holds: the mission, and the fence and rally points (``None`` where the
    plan has none), each a :class:`~mavlink.mission.model.Mission` of its type and of the
    mission's flavour."""

    mission: Mission
    fence: Mission | None = None
    rally: Mission | None = None


def plan_document(
    mission: Mission, *, fence: Mission | None = None, rally: Mission | None = None
) -> dict[str, Any]:
    """The ``.plan`` JSON document as Python data (see :func:`dumps_plan`)."""
    home = check_writable(mission)
    geo_fence = _geo_fence_section(fence, mission.flavour)
    rally_section = _rally_section(rally, mission.flavour)
    items = mission.items[1:] if mission.flavour == "ardupilot" else mission.items
    speed = mission.speed_mps
    speeds = (
        PLAN_DEFAULT_SPEEDS
        if speed is None
        else dict.fromkeys(PLAN_DEFAULT_SPEEDS, _json_number(speed))
    )
    home_wire = home_item(home)
    plan: dict[str, Any] = {
        **speeds,
        "firmwareType": PLAN_FIRMWARE[mission.flavour],
        "globalPlanAltitudeMode": 1,
        "items": [
            {**_plan_item(item), "doJumpId": jump_id} for jump_id, item in enumerate(items, 1)
        ],
        "plannedHomePosition": [
            _json_xy(home_wire.x, DEG_E7),
            _json_xy(home_wire.y, DEG_E7),
            _json_number(home_wire.z),
        ],
        "vehicleType": PLAN_VEHICLE_QUADROTOR,
        "version": 2,
    }
    if mission.flavour == "ardupilot" and mission.items and mission.items[0] != home_wire:
        plan[HOME_ITEM_KEY] = _plan_item(mission.items[0])
    return {
        "fileType": "Plan",
        "geoFence": geo_fence,
        "groundStation": "curveplan",
        "mission": plan,
        "rallyPoints": rally_section,
        "version": 1,
    }


def dumps_plan(
    mission: Mission, *, fence: Mission | None = None, rally: Mission | None = None
) -> str:
    """The mission, and the ``fence`` and ``rally`` points if given, as a QGroundControl
    ``.plan`` file (keys sorted and indented as QGC does)."""
    document = plan_document(mission, fence=fence, rally=rally)
    return json.dumps(document, indent=4, sort_keys=True, allow_nan=False) + "\n"


def _same_flavour(zones: Mission, flavour: str, field: str) -> None:
    """A plan has one firmware type: the fence's and rally points' flavour is the mission's."""
    if zones.flavour != flavour:
        raise MissionError(
            f"{field}.flavour",
            f"{zones.flavour!r} differs from the mission's {flavour!r}: a plan has one firmware",
        )


def _degrees(value: float) -> float | int:
    """Degrees as QGroundControl writes them: integral values as integers."""
    return int(value) if value.is_integer() else value


def _grouped(entry: dict[str, Any], group: int) -> dict[str, Any]:
    return {**entry, "group": group} if group else entry


def _geo_fence_section(fence: Mission | None, flavour: str) -> dict[str, Any]:
    """``geoFence`` as QGroundControl's GeoFenceController saves it."""
    section: dict[str, Any] = {"circles": [], "polygons": [], "version": 2}
    if fence is None:
        return section
    zones = fence_zones(fence)
    _same_flavour(fence, flavour, "fence")
    section["polygons"] = [
        _grouped(
            {
                "inclusion": polygon.inclusion,
                "polygon": [[_degrees(lat), _degrees(lon)] for lat, lon in polygon.vertices],
                "version": 1,
            },
            polygon.group,
        )
        for polygon in zones.polygons
    ]
    section["circles"] = [
        _grouped(
            {
                "circle": {
                    "center": [_degrees(circle.lat), _degrees(circle.lon)],
                    "radius": _json_number(circle.radius_m),
                },
                "inclusion": circle.inclusion,
                "version": 1,
            },
            circle.group,
        )
        for circle in zones.circles
    ]
    if zones.return_point is not None:
        lat, lon, alt = zones.return_point
        section["breachReturn"] = [_degrees(lat), _degrees(lon), _json_number(alt)]
    return section


def _rally_section(rally: Mission | None, flavour: str) -> dict[str, Any]:
    """``rallyPoints`` as QGroundControl's RallyPointController saves it."""
    if rally is None:
        return {"points": [], "version": 2}
    points = rally_points(rally)
    _same_flavour(rally, flavour, "rally")
    return {
        "points": [[_degrees(lat), _degrees(lon), _json_number(alt)] for lat, lon, alt in points],
        "version": 2,
    }


_JSON_KINDS: dict[str, Callable[[Any], bool]] = {
    "object": lambda value: isinstance(value, dict),
    "list": lambda value: isinstance(value, list),
    "bool": lambda value: isinstance(value, bool),
    "int": is_integer,
    "number": is_number,
    "number or null": lambda value: value is None or is_number(value),
}


class _PlanReader(FileReader):
    """Walks a parsed ``.plan`` document, naming the JSON path of anything wrong."""

    def __init__(self, source: str | None) -> None:
        super().__init__(source or ".plan")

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


# What a plan's fence and rally sections may hold (current and older formats), as a warning
# counts it: the list's key, and its entries' noun in the singular and the plural.
_LEFT_OUT = {
    "geoFence": (
        ("circles", "circle", "circles"),
        ("polygons", "polygon", "polygons"),
        ("polygon", "polygon vertex", "polygon vertices"),
    ),
    "rallyPoints": (("points", "point", "points"),),
}


def _warn_of_fence_and_rally(document: dict[str, Any], reader: _PlanReader) -> None:
    """Fences and rally points are not read yet: name what is left out, never refuse the file."""
    for section, lists in _LEFT_OUT.items():
        if section not in document:
            continue
        content = reader.expect(document[section], section, "object")
        parts = [
            f"{len(value)} {one if len(value) == 1 else many}"
            for key, one, many in lists
            if isinstance(value := content.get(key), list) and value
        ]
        if section == "geoFence" and content.get("breachReturn"):
            parts.append("a breach return point")
        if parts:
            listed = parts[0] if len(parts) == 1 else f"{', '.join(parts[:-1])} and {parts[-1]}"
            reader.warn(section, f"{listed} left out: curveplan reads the mission only")


def loads_plan(
    text: str,
    *,
    flavour: str | None = None,
    source: str | None = None,
    on_warning: OnWarning = python_warning,
) -> Mission:
    """Read the mission of a QGroundControl ``.plan``. The flavour comes from
    ``mission.firmwareType`` (3 ArduPilot, 12 PX4) unless ``flavour`` overrides it. What reading
    leaves out (a fence, rally points: :func:`loads_plan_file` reads them) or changes goes to
    ``on_warning``, once the file is known to be readable."""
    reader, document, section, flavour = _plan_header(text, flavour, source)
    _warn_of_fence_and_rally(document, reader)
    mission = _plan_mission(section, flavour, reader)
    reader.give_warnings(on_warning)
    return mission


def loads_plan_file(
    text: str,
    *,
    flavour: str | None = None,
    source: str | None = None,
    on_warning: OnWarning = python_warning,
) -> PlanFile:
    """Read a QGroundControl ``.plan``: its mission as :func:`loads_plan` reads it, and its
    ``geoFence`` and ``rallyPoints`` (see the module docstring), each of the mission's flavour.
    Errors name the JSON path (``geoFence.polygons[1].polygon``: fewer than 3 vertices)."""
    reader, document, section, flavour = _plan_header(text, flavour, source)
    mission = _plan_mission(section, flavour, reader)
    fence = _read_fence(document, flavour, reader)
    rally = _read_rally(document, flavour, reader)
    reader.give_warnings(on_warning)
    return PlanFile(mission, fence, rally)


def _plan_header(
    text: str, flavour: str | None, source: str | None
) -> tuple[_PlanReader, dict[str, Any], dict[str, Any], str]:
    """The reader, the document, its ``mission`` section and the flavour, all checked."""
    reader = _PlanReader(source)
    document = reader.expect(_parse_json(text.removeprefix("\ufeff"), reader), "", "object")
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
    return reader, document, mission, flavour


def _plan_mission(mission: dict[str, Any], flavour: str, reader: _PlanReader) -> Mission:
    home = _planned_home(mission, reader)
    # Each item, and the JSON path it came from (with its older form or not) for errors.
    items: list[MissionItem] = []
    paths: list[tuple[str, bool]] = []
    if flavour == "ardupilot":  # seq 0 is home: plannedHomePosition, or the item stored for it
        path = f"mission.{HOME_ITEM_KEY}"
        stored = mission.get(HOME_ITEM_KEY)
        items.append(home_item(home) if stored is None else _read_item(stored, path, 0, reader))
        paths.append((path if stored is not None else "mission.plannedHomePosition", False))
    entries = reader.get(mission, "items", "mission", "list")
    for index, entry in enumerate(entries):
        for path, simple in _simple_items(entry, f"mission.items[{index}]", reader):
            items.append(_read_item(simple, path, len(items), reader))
            paths.append((path, "coordinate" in simple))

    def locate(index: int, name: str | None, reason: str) -> MissionFileError:
        path, older = paths[index]
        keys = _OLDER_KEY_OF if older else _PLAN_KEY_OF
        return reader.error(f"{path}.{keys.get(name, name)}" if name else path, reason)

    return reader.mission(items, flavour, home, locate, "mission.items")


#: The JSON path of each input of the fence and rally builders, for their errors.
_PLAN_PATH_OF = (
    (re.compile(r"fence\.polygons\[(\d+)\]\.vertices"), r"geoFence.polygons[\1].polygon"),
    (re.compile(r"fence\.polygons\[(\d+)\]$"), r"geoFence.polygons[\1].polygon"),
    (re.compile(r"fence\.circles\[(\d+)\]\.radius_m"), r"geoFence.circles[\1].circle.radius"),
    (re.compile(r"fence\.circles\[(\d+)\]$"), r"geoFence.circles[\1].circle.center"),
    (re.compile(r"^fence\.return_point"), "geoFence.breachReturn"),
    (re.compile(r"^fence\."), "geoFence."),
    (re.compile(r"^rally\.points"), "rallyPoints.points"),
)


def _plan_path(field: str) -> str:
    """``fence.polygons[2].vertices[1]`` -> ``geoFence.polygons[2].polygon[1]``."""
    for pattern, path in _PLAN_PATH_OF:
        field, found = pattern.subn(path, field, count=1)
        if found:
            return field
    return field


def _section(document: dict[str, Any], key: str, reader: _PlanReader) -> dict[str, Any] | None:
    """A fence or rally section of version 2, or ``None``: absent, or of another version (left
    out with a warning if it holds anything)."""
    if key not in document:
        return None
    section = reader.expect(document[key], key, "object")
    version = reader.get(section, "version", key, "int")
    if version == 2:
        return section
    if any(isinstance(value, list) and value for value in section.values()):
        reader.warn(
            f"{key}.version",
            f"{version}: QGroundControl reads version 2 only; the {key} section is left out",
        )
    return None


def _read_fence(document: dict[str, Any], flavour: str, reader: _PlanReader) -> Mission | None:
    section = _section(document, "geoFence", reader)
    if section is None:
        return None
    polygons = []
    for index, entry in enumerate(reader.get(section, "polygons", "geoFence", "list")):
        path = f"geoFence.polygons[{index}]"
        entry = reader.expect(entry, path, "object")
        reader.equal(entry, "version", path, 1)
        vertices = reader.get(entry, "polygon", path, "list")
        for number, vertex in enumerate(vertices):
            _numbers(vertex, 2, f"{path}.polygon[{number}]", "[lat, lon]", reader)
        polygons.append(
            FencePolygon(
                [tuple(vertex) for vertex in vertices],
                reader.get(entry, "inclusion", path, "bool"),
                _group(entry, path, reader),
            )
        )
    circles = []
    for index, entry in enumerate(reader.get(section, "circles", "geoFence", "list")):
        path = f"geoFence.circles[{index}]"
        entry = reader.expect(entry, path, "object")
        reader.equal(entry, "version", path, 1)
        circle = reader.get(entry, "circle", path, "object")
        lat, lon = _numbers(
            reader.get(circle, "center", f"{path}.circle", "list"),
            2,
            f"{path}.circle.center",
            "[lat, lon]",
            reader,
        )
        radius = reader.get(circle, "radius", f"{path}.circle", "number")
        circles.append(
            FenceCircle(
                lat,
                lon,
                radius,
                reader.get(entry, "inclusion", path, "bool"),
                _group(entry, path, reader),
            )
        )
    breach = section.get("breachReturn")
    return_point = (
        None
        if breach is None
        else _numbers(breach, 3, "geoFence.breachReturn", "[lat, lon, alt]", reader)
    )
    if not (polygons or circles or return_point):
        return None
    try:
        return build_fence(polygons, circles, return_point=return_point, flavour=flavour)
    except MissionError as exc:
        raise reader.error(_plan_path(exc.field), exc.reason) from exc


def _read_rally(document: dict[str, Any], flavour: str, reader: _PlanReader) -> Mission | None:
    section = _section(document, "rallyPoints", reader)
    if section is None:
        return None
    points = [
        _numbers(point, 3, f"rallyPoints.points[{index}]", "[lat, lon, alt]", reader)
        for index, point in enumerate(reader.get(section, "points", "rallyPoints", "list"))
    ]
    if not points:
        return None
    try:
        return build_rally(points, flavour=flavour)
    except MissionError as exc:
        raise reader.error(_plan_path(exc.field), exc.reason) from exc


def _numbers(value: Any, count: int, where: str, form: str, reader: _PlanReader) -> list[Any]:
    """A JSON list of ``count`` numbers (``form`` names them for the error)."""
    if not isinstance(value, list) or len(value) != count:
        raise reader.error(where, f"expected {form}, got {json.dumps(value)}")
    for index, number in enumerate(value):
        reader.expect(number, f"{where}[{index}]", "number")
    return value


def _group(entry: dict[str, Any], path: str, reader: _PlanReader) -> int:
    """The inclusion group curveplan writes beside QGroundControl's keys (0 without one)."""
    return reader.expect(entry.get("group", 0), f"{path}.group", "int")


def _planned_home(mission: dict[str, Any], reader: _PlanReader) -> Origin:
    position = reader.get(mission, "plannedHomePosition", "mission", "list")
    if len(position) != 3:
        raise reader.error(
            "mission.plannedHomePosition", f"expected [lat, lon, alt], got {len(position)} values"
        )
    for index, value in enumerate(position):
        reader.expect(value, f"mission.plannedHomePosition[{index}]", "number")
    try:
        return Origin(*position)
    except GeoError as exc:
        index = ("origin.lat", "origin.lon", "origin.alt_m").index(exc.field)
        raise reader.error(f"mission.plannedHomePosition[{index}]", exc.reason) from exc


def _simple_items(entry: Any, path: str, reader: _PlanReader) -> list[tuple[str, Any]]:
    """The simple items an entry of ``mission.items`` flies, with their JSON paths: itself, or
    those QGroundControl stored in a survey or corridor scan."""
    entry = reader.expect(entry, path, "object")
    kind = entry.get("type")
    if kind == "SimpleItem":
        return [(path, entry)]
    if kind != "ComplexItem":
        raise reader.error(f"{path}.type", f"expected 'SimpleItem' or 'ComplexItem', got {kind!r}")
    transect = entry.get("TransectStyleComplexItem")
    stored = transect.get("Items") if isinstance(transect, dict) else None
    if not isinstance(stored, list):
        raise reader.error(
            path,
            f"a {entry.get('complexItemType')!r} complex item holds no mission items "
            "(TransectStyleComplexItem.Items): QGroundControl makes them when it opens the plan",
        )
    inner = f"{path}.TransectStyleComplexItem.Items"
    return [(f"{inner}[{index}]", simple) for index, simple in enumerate(stored)]


def _read_item(entry: Any, path: str, seq: int, reader: _PlanReader) -> MissionItem:
    """One SimpleItem (ranges not yet checked but for what a MissionItem cannot hold)."""
    entry = reader.expect(entry, path, "object")
    kind = entry.get("type")
    if kind != "SimpleItem":
        raise reader.error(f"{path}.type", f"expected 'SimpleItem', got {kind!r}")
    frame = reader.get(entry, "frame", path, "int")
    command = reader.get(entry, "command", path, "int")
    numbers = _seven_numbers(entry, path, reader)
    for index, value in enumerate(numbers):
        reader.expect(value, _number_path(entry, path, index), "number or null")
    if numbers[6] is None and entry.get("AltitudeMode") == _CALCULATED_ABOVE_TERRAIN:
        raise reader.error(
            _number_path(entry, path, 6),
            "null: QGroundControl works this altitude out from terrain data when it uploads "
            "(AltitudeMode 3, calculated above terrain), and the plan holds none to fly",
        )
    values: dict[str, Any] = {}
    try:
        for index, (name, value) in enumerate(zip(PARAM_FIELDS, numbers, strict=True)):
            where = _number_path(entry, path, index)
            values[name] = _read_number(name, value, frame, command, where, reader)
    except MissionError as exc:
        raise reader.error(exc.field, exc.reason) from exc
    current = entry.get("current", _default_current(seq))
    return MissionItem(
        seq=seq,
        frame=frame,
        command=command,
        current=reader.expect(current, f"{path}.current", "int"),
        autocontinue=int(reader.get(entry, "autoContinue", path, "bool")),
        **values,
    )


def _seven_numbers(entry: dict[str, Any], path: str, reader: _PlanReader) -> list[Any]:
    """Params 1-7: ``params``, or in the older form four ``params`` and ``coordinate``."""
    params = reader.get(entry, "params", path, "list")
    if "coordinate" not in entry:
        if len(params) != 7:
            raise reader.error(f"{path}.params", f"expected 7 values, got {len(params)}")
        return params
    coordinate = reader.get(entry, "coordinate", path, "list")
    if len(params) != 4 or len(coordinate) != 3:
        raise reader.error(
            path,
            "expected 7 params, or 4 params and a coordinate [lat, lon, alt] (the older form), "
            f"got {len(params)} and {len(coordinate)}",
        )
    return [*params, *coordinate]


def _number_path(entry: dict[str, Any], path: str, index: int) -> str:
    if "coordinate" in entry and index >= 4:
        return f"{path}.coordinate[{index - 4}]"
    return f"{path}.params[{index}]"


def _read_number(
    name: str, value: float | None, frame: int, command: int, where: str, reader: _PlanReader
) -> int | float:
    """Param ``name`` (at JSON path ``where``) of a SimpleItem: null is NaN ("not set", as
    QGroundControl writes it) but for params 5/6 with a position, which need one; params 5/6
    become the wire's integers. A :class:`MissionError` names ``where``."""
    if name not in ("x", "y"):
        return math.nan if value is None else check_float32(value, where)
    if value is None:
        if xy_scale(frame, command) == 1:
            return 0  # unset, where the wire has an integer: 0, as MAVSDK reads it
        raise MissionError(where, "expected a number, got null")
    finite_number(value, where)  # json.loads gives inf for 1e999
    wire, changed = wire_xy(value, frame, command, name)
    if changed:
        reader.warn(where, changed)
    return wire
