"""What every mission file format shares: its error and warning, the atomic writer, reading
text, and params 5/6 as the wire's integers.

The WPL and ``.plan`` readers and writers both turn a command's params 5 and 6 into the wire's
int32 ``x`` and ``y`` by the rule of :mod:`mavlink.mission.wire` (degrees x 1e7 for a position in a
global frame, metres x 1e4 in a local one, else the plain value) and name an item's seven numbers in
the same order, so those live here once.
"""

from __future__ import annotations

import os
import re
import uuid
import warnings
from collections.abc import Callable
from pathlib import Path

from mavlink.errors import InvalidMission
from mavlink.mission.geo import Origin
from mavlink.mission.items import MissionType
from mavlink.mission.model import FLAVOURS, Mission, MissionError
from mavlink.mission.wire import POSITION_COMMANDS, xy_scale, xy_to_wire

# The MissionItem fields a WPL line holds in its columns P1 .. P7 and a .plan item in params[0..6].
NUMBER_FIELDS = ("param1", "param2", "param3", "param4", "x", "y", "z")


def _located(source: str | None, where: str, reason: str) -> str:
    return ": ".join(part for part in (source, where, reason) if part)


class MissionFileError(InvalidMission):
    """A mission file that cannot be read (an input error, a ``ValueError``, in
    :mod:`mavlink.errors`' tree).

    ``field`` is where: ``line 4`` in a WPL file, a JSON path such as ``mission.items[2].params``
    in a ``.plan`` (``""`` for the file as a whole); ``reason`` says why; ``source`` is the file
    (or ``.plan``) it came from and ``line`` the 1-based line number when known. The message is
    ``"<source>: <field>: <reason>"``, leaving out the parts that are empty.
    """

    def __init__(self, source: str | None, where: str, reason: str, *, line: int | None = None):
        super().__init__(where, reason, message=_located(source, where, reason))
        self.source = source
        self.line = line


class MissionFileWarning(UserWarning):
    """Something a reader changed or left out of a file it read (the file is still read):
    renumbered lines, a fence it does not read, a fraction the wire cannot carry.

    Its text reads like :class:`MissionFileError`'s (``source: where: reason``); ``field``,
    ``reason`` and ``line`` are as there.
    """

    def __init__(self, source: str | None, where: str, reason: str, *, line: int | None = None):
        super().__init__(_located(source, where, reason))
        self.field = where
        self.reason = reason
        self.line = line


#: What a reader calls with each warning (``on_warning=``): e.g. ``list.append``, or a printer.
OnWarning = Callable[[MissionFileWarning], None]


def python_warning(warning: MissionFileWarning) -> None:
    """The readers' default ``on_warning``: Python's warnings machinery, which shows each on
    stderr unless the program filters them, so that a warning is never lost unasked."""
    warnings.warn(warning, stacklevel=2)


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


def wire_xy(value: float, frame: int, command: int, name: str) -> tuple[int, str | None]:
    """A finite param 5 or 6 read from a file as MISSION_ITEM_INT's ``name`` (``x`` or ``y``) by
    the rule of :func:`mavlink.mission.wire.xy_scale`; and, if the wire cannot carry it as it is (a
    fraction where the wire has a plain integer), the reason for a warning, saying why."""
    scale = xy_scale(frame, command)
    wire = xy_to_wire(value, scale)
    if scale != 1 or wire == value:
        return wire, None
    why = (
        f"params 5/6 are no position in frame {frame}"
        if command in POSITION_COMMANDS
        else f"command {command} has no position in params 5/6"
    )
    return (
        wire,
        f"{value!r} goes on the wire as the integer {wire} (MISSION_ITEM_INT.{name}): {why}",
    )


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
        data = path.read_bytes()
    except OSError as exc:  # a user's mistake (a typo, a folder), said as plainly as a bad line
        raise MissionFileError(str(path), "", f"cannot read: {exc.strerror}") from exc
    try:
        return data.decode("utf-8-sig")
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
