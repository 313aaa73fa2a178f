"""Shared setup for the mavlink tests: missions, items field by field, simulated links,
scripted vehicles.

A *simulation* is the mission client and the mock autopilot on an in-memory link pair sharing
one fake clock: real MAVLink 2 frames, seeded faults, and time that jumps from event to event,
so a test of five 1.5 s timeouts takes microseconds and always runs the same way.
"""

from __future__ import annotations

import math
import struct
import threading
from collections.abc import Callable, Iterator, Sequence
from dataclasses import astuple, dataclass, field
from typing import Any

import numpy as np
import pytest
from hypothesis import strategies as st

from mavlink.gcs.client import MissionClient
from mavlink.gcs.transfer.exchange import Transfer
from mavlink.mission import Mission, build_mission
from mavlink.mission.geo import Origin
from mavlink.mission.items import Command, Frame, MissionItem, MissionType
from mavlink.mock.autopilot import MockAutopilot
from mavlink.protocol.clock import FakeClock
from mavlink.protocol.faults import Faults
from mavlink.protocol.link import mavlink
from mavlink.protocol.memory_link import MemoryLink, memory_link_pair
from mavlink.protocol.timing import RttEstimator, Timing

ZURICH = Origin(47.3977507, 8.5456074, 488.0)
SQUARE = np.array([[0.0, 0.0], [-40.0, 0.0], [-40.0, 40.0], [0.0, 40.0]])

#: Times read from a :class:`FakeClock` are sums of a few float delays (0.01 s, 0.25 s, ...):
#: they carry rounding of ~1e-16 s, while a wrong timeout or a missed resend is off by a
#: millisecond at least.
CLOCK_TOLERANCE_S = 1e-9

#: The fields of ``MISSION_ITEM_INT`` after its two target ids, as pymavlink's message
#: definition names them: the tests build and read items of the other implementations (pymavlink,
#: MAVSDK) by these names, independently of the argument order in :mod:`mavlink.mission.wire`.
ITEM_FIELDS = tuple(
    name
    for name in mavlink.MAVLink_mission_item_int_message.fieldnames
    if name not in ("target_system", "target_component")
)


#: The range of each integer C type of pymavlink's MISSION_ITEM_INT fields: the oracle of what
#: an integer field can carry, independent of :mod:`mavlink.mission.checks`.
C_TYPE_RANGES = {
    "uint8_t": (0, 2**8 - 1),
    "uint16_t": (0, 2**16 - 1),
    "int32_t": (-(2**31), 2**31 - 1),
}
#: ``{field: C type}`` of MISSION_ITEM_INT after its target ids, from pymavlink's definition.
WIRE_TYPES = dict(
    zip(
        mavlink.MAVLink_mission_item_int_message.fieldnames,
        mavlink.MAVLink_mission_item_int_message.fieldtypes,
        strict=True,
    )
)


def exact(value: object) -> tuple[type, object]:
    """``value`` with its type, floats by their bits (so that -0.0 differs from 0.0 and NaN
    equals NaN): what "the same value" means where bit for bit is meant."""
    return type(value), struct.pack("<d", value) if isinstance(value, float) else value


def exact_fields(item: MissionItem) -> list[tuple[type, object]]:
    return [exact(value) for value in astuple(item)]


def shortest_float32_decimal(value: float) -> float | None:
    """The oracle of :func:`mavlink.mission.float32.compact_float32`: numpy's positional
    formatting of the float32, with as few digits as read back as the same float32."""
    if math.isnan(value):
        return None
    return float(np.format_float_positional(np.float32(value), unique=True, trim="0"))


def waypoint(seq: int, **fields: object) -> MissionItem:
    """A NAV_WAYPOINT 10 m up in frame GLOBAL_RELATIVE_ALT at ``x = y = 1``, ``fields`` changed."""
    values: dict[str, Any] = {
        "seq": seq,
        "frame": Frame.GLOBAL_RELATIVE_ALT,
        "command": Command.NAV_WAYPOINT,
        "x": 1,
        "y": 1,
        "z": 10.0,
    }
    return MissionItem(**(values | fields))


def qgc_plan(items: list[dict[str, Any]], home: list[float]) -> dict[str, Any]:
    """A PX4 ``.plan`` as QGroundControl 4 saves one (keys and types after its file-format page)
    holding ``items`` and ``home``: no fence, no rally points, QGroundControl's default speeds."""
    return {
        "fileType": "Plan",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "groundStation": "QGroundControl",
        "mission": {
            "cruiseSpeed": 15,
            "firmwareType": 12,
            "globalPlanAltitudeMode": 1,
            "hoverSpeed": 5,
            "items": items,
            "plannedHomePosition": home,
            "vehicleType": 2,
            "version": 2,
        },
        "rallyPoints": {"points": [], "version": 2},
        "version": 1,
    }


def square_mission(**options: object) -> Mission:
    """:func:`build_mission` of :data:`SQUARE` at :data:`ZURICH`, 30 m up unless ``options``
    say otherwise."""
    return build_mission(SQUARE, ZURICH, **{"altitude_m": 30.0, **options})  # type: ignore[arg-type]


_FLOAT32S = st.floats(width=32, allow_nan=True, allow_infinity=False)


def sendable_items(
    seq: st.SearchStrategy[int], frames: Sequence[int]
) -> st.SearchStrategy[MissionItem]:
    """Items that can be sent as they are: every field anywhere in its wire range (params any
    float32 or NaN), positions anywhere on the globe, ``seq`` drawn from ``seq`` and the frame
    from ``frames``."""
    return st.builds(
        MissionItem,
        seq=seq,
        frame=st.sampled_from(frames),
        command=st.integers(0, 65_535),
        current=st.integers(0, 1),
        autocontinue=st.integers(0, 1),
        param1=_FLOAT32S,
        param2=_FLOAT32S,
        param3=_FLOAT32S,
        param4=_FLOAT32S,
        x=st.integers(-900_000_000, 900_000_000),
        y=st.integers(-1_800_000_000, 1_800_000_000),
        z=st.floats(-500, 10_000, width=32),
    )


def item_fields(item: MissionItem, **changes: float) -> dict[str, Any]:
    """``item``'s :data:`ITEM_FIELDS` by name, with ``changes`` in place of some: keyword
    arguments for a pymavlink encoder or a MAVSDK item."""
    return {name: changes.get(name, getattr(item, name)) for name in ITEM_FIELDS}


def item_from(source: Any) -> MissionItem:
    """The :class:`MissionItem` carried by a pymavlink message or a MAVSDK item, read by name."""
    return MissionItem(**{name: getattr(source, name) for name in ITEM_FIELDS})


def make_items(
    n: int, mission_type: MissionType = MissionType.MISSION, *, variant: int = 0
) -> list[MissionItem]:
    """``n`` distinct items of ``mission_type``; another ``variant`` gives another mission.

    Each type's are what both firmwares the mock plays take and keep as they are: waypoints;
    a fence of exclusion circles (radius > 0, frame GLOBAL, z 0: ArduPilot keeps no fence
    altitude; no inclusion zone, which PX4 would want around home); rally points."""
    if mission_type == MissionType.FENCE:
        return [
            MissionItem(
                seq=seq,
                frame=Frame.GLOBAL,
                command=Command.NAV_FENCE_CIRCLE_EXCLUSION,
                param1=5.0 + 0.25 * seq + variant,
                x=473977418 + 1000 * seq + 7 * variant,
                y=85455939 - 500 * seq,
                mission_type=mission_type,
            )
            for seq in range(n)
        ]
    command = (
        Command.NAV_WAYPOINT if mission_type == MissionType.MISSION else Command.NAV_RALLY_POINT
    )
    return [
        MissionItem(
            seq=seq,
            frame=Frame.GLOBAL_RELATIVE_ALT_INT,
            command=command,
            current=int(seq == 0 and mission_type == MissionType.MISSION),
            param1=0.25 * seq,
            param2=2.0,
            param4=float("nan"),
            x=473977418 + 1000 * seq + 7 * variant,
            y=85455939 - 500 * seq,
            z=30.0 + variant,
            mission_type=mission_type,
        )
        for seq in range(n)
    ]


#: The mission a vehicle holds before a test's upload: what a failed upload must leave.
PREVIOUS = make_items(2, variant=1)


def refused_upload(
    sim: Sim,
    items: list[MissionItem],
    error: type[BaseException],
    match: str | None = None,
    **upload_options: Any,
) -> Any:
    """The ``error`` (its message matching ``match``) of uploading ``items`` to a vehicle that
    holds :data:`PREVIOUS`, and still holds it afterwards."""
    sim.autopilot.set_mission(MissionType.MISSION, PREVIOUS)
    with pytest.raises(error, match=match) as caught:
        sim.client.upload(items, **upload_options)
    assert sim.autopilot.mission() == PREVIOUS
    return caught.value


@dataclass
class Sim:
    """A client and a mock autopilot on one simulated link."""

    clock: FakeClock
    gcs: MemoryLink
    vehicle: MemoryLink
    autopilot: MockAutopilot
    client: MissionClient


@pytest.fixture
def make_sim() -> Iterator[Callable[..., Sim]]:
    """Build a simulation: ``make_sim(uplink=Faults(...), downlink=..., seed=0,
    timing=Timing(...), **mock_autopilot_options)``."""
    started: list[MockAutopilot] = []

    def build(
        *,
        uplink: Faults | None = None,
        downlink: Faults | None = None,
        seed: int = 0,
        timing: Timing | None = None,
        client_timing: Timing | None = None,
        **autopilot_options: Any,
    ) -> Sim:
        clock = FakeClock()
        gcs, vehicle = memory_link_pair(clock, uplink=uplink, downlink=downlink, seed=seed)
        autopilot = MockAutopilot(vehicle, timing=timing, **autopilot_options).start()
        started.append(autopilot)
        client = MissionClient(gcs, timing=client_timing or timing)
        return Sim(clock, gcs, vehicle, autopilot, client)

    yield build
    for autopilot in started:
        autopilot.stop()


@dataclass
class ScriptedVehicle:
    """The vehicle end of a simulated link, answering as a test scripts it.

    ``script(msg, vehicle)`` is called with each message received (after it is recorded in
    ``received``); it answers with ``vehicle.send(...)``, building messages with ``vehicle.mav``.
    """

    link: MemoryLink
    script: Callable[[Any, ScriptedVehicle], None]
    received: list[Any] = field(default_factory=list)

    @property
    def mav(self) -> Any:
        return self.link.mav

    def send(self, msg: Any) -> None:
        self.link.send(msg)

    def request(self, seq: int, mission_type: int = 0) -> None:
        self.send(self.mav.mission_request_int_encode(255, 190, seq, mission_type))

    def ack(self, result: int, mission_type: int = 0) -> None:
        self.send(self.mav.mission_ack_encode(255, 190, result, mission_type))

    def of_type(self, name: str) -> list[Any]:
        return [m for m in self.received if m.get_type() == name]


def scripted_link(
    script: Callable[[Any, ScriptedVehicle], None], *, uplink: Faults | None = None
) -> tuple[MemoryLink, ScriptedVehicle, FakeClock]:
    """``gcs_link, vehicle, clock``: the ground station's end of a link whose vehicle end runs
    ``script`` (heartbeats aside)."""
    clock = FakeClock()
    gcs, vehicle_link = memory_link_pair(clock, uplink=uplink)
    vehicle = ScriptedVehicle(vehicle_link, script)

    def on_message(msg: Any) -> None:
        if msg.get_type() == "HEARTBEAT":
            return
        vehicle.received.append(msg)
        script(msg, vehicle)

    vehicle_link.on_message = on_message
    return gcs, vehicle, clock


@pytest.fixture
def scripted() -> Callable[..., tuple[MissionClient, ScriptedVehicle, FakeClock]]:
    """``client, vehicle, clock = scripted(script, timing=...)``: a client facing a script."""

    def build(
        script: Callable[[Any, ScriptedVehicle], None],
        *,
        timing: Timing | None = None,
        uplink: Faults | None = None,
    ) -> tuple[MissionClient, ScriptedVehicle, FakeClock]:
        gcs, vehicle, clock = scripted_link(script, uplink=uplink)
        return MissionClient(gcs, timing=timing), vehicle, clock

    return build


def transfer_on(link: MemoryLink, timing: Timing | None = None) -> tuple[Transfer, threading.Event]:
    """A transfer of ``link`` with the vehicle at 1/1, and the flag that cancels it."""
    cancel = threading.Event()
    return Transfer(link, (1, 1), timing or Timing(), RttEstimator(), cancel), cancel
