"""Mission data: the item (:mod:`~mavlink.mission.items`), the mission and its builder, WGS84
geo-referencing (:mod:`~mavlink.mission.geo`), an item on the wire (:mod:`~mavlink.mission.wire`)
and the mission files (:mod:`mavlink.mission.files`).

The mission's own API is importable from here.
"""

from mavlink.mission.model import (
    END_ACTIONS,
    FLAVOURS,
    MAX_ITEMS,
    Mission,
    MissionError,
    build_mission,
    diff_items,
    item_from_dict,
    item_to_dict,
    mission_from_dict,
    mission_to_dict,
)

__all__ = [
    "END_ACTIONS",
    "FLAVOURS",
    "MAX_ITEMS",
    "Mission",
    "MissionError",
    "build_mission",
    "diff_items",
    "item_from_dict",
    "item_to_dict",
    "mission_from_dict",
    "mission_to_dict",
]
