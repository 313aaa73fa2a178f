"""MissionItem to and from the wire (MISSION_ITEM_INT, and the legacy MISSION_ITEM on receipt)."""

from __future__ import annotations

from typing import Any

from .items import Frame, MissionItem

Message = Any  # a pymavlink MAVLink_message

#: Frames whose x/y are latitude/longitude: degrees x 1e7 in ``MISSION_ITEM_INT``, degrees in a
#: legacy float ``MISSION_ITEM``. The mission checks and the file formats use the same set.
GLOBAL_FRAMES = frozenset(
    {
        Frame.GLOBAL,
        Frame.GLOBAL_RELATIVE_ALT,
        Frame.GLOBAL_INT,
        Frame.GLOBAL_RELATIVE_ALT_INT,
        Frame.GLOBAL_TERRAIN_ALT,
        Frame.GLOBAL_TERRAIN_ALT_INT,
    }
)


def item_message(mav: Any, item: MissionItem, target_system: int, target_component: int) -> Message:
    """The ``MISSION_ITEM_INT`` that carries ``item``."""
    return mav.mission_item_int_encode(
        target_system,
        target_component,
        item.seq,
        item.frame,
        item.command,
        item.current,
        item.autocontinue,
        item.param1,
        item.param2,
        item.param3,
        item.param4,
        item.x,
        item.y,
        item.z,
        item.mission_type,
    )


def item_from_message(msg: Message) -> MissionItem:
    """The item in a ``MISSION_ITEM_INT`` or a (deprecated) float ``MISSION_ITEM``."""
    x, y = msg.x, msg.y
    if msg.get_type() == "MISSION_ITEM":
        scale = 1e7 if msg.frame in GLOBAL_FRAMES else 1.0
        x, y = round(x * scale), round(y * scale)
    return MissionItem(
        seq=msg.seq,
        frame=msg.frame,
        command=msg.command,
        current=msg.current,
        autocontinue=msg.autocontinue,
        param1=msg.param1,
        param2=msg.param2,
        param3=msg.param3,
        param4=msg.param4,
        x=x,
        y=y,
        z=msg.z,
        mission_type=msg.mission_type,
    )
