"""Shared setup for the mavlink tests: missions, items field by field, simulated links,
scripted vehicles.

A *simulation* is the mission client and the mock autopilot on an in-memory link pair sharing
one fake clock: real MAVLink 2 frames, seeded faults, and time that jumps from event to event,
so a test of five 1.5 s timeouts takes microseconds and always runs the same way.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest
from hypothesis import strategies as st

from mavlink.gcs.client import MissionClient
from mavlink.mission import Mission, build_mission
from mavlink.mission.geo import Origin
from mavlink.mission.items import Command, Frame, MissionItem, MissionType
from mavlink.mock.autopilot import MockAutopilot
from mavlink.protocol.clock import FakeClock
from mavlink.protocol.faults import Faults
from mavlink.protocol.link import mavlink
from mavlink.protocol.memory_link import MemoryLink, memory_link_pair
from mavlink.protocol.timing import Timing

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


#: The command each mission type's test items use: a waypoint, a fence vertex, a rally point.
_COMMANDS = {
    MissionType.MISSION: Command.NAV_WAYPOINT,
    MissionType.FENCE: 5001,  # MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION
    MissionType.RALLY: 5100,  # MAV_CMD_NAV_RALLY_POINT
}


def make_items(
    n: int, mission_type: MissionType = MissionType.MISSION, *, variant: int = 0
) -> list[MissionItem]:
    """``n`` distinct items of ``mission_type``; another ``variant`` gives another mission."""
    return [
        MissionItem(
            seq=seq,
            frame=Frame.GLOBAL_RELATIVE_ALT_INT,
            command=_COMMANDS[mission_type],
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


@pytest.fixture
def scripted() -> Callable[..., tuple[MissionClient, ScriptedVehicle, FakeClock]]:
    """``client, vehicle, clock = scripted(script, timing=...)``: a client facing a script."""

    def build(
        script: Callable[[Any, ScriptedVehicle], None],
        *,
        timing: Timing | None = None,
        uplink: Faults | None = None,
    ) -> tuple[MissionClient, ScriptedVehicle, FakeClock]:
        clock = FakeClock()
        gcs, vehicle_link = memory_link_pair(clock, uplink=uplink)
        vehicle = ScriptedVehicle(vehicle_link, script)

        def on_message(msg: Any) -> None:
            if msg.get_type() == "HEARTBEAT":
                return
            vehicle.received.append(msg)
            script(msg, vehicle)

        vehicle_link.on_message = on_message
        return MissionClient(gcs, timing=timing), vehicle, clock

    return build
