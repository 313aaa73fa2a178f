"""The mock autopilot's memory: one list of items per mission type, optionally kept in a file.

The file is JSON (NaN parameters written as ``null``, as QGroundControl's ``.plan`` does),
rewritten atomically after every change (a temporary file in the same folder, fsync, then
``os.replace``), so a crash never leaves half a mission; it is read back when the mock starts.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import threading
from dataclasses import asdict, replace
from pathlib import Path

from mavlink.mission.items import FIELDS, STORED_TYPES, MissionItem, MissionType

_FORMAT = "curveplan-mock-autopilot"
_VERSION = 1


class MissionStore:
    """Missions by type; thread-safe, so a test may read what the mock's thread wrote.

    ``home``: the item kept at seq 0 of the flight plan when it is otherwise empty (ArduPilot
    stores home there), or ``None`` for an autopilot without one (PX4).
    """

    def __init__(
        self, path: str | os.PathLike[str] | None = None, *, home: MissionItem | None = None
    ) -> None:
        self._path = Path(path) if path is not None else None
        self._home = home
        self._lock = threading.Lock()
        self._missions: dict[MissionType, list[MissionItem]] = {t: [] for t in STORED_TYPES}
        self._current = 0
        if self._path is not None and self._path.exists():
            self._load(self._path)
        if home is not None and not self._missions[MissionType.MISSION]:
            self._missions[MissionType.MISSION] = [home]

    def items(self, mission_type: MissionType) -> list[MissionItem]:
        with self._lock:
            return list(self._missions[MissionType(mission_type)])

    def item(self, mission_type: MissionType, seq: int) -> MissionItem | None:
        """Item ``seq`` of ``mission_type``, or ``None`` past the end (no copy of the list)."""
        with self._lock:
            stored = self._missions[MissionType(mission_type)]
            return stored[seq] if 0 <= seq < len(stored) else None

    def count(self, mission_type: MissionType) -> int:
        with self._lock:
            return len(self._missions[MissionType(mission_type)])

    @property
    def current(self) -> int:
        """The seq of the current flight-plan item."""
        with self._lock:
            return self._current

    def replace(self, mission_type: MissionType, items: list[MissionItem]) -> None:
        """Store a completed upload; the current item becomes the first flagged current (or 0)."""
        mission_type = MissionType(mission_type)
        with self._lock:
            if mission_type == MissionType.MISSION:
                if not items and self._home is not None:
                    items = [self._home]
                self._current = next((i.seq for i in items if i.current), 0)
            self._missions[mission_type] = list(items)
            self._save()

    def clear(self, mission_type: MissionType) -> None:
        """Clear one type, or all three for ``MissionType.ALL``."""
        types = STORED_TYPES if mission_type == MissionType.ALL else (MissionType(mission_type),)
        for t in types:
            self.replace(t, [])

    def set_current(self, seq: int) -> bool:
        with self._lock:
            if not 0 <= seq < len(self._missions[MissionType.MISSION]):
                return False
            self._current = seq
            self._save()
            return True

    def _save(self) -> None:
        if self._path is None:
            return
        document = {
            "format": _FORMAT,
            "version": _VERSION,
            "current": self._current,
            "missions": {
                t.name.lower(): [_item_to_json(i) for i in self._missions[t]] for t in STORED_TYPES
            },
        }
        self._path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{self._path.name}.", dir=self._path.parent)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as out:
                json.dump(document, out, indent=1, allow_nan=False)
                out.flush()
                os.fsync(out.fileno())
            os.replace(tmp, self._path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise

    def _load(self, path: Path) -> None:
        try:
            document = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise ValueError(f"mock autopilot store {path}: cannot read JSON: {exc}") from exc
        if not isinstance(document, dict) or document.get("format") != _FORMAT:
            raise ValueError(f"mock autopilot store {path}: not a {_FORMAT} file")
        if document.get("version") != _VERSION:
            raise ValueError(
                f"mock autopilot store {path}: version must be {_VERSION}, "
                f"got {document.get('version')!r}"
            )
        missions = document.get("missions", {})
        for t in STORED_TYPES:
            raw = missions.get(t.name.lower(), [])
            self._missions[t] = [
                _item_from_json(entry, f"{path}: missions.{t.name.lower()}[{i}]", t)
                for i, entry in enumerate(raw)
            ]
        current = document.get("current", 0)
        self._current = current if isinstance(current, int) else 0


def _item_to_json(item: MissionItem) -> dict:
    return {
        k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in asdict(item).items()
    }


def _item_from_json(entry: object, where: str, mission_type: MissionType) -> MissionItem:
    if not isinstance(entry, dict) or set(entry) != set(FIELDS):
        raise ValueError(
            f"mock autopilot store {where}: expected an object with the fields "
            f"{', '.join(FIELDS)}"
        )
    values = {k: (math.nan if v is None else v) for k, v in entry.items()}
    try:
        item = MissionItem(**values)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"mock autopilot store {where}: {exc}") from exc
    return replace(item, mission_type=mission_type)
