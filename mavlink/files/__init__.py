"""Mission files other tools open: QGC WPL 110 (``.waypoints``), QGroundControl ``.plan``, GeoJSON.

Every writer has a string form (``dumps_*``) and a path form (``write_*``) that writes atomically:
the text goes to a temporary file in the same folder, is flushed to disk, and replaces the old
file with ``os.replace``, so a crash leaves either the old file or the new one, never half of
one. The readers (``loads_*`` / ``read_*``) return a whole :class:`~mavlink.mission.Mission` or
raise :class:`MissionFileError` with the line (WPL) or JSON path (``.plan``) of the first fault;
``write`` then ``read`` gives back an equal mission (``==``).

One module per format (:mod:`~mavlink.files.wpl`, :mod:`~mavlink.files.qgc_plan`,
:mod:`~mavlink.files.geojson`) over :mod:`~mavlink.files.common` (the error, the atomic writer,
reading text); this package holds their public API and the choice of format by file extension.
"""

from __future__ import annotations

import os
from pathlib import Path

from mavlink.files.common import MissionFileError
from mavlink.files.common import write_atomically as write_atomically
from mavlink.files.geojson import dumps_geojson, geojson_document, write_geojson
from mavlink.files.qgc_plan import dumps_plan, loads_plan, plan_document, read_plan, write_plan
from mavlink.files.wpl import dumps_waypoints, loads_waypoints, read_waypoints, write_waypoints
from mavlink.mission import Mission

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
