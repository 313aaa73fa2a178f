"""Mission files other tools open: QGC WPL 110 (``.waypoints``, ArduPilot's ``.txt``),
QGroundControl ``.plan``, GeoJSON.

Every writer has a string form (``dumps_*``) and a path form (``write_*``) that writes atomically:
the text goes to a temporary file in the same folder, is flushed to disk, and replaces the old
file with ``os.replace``, so a crash leaves either the old file or the new one, never half of
one. The readers (``loads_*`` / ``read_*``) return a whole :class:`~mavlink.mission.Mission` or
raise :class:`MissionFileError` with the line (WPL) or JSON path (``.plan``) of the first fault;
``write`` then ``read`` gives back an equal mission (``==``), whatever its items.

Fences and rally points (:mod:`mavlink.mission.fence`) go in a ``.plan`` beside the mission
(``dumps_plan(mission, fence=..., rally=...)``; :func:`loads_plan_file` / :func:`read_plan_file`
give back a :class:`PlanFile` of all three) and on a GeoJSON map (``geojson_document(mission,
fence=..., rally=...)``). QGC WPL 110 holds one flight plan and nothing else (QGroundControl's
110 reader takes no fence): a fence or rally points for a WPL file are refused, never dropped.

What a reader changes or leaves out of a file it still reads (renumbered lines, a fence, a
fraction the wire cannot carry) it reports as a :class:`MissionFileWarning`, to the
``on_warning`` callable it is given (``on_warning=found.append`` collects them); by default
they go to Python's :mod:`warnings`, so none is lost unasked.

One module per format (:mod:`~mavlink.mission.files.wpl`, :mod:`~mavlink.mission.files.qgc_plan`,
:mod:`~mavlink.mission.files.geojson`), each between text and a mission, over
:mod:`~mavlink.mission.files.common` (the error and warning, the atomic writer, reading text);
this package holds their public API, every path form (``read_*``, ``write_*``), the choice of
format by content for reading (:func:`read_mission_file`) and by extension for writing.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from mavlink.mission.files.common import (
    MissionFileError,
    MissionFileWarning,
    OnWarning,
    python_warning,
    read_text,
    write_atomically,
)
from mavlink.mission.files.geojson import dumps_geojson, geojson_document
from mavlink.mission.files.qgc_plan import (
    PlanFile,
    dumps_plan,
    loads_plan,
    loads_plan_file,
    plan_document,
)
from mavlink.mission.files.wpl import WPL_HEADER, dumps_waypoints, loads_waypoints
from mavlink.mission.model import Mission

PathLike = str | os.PathLike[str]

__all__ = [
    "MissionFileError",
    "MissionFileWarning",
    "PlanFile",
    "dumps_geojson",
    "dumps_plan",
    "dumps_waypoints",
    "geojson_document",
    "loads_mission_file",
    "loads_plan",
    "loads_plan_file",
    "loads_waypoints",
    "plan_document",
    "read_mission_file",
    "read_plan",
    "read_plan_file",
    "read_waypoints",
    "write_atomically",
    "write_geojson",
    "write_mission_file",
    "write_plan",
    "write_waypoints",
]

_EXPECTED = (
    f"expected a QGC WPL 110 file (first line {WPL_HEADER!r}) or a QGroundControl plan "
    '(a JSON object with "fileType": "Plan")'
)


def loads_mission_file(
    text: str,
    *,
    flavour: str | None = None,
    source: str | None = None,
    on_warning: OnWarning = python_warning,
) -> Mission:
    """Read a QGC WPL 110 file or a ``.plan``, told apart by content, not name (ArduPilot's
    missions are ``.txt``): a first line ``QGC WPL 110``, or a JSON object. ``flavour`` defaults
    to ``ardupilot`` for WPL and to the plan's firmware type."""
    body = text.removeprefix("\ufeff")
    first = body.split("\n", 1)[0].strip()
    if first == WPL_HEADER:
        return loads_waypoints(
            text, flavour=flavour or "ardupilot", source=source, on_warning=on_warning
        )
    if body.lstrip().startswith("{"):  # the plan reader names what is wrong with it, if anything
        return loads_plan(text, flavour=flavour, source=source, on_warning=on_warning)
    got = repr(first[:40]) if first else "an empty file"  # a line, not a whole binary-ish file
    raise MissionFileError(source, "", f"not a mission file: {_EXPECTED}; got {got}")


def read_waypoints(
    path: PathLike, *, flavour: str = "ardupilot", on_warning: OnWarning = python_warning
) -> Mission:
    """Read a ``.waypoints`` file with :func:`loads_waypoints`; errors start with the path."""
    return _read(loads_waypoints, path, flavour=flavour, on_warning=on_warning)


def read_plan(
    path: PathLike, *, flavour: str | None = None, on_warning: OnWarning = python_warning
) -> Mission:
    """Read a ``.plan`` file with :func:`loads_plan`; errors start with the path."""
    return _read(loads_plan, path, flavour=flavour, on_warning=on_warning)


def read_plan_file(
    path: PathLike, *, flavour: str | None = None, on_warning: OnWarning = python_warning
) -> PlanFile:
    """Read a ``.plan`` file's mission, fence and rally points with :func:`loads_plan_file`;
    errors start with the path."""
    return loads_plan_file(
        read_text(Path(path)), source=str(path), flavour=flavour, on_warning=on_warning
    )


def read_mission_file(
    path: PathLike, *, flavour: str | None = None, on_warning: OnWarning = python_warning
) -> Mission:
    """Read a mission file with :func:`loads_mission_file` (for ``curveplan upload``); errors
    and warnings start with the path."""
    return _read(loads_mission_file, path, flavour=flavour, on_warning=on_warning)


def _read(loads: Callable[..., Mission], path: PathLike, **options: Any) -> Mission:
    return loads(read_text(Path(path)), source=str(path), **options)


def write_waypoints(path: PathLike, mission: Mission) -> None:
    """Write :func:`dumps_waypoints` to ``path`` atomically."""
    write_atomically(Path(path), dumps_waypoints(mission))


def write_plan(
    path: PathLike, mission: Mission, *, fence: Mission | None = None, rally: Mission | None = None
) -> None:
    """Write :func:`dumps_plan` (the mission, and the fence and rally points if given) to
    ``path`` atomically."""
    write_atomically(Path(path), dumps_plan(mission, fence=fence, rally=rally))


def write_geojson(path: PathLike, mission: Mission, **curve: Any) -> None:
    """Write :func:`dumps_geojson` to ``path`` atomically."""
    write_atomically(Path(path), dumps_geojson(mission, **curve))


def write_mission_file(
    path: PathLike, mission: Mission, *, fence: Mission | None = None, rally: Mission | None = None
) -> None:
    """Write a ``.waypoints`` (or ArduPilot's ``.txt``: the same QGC WPL 110) or ``.plan``
    file, chosen by extension, atomically. Only a ``.plan`` holds a ``fence`` and ``rally``
    points: given for a WPL file, they are refused (a :class:`MissionFileError`) rather than
    left out."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".waypoints", ".txt"):
        if fence is not None or rally is not None:
            raise MissionFileError(
                str(path),
                "",
                "QGC WPL 110 holds a flight plan only, no fence or rally points: write a .plan",
            )
        write_waypoints(path, mission)
    elif suffix == ".plan":
        write_plan(path, mission, fence=fence, rally=rally)
    else:
        raise MissionFileError(
            str(path),
            "",
            f"unknown mission file type {path.suffix!r}: expected .waypoints, .txt or .plan",
        )
