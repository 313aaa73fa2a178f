"""What every mission file format shares: its error and warning, the reader that names where a
fault is and keeps the warnings, the atomic writer, and reading text."""

from __future__ import annotations

import os
import re
import uuid
import warnings
from collections.abc import Callable
from pathlib import Path

from mavlink.errors import InvalidMission
from mavlink.mission.checks import MissionError
from mavlink.mission.geo import Origin
from mavlink.mission.items import MissionItem, MissionType
from mavlink.mission.model import Mission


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
    """A file's mission is a flight plan (a fence or rally points go beside it, in a ``.plan``)
    and always carries a home; return it."""
    if mission.mission_type != MissionType.MISSION:
        raise MissionError(
            "mission.mission_type",
            "a mission file's mission is a flight plan (type 0); a fence or rally points go "
            "beside one, in a .plan",
        )
    if mission.home is None:
        raise MissionError("mission.home", "unknown: a mission file needs a home position")
    return mission.home


def _item_and_field(field: str) -> tuple[int | None, str | None]:
    """``mission.items[3].x`` -> ``(3, "x")``; ``mission`` -> ``(None, None)``."""
    found = re.fullmatch(r"mission\.items\[(\d+)\](?:\.(\w+))?", field)
    return (int(found.group(1)), found.group(2)) if found else (None, None)


#: Where a reader's item ``index`` (and its ``field``, if named) stands in the file, as the error
#: saying ``reason``: ``locate(2, "x", reason)`` -> the error at ``line 4: P5``.
Locate = Callable[[int, str | None, str], MissionFileError]


class FileReader:
    """What a reader keeps while it reads one file: the ``source`` its errors and warnings name,
    and the warnings, given out only once the whole file is known to be readable."""

    def __init__(self, source: str | None) -> None:
        self.source = source
        self.warnings: list[MissionFileWarning] = []

    def error(self, where: str, reason: str, *, line: int | None = None) -> MissionFileError:
        return MissionFileError(self.source, where, reason, line=line)

    def warn(self, where: str, reason: str, *, line: int | None = None) -> None:
        self.warnings.append(MissionFileWarning(self.source, where, reason, line=line))

    def mission(
        self,
        items: list[MissionItem],
        flavour: str,
        home: Origin | None,
        locate: Locate,
        whole: str,
    ) -> Mission:
        """The :class:`Mission` of the items read. The Mission names the item and field of a
        fault; ``locate`` turns that into the place in the file (a line and column, a JSON
        path), and a fault of the mission as a whole is at ``whole``."""
        try:
            return Mission.from_items(items, flavour=flavour, home=home)
        except MissionError as exc:
            index, name = _item_and_field(exc.field)
            if index is None:
                raise self.error(whole, exc.reason) from exc
            raise locate(index, name, exc.reason) from exc

    def give_warnings(self, on_warning: OnWarning) -> None:
        """Each warning to ``on_warning``, in the file's order of lines where they have one."""
        for warning in sorted(self.warnings, key=lambda warning: warning.line or 0):
            on_warning(warning)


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
