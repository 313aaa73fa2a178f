"""QGC WPL 110 (``.waypoints``: Mission Planner, MAVProxy, QGroundControl).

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
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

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
from mavlink.geo import Origin
from mavlink.items import Command, Frame, MissionItem
from mavlink.mission import Mission, MissionError, check_float32, check_item, home_item

__all__ = ["dumps_waypoints", "loads_waypoints", "read_waypoints", "write_waypoints"]

WPL_HEADER = "QGC WPL 110"
# fmt: off
WPL_COLUMNS = ("INDEX", "CURRENT", "FRAME", "COMMAND", "P1", "P2", "P3", "P4",
               "LAT", "LON", "ALT", "AUTOCONTINUE")
# fmt: on
# The MissionItem field each column holds, in the same order.
_WPL_FIELDS = ("seq", "current", "frame", "command", *NUMBER_FIELDS, "autocontinue")
_WPL_COLUMN_OF = dict(zip(_WPL_FIELDS, WPL_COLUMNS, strict=True))
_FLOAT_FIELDS = frozenset({"param1", "param2", "param3", "param4", "z"})


def _wpl_float(value: float) -> str:
    return "NaN" if math.isnan(value) else str(np.float32(value))


def _wpl_degrees(value_e7: int) -> str:
    """The exact decimal of ``value_e7 / 1e7`` with 8 decimals: ``-1234567`` -> ``-0.12345670``."""
    whole, fraction = divmod(abs(value_e7), DEG_E7)
    return f"{'-' if value_e7 < 0 else ''}{whole}.{fraction:07d}0"


def dumps_waypoints(mission: Mission) -> str:
    """The mission as a QGC WPL 110 file (see the module docstring for line 0)."""
    home = check_writable(mission)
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
            values[name] = e7_from_degrees(number)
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
    check_flavour(flavour)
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
        index, name = item_and_field(exc.field)
        if index is None:
            raise MissionFileError(source, "", exc.reason) from exc
        number = line_of[index]
        reason = f"{_WPL_COLUMN_OF[name]}: {exc.reason}" if name in _WPL_COLUMN_OF else exc.reason
        raise MissionFileError(source, f"line {number}", reason, line=number) from exc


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
    return loads_waypoints(read_text(Path(path)), flavour=flavour, source=str(path))
