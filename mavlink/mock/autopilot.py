"""curveplan's mock autopilot: a MAVLink vehicle that stores missions and flies nothing.

It stands in for a flight controller wherever one is not at hand: in the service (as a target a
user can upload to), in the tests (deterministic, over the in-memory link with a fake clock),
and on the command line (``serve_forever``, a real UDP/TCP endpoint with optional seeded loss).

What it does, as system 1 / component 1:

* ``HEARTBEAT`` at 1 Hz (quadrotor; MAV_AUTOPILOT_ARDUPILOTMEGA or MAV_AUTOPILOT_PX4 after its
  ``flavour``) with ``MISSION_CURRENT``. Listening on ``udpin:`` it has nobody to send to until
  a ground station has spoken (a udpin end learns its peers from their datagrams), so the first
  heartbeat goes out the moment one is heard. MAVSDK (``udpout://``), MAVProxy and curveplan's
  client all speak first; a ground station that only listens needs the mock on ``udpout:``.
* ``MAV_CMD_REQUEST_MESSAGE`` (512) for AUTOPILOT_VERSION (148) or MISSION_CURRENT (42), and the
  older ``MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES`` (520): ``COMMAND_ACK`` then the message.
  AUTOPILOT_VERSION advertises MISSION_INT, MISSION_FENCE, MISSION_RALLY and MAVLINK2.
* ``MAV_CMD_DO_SET_MISSION_CURRENT`` (224): ACCEPTED (and ``MISSION_CURRENT``), or FAILED when
  the item does not exist; with ``set_current_command=False`` it answers UNSUPPORTED, as older
  firmware does, leaving ``MISSION_SET_CURRENT``. Every other command: UNSUPPORTED.
* The whole mission protocol for missions, fences and rally points, each kept apart
  (:mod:`mavlink.mock.mission_server`): atomic uploads, capacity, frame and command checks (every
  mission command of the flavour's dialect, see
  :func:`~mavlink.mock.mission_server.mission_commands`), the checks the flavour's firmware makes
  of a fence and rally points (:mod:`mavlink.mock.firmware`), as patient with a lossy link as
  PX4 (an upload is given up after 5 s of silence, not after a count of re-requests).

Flavour ``ardupilot`` keeps home at seq 0 of the flight plan, as ArduPilot does: with no mission
stored (at start, after a clear, after an empty upload) a download returns one item, home (a
NAV_WAYPOINT in MAV_FRAME_GLOBAL at ``home``). An upload stores every item as sent, seq 0
included; ArduPilot too keeps an uploaded seq 0 until it next sets home (on arming, which the
mock never does), so a mission reads back exactly as it was written. Flavour ``px4`` has no home
item: an empty mission downloads as zero items.

Faults (tests, demos of bad radios): ``receive_faults``/``send_faults`` act on the frames the
mock receives and sends, seeded (a frame lost on send still uses up its MAVLink sequence
number, as on a radio). ``signing_key`` makes it sign its frames and drop every frame not
signed with the same key.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from typing import Any, Literal

from pymavlink.dialects.v20 import common

from mavlink.errors import LinkError
from mavlink.mission.geo import Origin
from mavlink.mission.items import MissionItem, MissionType
from mavlink.mission.model import home_item
from mavlink.mock.firmware import firmware_for
from mavlink.mock.mission_server import MissionServer, VehicleRules, mission_commands
from mavlink.mock.store import MissionStore
from mavlink.protocol.clock import FakeClock, ScheduledCall
from mavlink.protocol.faults import FaultModel, Faults, FaultyPort
from mavlink.protocol.link import Link, configure_signing, mavlink, open_link, parse_url
from mavlink.protocol.timing import Timing

Message = Any  # a pymavlink MAVLink_message
Flavour = Literal["ardupilot", "px4"]

#: Where the mock's home is unless told otherwise (latitude, longitude in degrees, metres AMSL).
DEFAULT_HOME = (47.397742, 8.545594, 488.0)

_AUTOPILOTS = {"ardupilot": mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA, "px4": mavlink.MAV_AUTOPILOT_PX4}
#: flight_sw_version as (major, minor, patch): releases of each autopilot the mock resembles.
_SOFTWARE_VERSIONS = {"ardupilot": (4, 5, 7), "px4": (1, 15, 0)}
#: The dialect each firmware speaks, whose MAV_CMD set it takes in missions: ArduPilot's
#: ardupilotmega (common and ArduPilot's own commands, e.g. NAV_SCRIPT_TIME), PX4's common.
_DIALECTS = {"ardupilot": mavlink, "px4": common}
_CAPABILITIES = (
    mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
    | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY
    | mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2
)
#: The reactor thread looks at its stop flag at least this often (seconds).
_STOP_POLL = 0.05
#: Where a ground station should send to reach a listening mock, by the mock's link kind.
_GCS_KIND = {"udpin": "udpout", "udpout": "udpin", "tcpin": "tcp", "tcp": "tcpin"}


class MockAutopilot:
    """A mock vehicle on a socket (``listen`` is a URL) or on an in-memory link (a Link).

    Use as a context manager, or ``start()`` / ``stop()``. On a socket it runs its own thread;
    on a :class:`~mavlink.protocol.memory_link.MemoryLink` it runs inside the link's fake clock.

    ``capacity``: flight-plan items (NO_SPACE beyond); ``fence_capacity``/``rally_capacity``:
    fence items and rally points, by default the flavour's (ArduPilot 84 and 50, PX4 64 and 32,
    see :mod:`mavlink.mock.firmware`). ``home``: the vehicle's (PX4 refuses a fence that does
    not contain it). ``store_path``: a JSON file the missions are kept in and loaded from.
    ``timing``: its re-request timeouts and its patience with a silent ground station.
    ``system_id``/``component_id``: its address on a socket (a memory link brings its own).
    ``set_current_command``: answer MAV_CMD_DO_SET_MISSION_CURRENT (else UNSUPPORTED).
    ``tamper`` (tests): rewrite each completed upload before it is stored.
    """

    def __init__(
        self,
        listen: str | Link = "udpin:127.0.0.1:0",
        *,
        flavour: Flavour = "ardupilot",
        capacity: int = 724,
        fence_capacity: int | None = None,
        rally_capacity: int | None = None,
        store_path: str | os.PathLike[str] | None = None,
        signing_key: bytes | str | None = None,
        timing: Timing | None = None,
        receive_faults: Faults | None = None,
        send_faults: Faults | None = None,
        seed: int = 0,
        system_id: int = 1,
        component_id: int = 1,
        home: tuple[float, float, float] = DEFAULT_HOME,
        set_current_command: bool = True,
        heartbeat_interval: float = 1.0,
        tamper: Callable[[MissionType, list[MissionItem]], list[MissionItem]] | None = None,
    ) -> None:
        if flavour not in _AUTOPILOTS:
            raise ValueError(f"flavour must be one of {', '.join(_AUTOPILOTS)}, got {flavour!r}")
        if isinstance(listen, str):
            parse_url(listen)  # fail now, not in start(), on a malformed URL
        self._listen = listen
        self._link: Link | None = None if isinstance(listen, str) else listen
        self.flavour = flavour
        self._system, self._component = system_id, component_id
        self._timing = timing or Timing()
        firmware = firmware_for(
            flavour,
            mission_capacity=capacity,
            home=Origin(*home),
            fence_capacity=fence_capacity,
            rally_capacity=rally_capacity,
        )
        self._rules = VehicleRules(
            capacity=capacity, commands=mission_commands(_DIALECTS[flavour]), firmware=firmware
        )
        self._signing_key = signing_key
        self._faults = (receive_faults or Faults(), send_faults or Faults(), seed)
        self._set_current_command = set_current_command
        self._heartbeat_interval = heartbeat_interval
        self._tamper = tamper
        stored_home = home_item(Origin(*home), current=0) if flavour == "ardupilot" else None
        self.store = MissionStore(store_path, home=stored_home)
        self._server: MissionServer | None = None
        self._port: FaultyPort | None = None
        self._next_heartbeat = 0.0
        self._thread: threading.Thread | None = None
        self._stopping = threading.Event()
        self._failure: BaseException | None = None  # what ended the reactor thread early
        self._running = False
        self._simulated = False
        self._timer: ScheduledCall | None = None

    # -- life cycle -------------------------------------------------------------------------

    def start(self) -> MockAutopilot:
        if self._running:
            raise RuntimeError("this mock autopilot is already running")
        if isinstance(self._listen, str):
            self._link = open_link(
                self._listen, source_system=self._system, source_component=self._component
            )
        link = self._link
        self._running = True
        if self._signing_key is not None:
            configure_signing(link.mav, self._signing_key)
        receive_faults, send_faults, seed = self._faults
        self._port = FaultyPort(
            link,
            FaultModel(receive_faults, f"{seed}:mock-receive"),
            FaultModel(send_faults, f"{seed}:mock-send"),
            self._handle,
        )
        self._server = MissionServer(
            link.mav,
            self._port.send,
            self.store,
            link.clock,
            timing=self._timing,
            rules=self._rules,
            tamper=self._tamper,
        )
        self._next_heartbeat = link.clock.monotonic()
        self._simulated = isinstance(link.clock, FakeClock)
        if self._simulated:
            link.on_message = self._on_message  # type: ignore[attr-defined]
            self._schedule()
        else:
            self._stopping.clear()
            self._thread = threading.Thread(target=self._run, name="mock-autopilot", daemon=True)
            self._thread.start()
        return self

    def stop(self) -> None:
        self._stopping.set()
        if self._thread is not None:
            self._thread.join()
            self._thread = None
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None
        if self._running:
            self._link.close()
            self._running = False

    def wait(self, timeout: float | None = None) -> bool:
        """Block until the mock's thread ends (or ``timeout``); returns whether it still runs.

        Raises what ended the thread when it was not ``stop()`` (a socket error).
        """
        thread = self._thread
        if thread is not None:
            thread.join(timeout)
            if thread.is_alive():
                return True
        if self._failure is not None:
            raise self._failure
        return False

    def __enter__(self) -> MockAutopilot:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # -- what a caller may look at ------------------------------------------------------------

    @property
    def url(self) -> str:
        """The link the mock is on, with the port the OS chose for port 0."""
        if self._link is None:
            raise RuntimeError("start() the mock autopilot first")
        return self._link.url

    @property
    def gcs_url(self) -> str:
        """The URL a ground station connects to, e.g. ``udpout:127.0.0.1:40123``."""
        url = ground_station_url(self.url)
        if url is None:
            raise RuntimeError(f"no ground-station URL for a mock on {self.url}")
        return url

    def mission(self, mission_type: MissionType = MissionType.MISSION) -> list[MissionItem]:
        """The items stored for ``mission_type``, as uploaded (tests may peek; the service
        reads them over MAVLink like any ground station)."""
        return self.store.items(mission_type)

    @property
    def current_seq(self) -> int:
        return self.store.current

    def set_mission(self, mission_type: MissionType, items: list[MissionItem]) -> None:
        """Store a mission as if it had been uploaded."""
        self.store.replace(mission_type, items)

    @property
    def events(self) -> list[tuple]:
        """``(event, (sysid, compid), mission_type, count)`` for each transfer start and end."""
        return list(self._server.events) if self._server is not None else []

    @property
    def rejected_frames(self) -> int:
        """Frames the parser refused: corrupt, or (with signing) unsigned or badly signed."""
        return getattr(self._link, "rejected", 0)

    # -- the reactor ------------------------------------------------------------------------

    def _run(self) -> None:
        link = self._link
        try:
            while not self._stopping.is_set():
                next_due = self._tick()
                wait = min(max(next_due - link.clock.monotonic(), 0.0), _STOP_POLL)
                msg = link.recv(wait)
                if msg is not None:
                    self._on_message(msg)
        except LinkError as exc:
            if not self._stopping.is_set():
                self._failure = exc  # wait() raises it in the caller's thread

    def _schedule(self) -> None:
        """On a fake clock: wake at the next deadline (called after every event)."""
        clock = self._link.clock
        if self._timer is not None:
            self._timer.cancel()
        self._timer = clock.call_at(self._next_due(), self._on_timer)

    def _on_timer(self) -> None:
        self._timer = None
        self._tick()
        self._schedule()

    def _on_message(self, msg: Message) -> None:
        self._port.received(msg)
        if self._simulated:
            self._schedule()

    def _tick(self) -> float:
        """Do what is due now: held frames, the re-request timer, the heartbeat."""
        self._port.flush()
        self._server.poll()
        now = self._link.clock.monotonic()
        if now >= self._next_heartbeat and self._link.can_send:
            # Due but unsendable (nobody has spoken yet) it stays due: the first heartbeat
            # then goes out as soon as a ground station is heard.
            self._next_heartbeat = now + self._heartbeat_interval
            self._send_heartbeat()
        return self._next_due()

    def _next_due(self) -> float:
        """The earliest timer; a reactor with none waits for a message (at most _STOP_POLL)."""
        heartbeat = self._next_heartbeat if self._link.can_send else None
        dues = [heartbeat, self._server.next_deadline(), self._port.next_due()]
        return min((d for d in dues if d is not None), default=float("inf"))

    # -- what the vehicle says ----------------------------------------------------------------

    def _handle(self, msg: Message) -> None:
        if self._server.handle(msg):
            return
        if msg.get_type() == "COMMAND_LONG":
            self._on_command(msg)

    def _send(self, msg: Message) -> None:
        self._port.send(msg)

    def _send_heartbeat(self) -> None:
        mav = self._link.mav
        self._send(
            mav.heartbeat_encode(
                mavlink.MAV_TYPE_QUADROTOR,
                _AUTOPILOTS[self.flavour],
                mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                0,
                mavlink.MAV_STATE_STANDBY,
            )
        )
        self._server.send_mission_current()

    def _on_command(self, msg: Message) -> None:
        mav = self._link.mav
        if msg.target_system not in (0, mav.srcSystem) or msg.target_component not in (
            0,
            mav.srcComponent,
        ):
            return
        command, wanted = msg.command, int(msg.param1)
        result = mavlink.MAV_RESULT_ACCEPTED
        reply: Callable[[], None] | None = None
        if command == mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES or (
            command == mavlink.MAV_CMD_REQUEST_MESSAGE
            and wanted == mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION
        ):
            reply = self._send_autopilot_version
        elif (
            command == mavlink.MAV_CMD_REQUEST_MESSAGE
            and wanted == mavlink.MAVLINK_MSG_ID_MISSION_CURRENT
        ):
            reply = self._server.send_mission_current
        elif command == mavlink.MAV_CMD_DO_SET_MISSION_CURRENT and self._set_current_command:
            # param1 = -1 leaves the current item (the command may only reset jump counters)
            if wanted != -1 and not self._server.set_current(wanted):
                result = mavlink.MAV_RESULT_FAILED
        else:
            result = mavlink.MAV_RESULT_UNSUPPORTED
        self._send(
            self._link.mav.command_ack_encode(
                command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent()
            )
        )
        if reply is not None:
            reply()

    def _send_autopilot_version(self) -> None:
        major, minor, patch = _SOFTWARE_VERSIONS[self.flavour]
        version = (
            (major << 24) | (minor << 16) | (patch << 8) | mavlink.FIRMWARE_VERSION_TYPE_OFFICIAL
        )
        mav = self._link.mav
        self._send(
            mav.autopilot_version_encode(
                _CAPABILITIES, version, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, mav.srcSystem
            )
        )


def ground_station_url(url: str) -> str | None:
    """Where a ground station reaches a vehicle on link ``url``: ``udpin:H:P`` is reached at
    ``udpout:H:P`` (127.0.0.1 for every interface), ``tcpin:`` at ``tcp:`` and the reverse;
    ``None`` for a serial link or a port the system has yet to choose (0)."""
    address = parse_url(url)
    if address.kind not in _GCS_KIND or address.port == 0:
        return None
    host = "127.0.0.1" if address.host == "0.0.0.0" else address.host
    return f"{_GCS_KIND[address.kind]}:{host}:{address.port}"


def serve_forever(
    listen: str,
    *,
    loss: float = 0.0,
    seed: int = 0,
    capacity: int = 724,
    flavour: Flavour = "ardupilot",
    store_path: str | os.PathLike[str] | None = None,
    signing_key: bytes | str | None = None,
) -> None:
    """Run a mock autopilot on ``listen`` until interrupted (Ctrl-C).

    ``loss`` drops that fraction of the frames in each direction (seeded by ``seed``). Prints
    one line with the URL it listens on (the port filled in when ``listen`` asked for port 0)
    and the URL a ground station should use.
    """
    if not 0.0 <= loss < 1.0:
        raise ValueError(f"loss must be a fraction in [0, 1), got {loss!r}")
    faults = Faults(drop=loss)
    autopilot = MockAutopilot(
        listen,
        flavour=flavour,
        capacity=capacity,
        store_path=store_path,
        signing_key=signing_key,
        receive_faults=faults,
        send_faults=faults,
        seed=seed,
    )
    with autopilot:
        print(
            f"mock autopilot ({flavour}, capacity {capacity}, loss {loss:.0%}) on "
            f"{autopilot.url}; ground stations connect to {autopilot.gcs_url}",
            flush=True,
        )
        try:
            while autopilot.wait(0.5):
                pass
        except KeyboardInterrupt:
            pass
