"""QGC WPL 110 (``.waypoints``, ArduPilot's ``.txt``: Mission Planner, MAVProxy, QGroundControl).

``QGC WPL 110`` then one tab-separated line per item: ``INDEX CURRENT FRAME COMMAND P1 P2 P3
P4 P5 P6 P7 AUTOCONTINUE``, where P5-P7 are LAT LON ALT for an item with a position. Line 0 is
always the home position, as ArduPilot tools expect (QGroundControl too reads line 0 of a 110
file as the planned home): for ``ardupilot`` it is the mission's item 0; for ``px4``, which has
no home item, a home line is written from ``mission.home`` and the items follow from index 1
(they get their seq back, from 0, on reading).

P5 and P6 are written as the wire's integers read (:mod:`mavlink.mission.wire`), exactly, so that
they read back to the same integer: a latitude/longitude with 8 decimals of degrees (like Mission
Planner), metres of a local frame with 4, any other value as the integer it is. The other params
and P7 as the shortest decimal of their float32 value. NaN is written ``NaN``: pymavlink and
MAVProxy read it with ``float()``, Mission Planner with ``double.Parse``, and QGroundControl with
``QString::toDouble``, all of which take that spelling.

Reading is as lenient as pymavlink's ``mavwp``: fields separated by any whitespace, blank lines
and ``#`` comments skipped, Windows line ends and a byte-order mark accepted, Mission Planner's
home with command 0 read as NAV_WAYPOINT. INDEX is not trusted: the items are numbered in file
order, as mavwp and MAVSDK number them, with a warning where the file says otherwise. Where the
wire carries P5/P6 as plain integers, a fraction is cut toward zero (with a warning) and NaN
("unset") is 0.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from pymavlink.dialects.v20.ardupilotmega import MAV_CMD_DO_JUMP

from mavlink.mission.checks import MissionError, check_float32, check_item, finite_number
from mavlink.mission.files.common import (
    FileReader,
    MissionFileError,
    OnWarning,
    check_writable,
    python_warning,
)
from mavlink.mission.float32 import float32_text
from mavlink.mission.geo import Origin
from mavlink.mission.items import FLOAT_FIELDS, Command, Frame, MissionItem
from mavlink.mission.model import Mission, check_flavour, home_item, home_of
from mavlink.mission.wire import (
    DEG_E7,
    METRE_E4,
    PARAM_FIELDS,
    has_global_position,
    wire_xy,
    xy_scale,
)

__all__ = ["WPL_HEADER", "dumps_waypoints", "loads_waypoints"]

WPL_HEADER = "QGC WPL 110"
# The MissionItem field each column holds, in order, and the column's name.
_WPL_FIELDS = ("seq", "current", "frame", "command", *PARAM_FIELDS, "autocontinue")
# fmt: off
_COLUMN_OF = dict(zip(_WPL_FIELDS, ("INDEX", "CURRENT", "FRAME", "COMMAND", "P1", "P2", "P3",
                                    "P4", "P5", "P6", "P7", "AUTOCONTINUE"), strict=True))
# fmt: on
_POSITION_COLUMN_OF = {"x": "LAT", "y": "LON", "z": "ALT"}
_FLOATS = frozenset(FLOAT_FIELDS)  # the columns written and read as float32
# Decimals written for each scale of P5/P6: 8 of degrees, as Mission Planner writes them.
_DECIMALS = {DEG_E7: 8, METRE_E4: 4}


def _column(name: str, frame: int, command: int) -> str:
    """A field's column as messages name it: LAT, LON and ALT only where they are a position."""
    if name in _POSITION_COLUMN_OF and has_global_position(frame, command):
        return _POSITION_COLUMN_OF[name]
    return _COLUMN_OF[name]


def _wpl_float(value: float) -> str:
    return "NaN" if math.isnan(value) else float32_text(value)


def _exact_decimal(value: int, scale: int) -> str:
    """The exact decimal of ``value / scale``: ``(-1234567, DEG_E7)`` -> ``-0.12345670``."""
    if scale == 1:
        return str(value)
    decimals = _DECIMALS[scale]
    whole, fraction = divmod(abs(value), scale)
    return f"{'-' if value < 0 else ''}{whole}.{fraction * 10**decimals // scale:0{decimals}d}"


def dumps_waypoints(mission: Mission) -> str:
    """The mission as a QGC WPL 110 file (see the module docstring for line 0)."""
    home = check_writable(mission)
    items = mission.items
    if mission.flavour == "px4":
        items = (home_item(home, current=0), *(item.with_seq(item.seq + 1) for item in items))
    return "\n".join([WPL_HEADER, *map(_wpl_line, items)]) + "\n"


def _wpl_line(item: MissionItem) -> str:
    scale = xy_scale(item.frame, item.command)
    return "\t".join(_wpl_text(getattr(item, name), name, scale) for name in _WPL_FIELDS)


def _wpl_text(value: Any, name: str, scale: int) -> str:
    """One column's text: x and y by their wire ``scale``, floats as float32, ints as they are."""
    if name in ("x", "y"):
        return _exact_decimal(value, scale)
    return _wpl_float(value) if name in _FLOATS else str(value)


def _parse_wpl_line(
    fields: list[str],
    first: bool,
    error: Callable[[str], MissionFileError],
    warn: Callable[[str], None],
) -> dict[str, Any]:
    """The MissionItem fields of one line (numbers parsed, ranges not yet checked). ``first``:
    the first line after the header, where Mission Planner writes home with command 0."""
    if len(fields) != len(_WPL_FIELDS):
        raise error(f"expected {len(_WPL_FIELDS)} tab-separated fields, got {len(fields)}")
    values: dict[str, Any] = {}
    for name, text in zip(_WPL_FIELDS, fields, strict=True):
        # FRAME and COMMAND come before the params: what P5-P7 mean is known by then.
        column = _column(name, values.get("frame", -1), values.get("command", -1))
        try:
            if name in ("x", "y"):
                values[name] = _parse_xy(text, column, name, values, warn)
            elif name in _FLOATS:
                values[name] = check_float32(_parse_float(text, column), column)
            else:
                values[name] = _parse_int(text, column)
        except MissionError as exc:
            raise error(f"{column}: {exc.reason}") from exc
        if name == "command" and first and values["command"] == 0:
            values["command"] = Command.NAV_WAYPOINT  # Mission Planner's home, as mavwp reads it
    return values


def _parse_xy(
    text: str, column: str, name: str, values: dict[str, Any], warn: Callable[[str], None]
) -> int:
    """P5 or P6 as the wire's integer ``name`` (``x``, ``y``), given the line's frame and
    command; a :class:`MissionError` names the ``column``."""
    frame, command = values["frame"], values["command"]
    number = _parse_float(text, column)
    if math.isnan(number) and xy_scale(frame, command) == 1:
        return 0  # unset, where the wire has an integer: 0, as MAVSDK reads it
    wire, changed = wire_xy(finite_number(number, column), frame, command, name)
    if changed:
        warn(f"{column}: {changed}")
    return wire


def _parse_int(text: str, column: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise MissionError(column, f"expected an integer, got {text!r}") from None


def _parse_float(text: str, column: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise MissionError(column, f"expected a number, got {text!r}") from None


def loads_waypoints(
    text: str,
    *,
    flavour: str = "ardupilot",
    source: str | None = None,
    on_warning: OnWarning = python_warning,
) -> Mission:
    """Read a QGC WPL 110 file (see the module docstring). Line 0 is home: item 0 for
    ``ardupilot``, ``mission.home`` (and not an item) for ``px4``. What reading changes (the
    numbering, a fraction) goes to ``on_warning``, once the file is known to be readable."""
    check_flavour(flavour)
    lines = text.removeprefix("\ufeff").splitlines()
    header = lines[0].strip() if lines else ""
    if header != WPL_HEADER:
        got = repr(header) if lines else "an empty file"
        raise MissionFileError(
            source, "line 1", f"expected the header {WPL_HEADER!r}, got {got}", line=1
        )
    reader = FileReader(source)
    items: list[MissionItem] = []
    line_of: list[int] = []
    home: Origin | None = None
    renumbered: tuple[int, int, int] | None = None  # the first line whose INDEX was not its place
    for number, line in enumerate(lines[1:], start=2):
        if not line.strip() or line.lstrip().startswith("#"):
            continue

        def error(reason: str, number: int = number) -> MissionFileError:
            return reader.error(f"line {number}", reason, line=number)

        def warn(reason: str, number: int = number) -> None:
            reader.warn(f"line {number}", reason, line=number)

        values = _parse_wpl_line(line.split(), not (items or home), error, warn)
        index = len(items) + (home is not None)
        if values["seq"] != index and renumbered is None:
            renumbered = (number, values["seq"], index)
        if index == 0 and flavour == "px4":
            home = _wpl_home(MissionItem(**{**values, "seq": 0}), error)
            continue
        values["seq"] = len(items)
        items.append(MissionItem(**values))
        line_of.append(number)

    def locate(index: int, name: str | None, reason: str) -> MissionFileError:
        number, item = line_of[index], items[index]
        return reader.error(
            f"line {number}",
            f"{_column(name, item.frame, item.command)}: {reason}" if name else reason,
            line=number,
        )

    mission = reader.mission(items, flavour, home, locate, "")
    if renumbered is not None:
        number, written, index = renumbered
        reader.warn(f"line {number}", _renumbering(written, index, mission), line=number)
    reader.give_warnings(on_warning)
    return mission


def _renumbering(written: int, index: int, mission: Mission) -> str:
    reason = (
        f"INDEX: {written} read as {index}: the items are numbered in file order, as pymavlink "
        "and MAVSDK read them"
    )
    # A jump names its target by seq: it now lands where the renumbered item is, as in those tools.
    if any(item.command == MAV_CMD_DO_JUMP for item in mission.items):
        reason += "; DO_JUMP targets (P1) are left as written"
    return reason


def _wpl_home(item: MissionItem, error: Callable[[str], MissionFileError]) -> Origin:
    """The home of a px4 file, from its line 0 (which is not a mission item)."""
    try:
        check_item(item, "home")
    except MissionError as exc:
        name = exc.field.rsplit(".", 1)[-1]
        raise error(f"{_column(name, item.frame, item.command)}: {exc.reason}") from exc
    if item.frame not in (Frame.GLOBAL, Frame.GLOBAL_INT):
        raise error(f"FRAME: the home line is in frame GLOBAL (0), got {item.frame}")
    if not has_global_position(item.frame, item.command):
        raise error(f"COMMAND: the home line is a command with a position, got {item.command}")
    return home_of(item)  # in range: check_item passed
