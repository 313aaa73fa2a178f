"""Comparing two item lists item by item: what was sent against what a vehicle or a file holds.

:func:`compare_items` is the one comparison; :func:`diff_items` words it for people, and the
ground station reports its read-back from it (:mod:`mavlink.gcs.transfer.upload`).
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass

from mavlink.mission.checks import MissionError
from mavlink.mission.float32 import compact_float32
from mavlink.mission.items import FIELDS, MissionItem

__all__ = ["ItemDifference", "compare_items", "diff_items"]

#: What ``ignore_home`` leaves out of item 0: its position.
_POSITION = ("x", "y", "z")


@dataclass(frozen=True, slots=True)
class ItemDifference:
    """Item ``seq`` differs between the lists: ``sent`` and ``received`` are the two items
    (``None`` where that list has no item at ``seq``); ``fields`` the fields compared that
    differ (empty where a side is missing)."""

    seq: int
    sent: MissionItem | None
    received: MissionItem | None
    fields: tuple[str, ...]


def compare_items(
    sent: Sequence[MissionItem],
    received: Sequence[MissionItem],
    *,
    ignore: Collection[str] = (),
    ignore_home: bool = False,
) -> list[ItemDifference]:
    """The items that differ, in ``seq`` order; empty when the lists are equal.

    NaN equals NaN (an unset parameter stays unset). ``ignore`` names item fields not to compare
    (e.g. ``{"current"}``, which a vehicle sets to its own current item); ``ignore_home=True``
    skips the position of seq 0: ArduPilot replaces the home item with the vehicle's actual home
    when it gets a fix.
    """
    unknown = set(ignore) - set(FIELDS)
    if unknown:
        raise MissionError("ignore", f"not MissionItem fields: {sorted(unknown)}")
    compared = [name for name in FIELDS if name not in ignore]
    home_compared = [name for name in compared if not (ignore_home and name in _POSITION)]
    differences = []
    for seq in range(max(len(sent), len(received))):
        ours = sent[seq] if seq < len(sent) else None
        theirs = received[seq] if seq < len(received) else None
        if ours is None or theirs is None:
            differences.append(ItemDifference(seq, ours, theirs, ()))
            continue
        names = home_compared if seq == 0 else compared
        differing = tuple(
            name for name in names if not _same(getattr(ours, name), getattr(theirs, name))
        )
        if differing:
            differences.append(ItemDifference(seq, ours, theirs, differing))
    return differences


def diff_items(
    sent: Sequence[MissionItem],
    received: Sequence[MissionItem],
    *,
    ignore_home: bool = False,
    ignore: Collection[str] = (),
) -> list[str]:
    """:func:`compare_items` in words, field by field; empty when equal. Items one list lacks
    are counted, not listed.

    >>> a = MissionItem(seq=0, frame=3, command=16, param2=2.0)
    >>> diff_items([a], [MissionItem(seq=0, frame=3, command=16, param2=3.0)])
    ['seq 0: param2 sent 2.0, received 3.0']
    """
    differences = compare_items(sent, received, ignore=ignore, ignore_home=ignore_home)
    lines = []
    if len(sent) != len(received):
        lines.append(f"item count: sent {len(sent)}, received {len(received)}")
    for difference in differences:
        ours, theirs = difference.sent, difference.received
        lines.extend(
            f"seq {difference.seq}: {name} sent {_show(getattr(ours, name))}, "
            f"received {_show(getattr(theirs, name))}"
            for name in difference.fields
        )
    return lines


def _same(a: object, b: object) -> bool:
    return a == b or (_is_nan(a) and _is_nan(b))


def _is_nan(value: object) -> bool:
    return isinstance(value, float) and math.isnan(value)


def _show(value: object) -> str:
    if isinstance(value, float):
        shown = compact_float32(value)
        return "nan" if shown is None else repr(shown)
    return repr(value)
