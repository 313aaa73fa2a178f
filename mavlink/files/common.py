"""What every mission file format shares: its error, the atomic writer, reading text, degrees.

The WPL and ``.plan`` readers and writers both hold the wire's latitude and longitude as integer
degrees x 1e7 and name an item's seven numbers in the same order, so those live here once.
"""

from __future__ import annotations

import os
import re
import uuid
from pathlib import Path

from mavlink.errors import InvalidMission
from mavlink.geo import Origin
from mavlink.items import MissionType
from mavlink.mission import FLAVOURS, Mission, MissionError

DEG_E7 = 10**7
# The MissionItem fields a WPL line holds in its columns P1 .. ALT and a .plan item in params[0..6].
NUMBER_FIELDS = ("param1", "param2", "param3", "param4", "x", "y", "z")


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


def check_writable(mission: Mission) -> Origin:
    """Files hold missions (not fences) and always carry a home; return it."""
    if mission.mission_type != MissionType.MISSION:
        raise MissionError("mission.mission_type", "mission files hold missions (type 0) only")
    if mission.home is None:
        raise MissionError("mission.home", "unknown: a mission file needs a home position")
    return mission.home


def check_flavour(flavour: str) -> None:
    """A reader's ``flavour`` argument is one the missions know."""
    if flavour not in FLAVOURS:
        raise MissionError("mission.flavour", f"expected 'ardupilot' or 'px4', got {flavour!r}")


def e7_from_degrees(degrees: float) -> int:
    """Degrees as the wire's integer degrees x 1e7 (nearest), as every reader stores them."""
    return round(degrees * DEG_E7)


def item_and_field(field: str) -> tuple[int | None, str | None]:
    """``mission.items[3].x`` -> ``(3, "x")``; ``mission`` -> ``(None, None)``.

    The Mission names the item and field of a fault; the readers turn that into a line and column
    or a JSON path.
    """
    found = re.fullmatch(r"mission\.items\[(\d+)\](?:\.(\w+))?", field)
    return (int(found.group(1)), found.group(2)) if found else (None, None)


def read_text(path: Path) -> str:
    """The file as UTF-8 text (a leading byte-order mark dropped); errors start with the path."""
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
