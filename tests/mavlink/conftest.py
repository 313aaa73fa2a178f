"""Fixtures for the mission-protocol tests: missions, simulated links, scripted vehicles.

A *simulation* is the mission client and the mock autopilot on an in-memory link pair sharing
one fake clock: real MAVLink 2 frames, seeded faults, and time that jumps from event to event,
so a test of five 1.5 s timeouts takes microseconds and always runs the same way.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import pytest

from mavlink.autopilot import MockAutopilot
from mavlink.client import MissionClient
from mavlink.clock import FakeClock
from mavlink.faults import Faults
from mavlink.items import Command, Frame, MissionItem, MissionType
from mavlink.memory_link import MemoryLink, memory_link_pair
from mavlink.timing import Timing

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
