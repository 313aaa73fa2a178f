"""The vehicle side of the mission protocol, as the mock autopilot plays it.

Upload (the GCS sends): ``MISSION_COUNT`` -> we request each item with ``MISSION_REQUEST_INT``,
re-requesting on our own timer (adaptive, see :mod:`mavlink.protocol.timing`) -> ``MISSION_ACK``.
The new mission replaces the stored one only when its last item has arrived: an upload that is
rejected, cancelled by the GCS or abandoned for silence leaves the previous mission as it was
(unlike ArduPilot, whose uploads are not atomic). Specifically:

* an item out of order is dropped: a duplicate of one already taken is ignored (its successor's
  request is still outstanding, and answering it again would double every later message), a
  gap is answered with a new request for the expected item;
* a repeat of the last item after the upload completed is answered with ``MISSION_ACK``
  ACCEPTED again (the GCS lost the first one), as PX4 does; any other item arriving while no
  upload is open is answered with OPERATION_CANCELLED;
* a ``MISSION_COUNT`` from the same GCS restarts its upload; one from another GCS, or for another
  mission type, while an upload is open is DENIED;
* more items than the type's capacity are refused with NO_SPACE, an unknown frame with
  UNSUPPORTED_FRAME, a command the vehicle's firmware does not take (for that mission type,
  see :func:`mission_commands`) with UNSUPPORTED, each with a ``STATUSTEXT`` saying why;
* a fence or rally item, and a whole fence or set of rally points, is checked as the
  flavour's firmware checks it, and stored as that firmware keeps it
  (:mod:`mavlink.mock.firmware`: ArduPilot's vertex counts and radii, PX4's home inside the
  fence, ...); a refusal leaves the stored fence or rally points as they were;
* re-requests go on, at the adaptive pace (at most ``item_timeout`` apart, PX4's 250 ms), for
  as long as the GCS is heard: the upload is abandoned only once no message of it (an item,
  in order or not) has come from the GCS for ``Timing.patience`` seconds (PX4's 5 s), and the
  GCS is told with OPERATION_CANCELLED, as ArduPilot does.

Download is stateless: ``MISSION_REQUEST_LIST`` is answered with ``MISSION_COUNT``, every
``MISSION_REQUEST_INT`` (or legacy ``MISSION_REQUEST``) with the stored ``MISSION_ITEM_INT``,
whose ``current`` flag marks the vehicle's current item; a request past the end gets
INVALID_SEQUENCE. ``MISSION_CLEAR_ALL`` clears one type or all (255). The current item is set by
``MISSION_SET_CURRENT`` (answered by ``MISSION_CURRENT``, or a ``STATUSTEXT`` when out of range).
"""

from __future__ import annotations

import functools
from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from types import ModuleType
from typing import Any

from mavlink.errors import MissionResult
from mavlink.mission.items import MAX_ITEMS, STORED_TYPES, Frame, MissionItem, MissionType
from mavlink.mission.wire import item_from_message, item_message
from mavlink.mock.firmware import ArduPilotFirmware, Firmware
from mavlink.mock.store import MissionStore
from mavlink.protocol.clock import Clock
from mavlink.protocol.link import mavlink
from mavlink.protocol.timing import Retransmission, RttEstimator, Timing

Message = Any  # a pymavlink MAVLink_message
Partner = tuple[int, int]  # (system id, component id) of the GCS on the other end

#: Mission items outside the NAV_/DO_/CONDITION_ families: the camera and video commands, which
#: ArduPilot's AP_Mission and PX4's mission manager both store in a flight plan, and the tag a
#: DO_JUMP_TAG jumps to.
_MISSION_ITEMS_BY_NAME = frozenset(
    {
        "IMAGE_START_CAPTURE",
        "IMAGE_STOP_CAPTURE",
        "VIDEO_START_CAPTURE",
        "VIDEO_STOP_CAPTURE",
        "SET_CAMERA_MODE",
        "SET_CAMERA_ZOOM",
        "SET_CAMERA_FOCUS",
        "SET_CAMERA_SOURCE",
        "OBLIQUE_SURVEY",
        "JUMP_TAG",
    }
)
#: DO_ commands that act at once and only through the command protocol: they steer or set up
#: the vehicle now (guided repositioning, pausing, following, a mode, a motor test, compass
#: calibration, ...), so neither firmware takes them as mission items.
_IMMEDIATE_ONLY = frozenset(
    {
        "DO_FOLLOW",
        "DO_FOLLOW_REPOSITION",
        "DO_ORBIT",
        "DO_FIGURE_EIGHT",
        "DO_REPOSITION",
        "DO_PAUSE_CONTINUE",
        "DO_MOTOR_TEST",
        "DO_GUIDED_MASTER",
        "DO_SET_MISSION_CURRENT",
        "DO_SET_STANDARD_MODE",
        "DO_SET_SAFETY_SWITCH_STATE",
        "DO_ADSB_OUT_IDENT",
        "DO_START_MAG_CAL",
        "DO_ACCEPT_MAG_CAL",
        "DO_CANCEL_MAG_CAL",
        "DO_SEND_BANNER",
    }
)


@functools.cache
def mission_commands(dialect: ModuleType) -> Mapping[MissionType, frozenset[int]]:
    """The MAV_CMD values a firmware speaking ``dialect`` stores, by mission type.

    Taken from the dialect's ``enums["MAV_CMD"]`` (pymavlink's generated module, e.g.
    ``pymavlink.dialects.v20.ardupilotmega`` for ArduPilot, ``common`` for PX4), so a command
    the dialect gains is accepted without a change here. "Usable in missions" is decided by
    name, as MAVLink itself sorts its commands: the NAV_ (where to go), DO_ (what to do on the
    way) and CONDITION_ (when to go on) families, plus the camera and video items named in
    :data:`_MISSION_ITEMS_BY_NAME`, minus the families' range markers (``*_LAST``), the DO_
    commands that are only immediate (:data:`_IMMEDIATE_ONLY`), and the fence and rally items
    (``NAV_FENCE_*``, ``NAV_RALLY_*``), which are the mission types of their own.
    """
    names = {
        value: entry.name.removeprefix("MAV_CMD_")
        for value, entry in dialect.enums["MAV_CMD"].items()
        if not entry.name.endswith(("_LAST", "ENUM_END"))
    }
    fence = frozenset(v for v, name in names.items() if name.startswith("NAV_FENCE_"))
    rally = frozenset(v for v, name in names.items() if name.startswith("NAV_RALLY_"))
    mission = frozenset(
        v
        for v, name in names.items()
        if (name.startswith(("NAV_", "DO_", "CONDITION_")) or name in _MISSION_ITEMS_BY_NAME)
        and name not in _IMMEDIATE_ONLY
        and v not in fence | rally
    )
    return {MissionType.MISSION: mission, MissionType.FENCE: fence, MissionType.RALLY: rally}


@dataclass(frozen=True, slots=True)
class VehicleRules:
    """What the mock vehicle can store: flight-plan items (``capacity``), frames, commands per
    type (ArduPilot's by default: :func:`mission_commands` of the ardupilotmega dialect), and
    its ``firmware``'s rules for fences and rally points, with their own item limits
    (ArduPilot's by default)."""

    capacity: int = 724
    frames: frozenset[int] = frozenset(int(f) for f in Frame)
    commands: Mapping[MissionType, frozenset[int]] = field(
        default_factory=lambda: mission_commands(mavlink)
    )
    firmware: Firmware | None = None

    def __post_init__(self) -> None:
        if self.firmware is None:
            object.__setattr__(self, "firmware", ArduPilotFirmware(self.capacity))
        for mission_type, limit in self.firmware.capacity.items():
            if not isinstance(limit, int) or not 1 <= limit <= MAX_ITEMS:
                name = "capacity" if mission_type == MissionType.MISSION else mission_type.name
                raise ValueError(
                    f"{name.lower()} capacity must be an integer in 1..{MAX_ITEMS}, got {limit!r}"
                )


@dataclass(slots=True)
class _Upload:
    partner: Partner
    mission_type: MissionType
    count: int
    request: Retransmission
    items: list[MissionItem] = field(default_factory=list)


class MissionServer:
    """Answers mission-protocol messages for one vehicle (one upload at a time).

    ``send`` puts a message on the link; ``handle`` takes each message received; ``poll`` runs
    the re-request timer, due again at ``next_deadline()``.
    ``tamper`` (tests) rewrites a completed upload before it is stored, as a vehicle that
    rounds or drops fields would. ``events`` records each transfer's start and end.
    """

    def __init__(
        self,
        mav: Any,
        send: Callable[[Message], None],
        store: MissionStore,
        clock: Clock,
        *,
        timing: Timing,
        rules: VehicleRules,
        tamper: Callable[[MissionType, list[MissionItem]], list[MissionItem]] | None = None,
    ) -> None:
        self._mav = mav
        self._send = send
        self._store = store
        self._clock = clock
        self._timing = timing
        self._rules = rules
        self._tamper = tamper
        self._rtt = RttEstimator()
        self._upload: _Upload | None = None
        self._completed: dict[tuple[Partner, MissionType], MissionItem] = {}
        self.events: deque[tuple] = deque(maxlen=10_000)
        self._handlers: dict[str, Callable[[Message, Partner], None]] = {
            "MISSION_COUNT": self._on_count,
            "MISSION_ITEM_INT": self._on_item,
            "MISSION_ITEM": self._on_item,
            "MISSION_REQUEST_LIST": self._on_request_list,
            "MISSION_REQUEST_INT": self._on_request,
            "MISSION_REQUEST": self._on_request,
            "MISSION_ACK": self._on_ack,
            "MISSION_CLEAR_ALL": self._on_clear,
            "MISSION_SET_CURRENT": self._on_set_current,
        }

    # -- entry points -----------------------------------------------------------------------

    def handle(self, msg: Message) -> bool:
        """Take one received message; returns whether it belonged to the mission protocol."""
        handler = self._handlers.get(msg.get_type())
        if handler is None:
            return False
        if msg.target_system in (0, self._mav.srcSystem) and msg.target_component in (
            0,
            self._mav.srcComponent,
        ):
            handler(msg, (msg.get_srcSystem(), msg.get_srcComponent()))
        return True

    def poll(self) -> None:
        """Re-request the awaited item when its timer has expired, or give the upload up when
        the GCS has been silent for the patience."""
        up = self._upload
        if up is not None and up.request.expired():
            if up.request.exhausted():
                self._upload = None
                self._event("upload-abandoned", up, len(up.items))
                self._statustext(
                    mavlink.MAV_SEVERITY_WARNING,
                    f"Mission upload timed out at item {len(up.items)}",
                )
                self._ack(up.partner, up.mission_type, MissionResult.OPERATION_CANCELLED)
            else:
                self._request(up, resend=True)

    def next_deadline(self) -> float | None:
        """When :meth:`poll` next has work (``None``: no upload open)."""
        return self._upload.request.deadline if self._upload is not None else None

    def set_current(self, seq: int) -> bool:
        """Make ``seq`` the current flight-plan item and announce it; False when out of range."""
        if not self._store.set_current(seq):
            count = self._store.count(MissionType.MISSION)
            self._statustext(
                mavlink.MAV_SEVERITY_ERROR,
                f"Mission: no item {seq} to make current ({count} items)",
            )
            return False
        self.send_mission_current()
        return True

    def send_mission_current(self) -> None:
        total = self._store.count(MissionType.MISSION)
        state = mavlink.MISSION_STATE_NOT_STARTED if total else mavlink.MISSION_STATE_NO_MISSION
        self._send(self._mav.mission_current_encode(self._store.current, total, state))

    # -- upload -----------------------------------------------------------------------------

    def _on_count(self, msg: Message, partner: Partner) -> None:
        mission_type = msg.mission_type
        if mission_type not in STORED_TYPES:
            self._ack(partner, mission_type, MissionResult.UNSUPPORTED)
            return
        mission_type = MissionType(mission_type)
        up = self._upload
        if up is not None and (up.partner, up.mission_type) != (partner, mission_type):
            self._statustext(mavlink.MAV_SEVERITY_WARNING, "Mission: busy with another upload")
            self._ack(partner, mission_type, MissionResult.DENIED)
            return
        self._upload = None
        self._completed.pop((partner, mission_type), None)
        capacity = self._rules.firmware.capacity[mission_type]
        if msg.count > capacity:
            self._statustext(
                mavlink.MAV_SEVERITY_ERROR,
                f"{mission_type.name.title()}: {msg.count} items, capacity {capacity}",
            )
            self._log("upload-rejected", partner, mission_type, msg.count)
            self._ack(partner, mission_type, MissionResult.NO_SPACE)
            return
        if msg.count == 0:  # the devguide: an empty upload is a clear
            self._store.clear(mission_type)
            self._log("upload-complete", partner, mission_type, 0)
            self._ack(partner, mission_type, MissionResult.ACCEPTED)
            return
        request = Retransmission(self._clock, self._timing, self._timing.item_timeout, self._rtt)
        self._upload = _Upload(partner, mission_type, msg.count, request)
        self._log("upload-start", partner, mission_type, msg.count)
        self._request(self._upload)

    def _request(self, up: _Upload, *, resend: bool = False) -> None:
        self._send(
            self._mav.mission_request_int_encode(
                up.partner[0], up.partner[1], len(up.items), up.mission_type
            )
        )
        if resend:
            up.request.resent()
        else:
            up.request.sent()

    def _on_item(self, msg: Message, partner: Partner) -> None:
        item = item_from_message(msg)
        up = self._upload
        if up is None or (up.partner, up.mission_type) != (partner, item.mission_type):
            self._stray_item(item, partner)
            return
        up.request.heard()  # any item of the upload, in order or not: the GCS is still there
        expected = len(up.items)
        if item.seq < expected:
            return
        if item.seq > expected:
            self._request(up, resend=True)
            return
        up.request.answered()
        problem = self._problem(item)
        if problem is not None:
            self._reject(up, expected, problem)
            return
        up.items.append(item)
        if len(up.items) < up.count:
            self._request(up)
            return
        firmware = self._rules.firmware
        if up.mission_type != MissionType.MISSION:
            problem = firmware.upload_problem(up.mission_type, up.items)
            if problem is not None:
                self._reject(up, up.count, problem)
                return
        self._upload = None
        items = [firmware.kept(i) for i in up.items]
        if self._tamper:
            items = self._tamper(up.mission_type, list(items))
        self._store.replace(up.mission_type, items)
        self._completed[(partner, up.mission_type)] = item
        self._event("upload-complete", up, up.count)
        self._ack(partner, up.mission_type, MissionResult.ACCEPTED)

    def _reject(self, up: _Upload, count: int, problem: tuple[MissionResult, str]) -> None:
        """End the upload with an error ACK, leaving what was stored."""
        result, text = problem
        self._upload = None
        self._event("upload-rejected", up, count)
        self._statustext(mavlink.MAV_SEVERITY_ERROR, text)
        self._ack(up.partner, up.mission_type, result)

    def _stray_item(self, item: MissionItem, partner: Partner) -> None:
        if self._upload is not None:  # another GCS's upload is open
            self._ack(partner, item.mission_type, MissionResult.DENIED)
        elif self._completed.get((partner, item.mission_type)) == item:
            self._ack(partner, item.mission_type, MissionResult.ACCEPTED)  # the ACK was lost
        else:
            self._ack(partner, item.mission_type, MissionResult.OPERATION_CANCELLED)

    def _problem(self, item: MissionItem) -> tuple[MissionResult, str] | None:
        if item.frame not in self._rules.frames:
            return (
                MissionResult.UNSUPPORTED_FRAME,
                f"Mission: item {item.seq}: frame {item.frame} unsupported",
            )
        if item.command not in self._rules.commands.get(MissionType(item.mission_type), ()):
            return (
                MissionResult.UNSUPPORTED,
                f"Mission: item {item.seq}: command {item.command} unsupported",
            )
        if item.mission_type != MissionType.MISSION:
            return self._rules.firmware.item_problem(item)
        return None

    def _on_ack(self, msg: Message, partner: Partner) -> None:
        up = self._upload
        if up is not None and (up.partner, up.mission_type) == (partner, msg.mission_type):
            self._upload = None  # the GCS cancelled (or gave up on) its upload
            self._event("upload-cancelled", up, len(up.items))

    # -- download, clear, current -------------------------------------------------------------

    def _on_request_list(self, msg: Message, partner: Partner) -> None:
        if msg.mission_type not in STORED_TYPES:
            self._ack(partner, msg.mission_type, MissionResult.UNSUPPORTED)
            return
        count = self._store.count(msg.mission_type)
        self._send(self._mav.mission_count_encode(partner[0], partner[1], count, msg.mission_type))

    def _on_request(self, msg: Message, partner: Partner) -> None:
        if msg.mission_type not in STORED_TYPES:
            self._ack(partner, msg.mission_type, MissionResult.UNSUPPORTED)
            return
        item = self._store.item(msg.mission_type, msg.seq)
        if item is None:
            self._ack(partner, msg.mission_type, MissionResult.INVALID_SEQUENCE)
            return
        if item.mission_type == MissionType.MISSION:
            item = replace(item, current=int(item.seq == self._store.current))
        self._send(item_message(self._mav, item, partner[0], partner[1]))

    def _on_clear(self, msg: Message, partner: Partner) -> None:
        mission_type = msg.mission_type
        if mission_type not in STORED_TYPES and mission_type != MissionType.ALL:
            self._ack(partner, mission_type, MissionResult.UNSUPPORTED)
            return
        up = self._upload
        if up is not None and mission_type in (MissionType.ALL, up.mission_type):
            self._upload = None
            self._event("upload-cancelled", up, len(up.items))
        self._store.clear(MissionType(mission_type))
        self._log("clear", partner, MissionType(mission_type), 0)
        self._ack(partner, mission_type, MissionResult.ACCEPTED)

    def _on_set_current(self, msg: Message, partner: Partner) -> None:
        self.set_current(msg.seq)

    # -- helpers ----------------------------------------------------------------------------

    def _ack(self, partner: Partner, mission_type: int, result: MissionResult) -> None:
        self._send(self._mav.mission_ack_encode(partner[0], partner[1], result, mission_type))

    def _statustext(self, severity: int, text: str) -> None:
        self._send(self._mav.statustext_encode(severity, text[:50].encode("ascii", "replace")))

    def _event(self, what: str, up: _Upload, count: int) -> None:
        self._log(what, up.partner, up.mission_type, count)

    def _log(self, what: str, partner: Partner, mission_type: MissionType, count: int) -> None:
        self.events.append((what, partner, mission_type, count))
