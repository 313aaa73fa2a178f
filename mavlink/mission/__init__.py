"""Mission data, one job a module:

- :mod:`~mavlink.mission.items`: the item, one ``MISSION_ITEM_INT``, and its fields;
- :mod:`~mavlink.mission.float32`: the wire's float32, rounded and written short;
- :mod:`~mavlink.mission.wire`: an item on the wire, and what its ``x`` and ``y`` carry;
- :mod:`~mavlink.mission.checks`: what an item and a mission's inputs may hold;
- :mod:`~mavlink.mission.geo`: WGS84 geo-referencing of local metres;
- :mod:`~mavlink.mission.model`: the mission, validated;
- :mod:`~mavlink.mission.builder`: the mission that flies a list of waypoints;
- :mod:`~mavlink.mission.fence`: the geofence and the rally points, missions of their own types;
- :mod:`~mavlink.mission.diff`: two item lists compared;
- :mod:`~mavlink.mission.documents`: missions as plain JSON-ready data;
- :mod:`mavlink.mission.files`: the mission files other tools open.

The mission's own API is importable from here.
"""

from mavlink.mission.builder import END_ACTIONS, build_mission
from mavlink.mission.checks import MissionError
from mavlink.mission.diff import diff_items
from mavlink.mission.documents import (
    item_from_dict,
    item_to_dict,
    mission_from_dict,
    mission_to_dict,
)
from mavlink.mission.fence import (
    FenceCircle,
    FencePolygon,
    FenceZones,
    build_fence,
    build_rally,
    fence_zones,
    rally_points,
)
from mavlink.mission.items import MAX_ITEMS
from mavlink.mission.model import FLAVOURS, Mission

__all__ = [
    "END_ACTIONS",
    "FLAVOURS",
    "MAX_ITEMS",
    "FenceCircle",
    "FencePolygon",
    "FenceZones",
    "Mission",
    "MissionError",
    "build_fence",
    "build_mission",
    "build_rally",
    "diff_items",
    "fence_zones",
    "item_from_dict",
    "item_to_dict",
    "mission_from_dict",
    "mission_to_dict",
    "rally_points",
]
