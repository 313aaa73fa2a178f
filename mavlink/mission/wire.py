"""MissionItem to and from the wire (MISSION_ITEM_INT, and the legacy MISSION_ITEM on receipt),
and what MISSION_ITEM_INT's integer ``x`` and ``y`` carry.

What x and y carry
==================

A command's params 5 and 6 travel in ``x`` and ``y``, which are int32. They are a latitude and
longitude only where the frame is global *and* the command's params 5/6 are a position; for
everything else they are sent as the plain value (MISSION_ITEM_INT's definition: "local: x
position in meters * 1e4, global: latitude in degrees * 10^7"):

=============================  ===========================  =====================================
frame                          command (params 5/6)         x and y
=============================  ===========================  =====================================
global (0, 3, 5, 6, 10, 11)    a position                   degrees x 1e7, to the nearest
local (1, 4, 7, 8, 9, 12-21)   a position                   metres x 1e4, to the nearest
MISSION (2), or any other      any                          the value, as an integer toward zero
any                            no position, or unknown      the value, as an integer toward zero
=============================  ===========================  =====================================

By command family (from pymavlink's ``ardupilotmega`` dialect, see :data:`POSITION_COMMANDS`):

* a position: NAV_WAYPOINT, NAV_LOITER_*, NAV_LAND, NAV_TAKEOFF, NAV_VTOL_TAKEOFF/LAND,
  NAV_SPLINE_WAYPOINT, NAV_PAYLOAD_PLACE, NAV_ROI, DO_SET_ROI, DO_SET_ROI_LOCATION, DO_SET_HOME,
  DO_LAND_START, DO_REPOSITION, the fence and rally points (5000-5004, 5100), WAYPOINT_USER_n and
  SPATIAL_USER_n;
* a plain value: NAV_RETURN_TO_LAUNCH, NAV_DELAY, NAV_SCRIPT_TIME (ArduPilot reads its arguments
  as ``int16_t(packet.x)``), DO_CHANGE_SPEED, DO_JUMP, DO_SET_SERVO/RELAY, DO_DIGICAM_CONTROL (p5
  is the shooting command), DO_MOUNT_CONTROL (its own x/y are already "degrees * 1E7"), the
  camera and video commands (SET_CAMERA_MODE, IMAGE_START_CAPTURE, ...), CONDITION_*, and any
  command the dialect does not know.

The list is the dialect's ``hasLocation`` flag of each ``MAV_CMD``, which is what MAVProxy's
``wp`` module and pymavlink's ``mavwp`` consult. Its param labels ("Latitude", "Longitude") say
the same for the ordinary commands but not for all: NAV_ROI and DO_SET_ROI label theirs "x"
and "y", and DO_MOUNT_CONTROL's "latitude in degrees * 1E7" is already scaled.

The other tools agree where it matters: MAVProxy scales by the same flag (but also in frame
MISSION and in local frames, where it multiplies by 1e7); QGroundControl and MAVSDK's ``.plan``
import leave frame MISSION unscaled and scale every other frame by 1e7, whatever the command.
Plain values are cut toward zero as MAVProxy (``int()``), QGroundControl and MAVSDK's ``.plan``
import cut them.
"""

from __future__ import annotations

import math
from typing import Any

from pymavlink.dialects.v20 import ardupilotmega as _dialect

from mavlink.mission.items import FIELDS, Frame, MissionItem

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

#: Every other MAV_FRAME the dialect defines but MISSION: x/y are metres (local, body, offsets).
LOCAL_FRAMES = frozenset(
    int(value)
    for value in _dialect.enums["MAV_FRAME"]
    if value not in GLOBAL_FRAMES and value != Frame.MISSION and value < _dialect.MAV_FRAME_ENUM_END
)

#: The MAV_CMDs whose params 5/6 are a position, by the dialect's ``hasLocation``.
POSITION_COMMANDS = frozenset(
    int(command)
    for command, entry in _dialect.enums["MAV_CMD"].items()
    if getattr(entry, "has_location", False)
)

#: The MissionItem fields that carry a command's params 1 to 7, in order (a WPL line's P1-P7, a
#: ``.plan`` item's ``params``).
PARAM_FIELDS = ("param1", "param2", "param3", "param4", "x", "y", "z")

DEG_E7 = 10**7  # wire units per degree of latitude or longitude
METRE_E4 = 10**4  # wire units per metre in a local frame


def xy_scale(frame: int, command: int) -> int:
    """Wire units per unit of params 5/6 (see the module docstring): :data:`DEG_E7`,
    :data:`METRE_E4`, or 1 for a plain value.

    >>> xy_scale(3, 16), xy_scale(1, 16), xy_scale(3, 42702), xy_scale(2, 16)
    (10000000, 10000, 1, 1)
    """
    if command in POSITION_COMMANDS:
        if frame in GLOBAL_FRAMES:
            return DEG_E7
        if frame in LOCAL_FRAMES:
            return METRE_E4
    return 1


def has_global_position(frame: int, command: int) -> bool:
    """True where x/y are a latitude/longitude and z an altitude (a global frame and a command
    with a position): the only items whose position the mission checks."""
    return xy_scale(frame, command) == DEG_E7


def xy_to_wire(value: float, scale: int) -> int:
    """Param 5 or 6 (finite) as the wire's integer: scaled values to the nearest unit, plain
    values toward zero, as the other tools send them."""
    return round(value * scale) if scale != 1 else math.trunc(value)


def wire_xy(value: float, frame: int, command: int, name: str) -> tuple[int, str | None]:
    """A finite param 5 or 6 (read from a file) as MISSION_ITEM_INT's ``name`` (``x`` or ``y``)
    by the rule of :func:`xy_scale`; and, if the wire cannot carry it as it is (a fraction where
    the wire has a plain integer), the reason for a warning, saying why."""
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


def item_message(mav: Any, item: MissionItem, target_system: int, target_component: int) -> Message:
    """The ``MISSION_ITEM_INT`` that carries ``item`` (its fields are the message's, in order)."""
    return mav.mission_item_int_encode(
        target_system, target_component, *(getattr(item, name) for name in FIELDS)
    )


def item_from_message(msg: Message) -> MissionItem:
    """The item in a ``MISSION_ITEM_INT`` or a (deprecated) float ``MISSION_ITEM``, whose x/y
    carry params 5/6 unscaled (degrees, metres or the plain value)."""
    fields = {name: getattr(msg, name) for name in FIELDS}
    if msg.get_type() == "MISSION_ITEM":
        scale = xy_scale(msg.frame, msg.command)
        # A NaN or infinite plain value has no integer: 0, as MAVSDK reads an unset one.
        for name in ("x", "y"):
            value = fields[name]
            fields[name] = xy_to_wire(value, scale) if math.isfinite(value) else 0
    return MissionItem(**fields)
