"""The mission client: what a ground station (curveplan's service) calls.

>>> from mavlink.mock.autopilot import MockAutopilot
>>> from mavlink.gcs.client import MissionClient
>>> from mavlink.mission.items import Command, Frame, MissionItem
>>> takeoff = MissionItem(seq=0, frame=Frame.GLOBAL_RELATIVE_ALT, command=Command.NAV_TAKEOFF,
...                       x=473977420, y=85455940, z=10.0)
>>> with MockAutopilot() as vehicle, MissionClient.connect(vehicle.gcs_url) as client:
...     report = client.upload([takeoff], progress=lambda done, total: None)
...     stored = client.download()
>>> report.verified, [Command(item.command).name for item in stored]
(True, ['NAV_TAKEOFF'])

Each operation holds the client's link for its whole exchange: operations on one client never
interleave, from however many threads. A second caller waits for the first to end, or with
``blocking=False`` gets :class:`~mavlink.errors.LinkBusy` at once. Two clients are two links,
and a vehicle answers both: a process that talks to a vehicle from several places takes its
client from :class:`mavlink.gcs.vehicles.VehicleLinks`, which keeps one per vehicle.
The protocol details (resends, what is ignored, what is an error) are in
:mod:`mavlink.gcs.transfer`, one module per operation; timeouts in :mod:`mavlink.protocol.timing`.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Literal

from mavlink.errors import (
    InvalidMission,
    LinkBusy,
    LinkError,
    TransferCancelled,
    TransferTimeout,
    VerificationFailed,
)
from mavlink.gcs.transfer import commands
from mavlink.gcs.transfer.download import download
from mavlink.gcs.transfer.exchange import Progress, Transfer
from mavlink.gcs.transfer.upload import plan_differences, upload
from mavlink.mission.items import MAX_ITEMS, MissionItem, MissionType
from mavlink.protocol.link import GCS_COMPONENT, GCS_SYSTEM, Link, frame_is_signed, open_link
from mavlink.protocol.timing import RttEstimator, Timing

SetCurrentMethod = Literal["auto", "command", "message"]

#: How often a wait for a listening link's first peer looks whether it was cancelled.
_CANCEL_POLL_S = 0.05


@dataclass(frozen=True, slots=True)
class UploadReport:
    """What an upload did.

    ``retries``: messages sent again (COUNT, items answered twice, the last item repeated).
    ``verified``: the mission read back equals the one sent (``None``: not checked).
    ``acknowledged``: the vehicle's final MISSION_ACK arrived; ``False`` when it was lost and a
    download established that the vehicle holds the new mission.
    """

    target: str
    mission_type: MissionType
    items: int
    retries: int
    duration_s: float
    verified: bool | None
    acknowledged: bool = True


@dataclass(frozen=True, slots=True)
class VehicleInfo:
    """Who answered: from its HEARTBEAT and (when it sent one) its AUTOPILOT_VERSION."""

    system: int
    component: int
    autopilot: int  # MAV_AUTOPILOT: 3 ArduPilot, 12 PX4
    vehicle_type: int  # MAV_TYPE: 2 quadrotor, ...
    signed: bool  # its frames carry MAVLink 2 signatures
    capabilities: int | None  # MAV_PROTOCOL_CAPABILITY bits, None without AUTOPILOT_VERSION


def _validate(items: Sequence[MissionItem], mission_type: MissionType) -> list[MissionItem]:
    items = list(items)
    if len(items) > MAX_ITEMS:
        raise InvalidMission(
            "items", f"at most {MAX_ITEMS} items fit in a MISSION_COUNT, got {len(items)}"
        )
    for i, item in enumerate(items):
        if not isinstance(item, MissionItem):
            raise InvalidMission(
                f"items[{i}]", f"must be a MissionItem, got {type(item).__name__}", value=item,
                message=f"items[{i}] must be a MissionItem, got {type(item).__name__}",
            )
        if item.seq != i:
            reason = f"is {item.seq}: items must be numbered 0..{len(items) - 1} in order"
            raise InvalidMission(
                f"items[{i}].seq", reason, value=item.seq, message=f"items[{i}].seq {reason}"
            )
        if item.mission_type != mission_type:
            reason = (
                f"is {item.mission_type}, but this is a {mission_type.name} upload "
                f"({int(mission_type)})"
            )
            raise InvalidMission(
                f"items[{i}].mission_type", reason, value=item.mission_type,
                message=f"items[{i}].mission_type {reason}",
            )
    return items


def _mission_type(value: int, *, allow_all: bool = False) -> MissionType:
    try:
        mission_type = MissionType(value)
    except ValueError:
        reason = f"must be 0 (mission), 1 (fence) or 2 (rally), got {value!r}"
        raise InvalidMission(
            "mission_type", reason, value=value, message=f"mission_type {reason}"
        ) from None
    if mission_type == MissionType.ALL and not allow_all:
        raise InvalidMission(
            "mission_type", "255 (all) is only valid for clear()", value=value,
            message="mission_type 255 (all) is only valid for clear()",
        )
    return mission_type


class MissionClient:
    """The ground-station side of the MAVLink mission protocol on one link.

    ``target_system``/``target_component``: the vehicle (1/1 unless :meth:`wait_vehicle` finds
    another). ``timing``: resend timeouts and patience (adaptive, by default).
    """

    def __init__(
        self,
        link: Link,
        *,
        target_system: int = 1,
        target_component: int = 1,
        timing: Timing | None = None,
    ) -> None:
        self.link = link
        self.target = (target_system, target_component)
        self.timing = timing or Timing()
        self._rtt = RttEstimator()  # kept across transfers: the link's round trip
        self._lock = threading.Lock()
        self._active: threading.Event | None = None
        #: A ``time.monotonic()`` instant: an operation begun while it is set is cancelled when
        #: it passes (at once if it has passed), as by :meth:`cancel`.
        self.deadline: float | None = None

    @classmethod
    def connect(
        cls,
        url: str,
        *,
        signing_key: bytes | str | None = None,
        source_system: int = GCS_SYSTEM,
        source_component: int = GCS_COMPONENT,
        target_system: int = 1,
        target_component: int = 1,
        timing: Timing | None = None,
        connect_timeout: float | None = None,
    ) -> MissionClient:
        """Open ``url`` (see :mod:`mavlink.protocol.link`) as a ground station (255/190 by default);
        ``connect_timeout`` bounds a TCP connect."""
        link = open_link(
            url,
            source_system=source_system,
            source_component=source_component,
            signing=signing_key,
            connect_timeout=connect_timeout,
        )
        return cls(
            link, target_system=target_system, target_component=target_component, timing=timing
        )

    def close(self) -> None:
        self.link.close()

    def __enter__(self) -> MissionClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- operations ---------------------------------------------------------------------------

    def upload(
        self,
        items: Sequence[MissionItem],
        mission_type: MissionType = MissionType.MISSION,
        *,
        verify: bool = True,
        progress: Progress | None = None,
        blocking: bool = True,
    ) -> UploadReport:
        """Upload ``items`` (seq 0..n-1, all of ``mission_type``); replaces what the vehicle has.

        ``progress(done, total)`` is called as the vehicle confirms items (it asks for the next
        one, and finally ACKs). With ``verify`` the mission is read back and compared item by
        item (all fields but ``current``); a difference raises VerificationFailed.
        """
        mission_type = _mission_type(mission_type)
        items = _validate(items, mission_type)
        with self._transfer(blocking) as transfer:
            start = self.link.clock.monotonic()
            acknowledged = upload(transfer, items, mission_type, progress)
            differences: list[tuple] = []
            unreadable: TransferTimeout | None = None
            if not acknowledged:
                verified: bool | None = True  # the download that settled the lost ACK matched
            elif not verify:
                verified = None
            else:
                differences, unreadable = self._read_back(transfer, items, mission_type)
                verified = None if unreadable is not None else not differences
            report = UploadReport(
                target=self.link.url,
                mission_type=mission_type,
                items=len(items),
                retries=transfer.resends,
                duration_s=self.link.clock.monotonic() - start,
                verified=verified,
                acknowledged=acknowledged,
            )
        if unreadable is not None:
            raise VerificationFailed(
                f"the autopilot accepted the upload of {len(items)} items, but reading it back "
                f"to verify failed twice: {unreadable}",
                report=report,
                differences=[],
            ) from unreadable
        if differences:
            seq, sent, stored = differences[0]
            raise VerificationFailed(
                f"the autopilot accepted the upload of {len(items)} items, but {len(differences)} "
                f"differ when read back (first at seq {seq}: sent {sent}, stored {stored})",
                report=report,
                differences=differences,
            )
        return report

    @staticmethod
    def _read_back(
        transfer: Transfer, items: list[MissionItem], mission_type: MissionType
    ) -> tuple[list[tuple], TransferTimeout | None]:
        """``(differences, None)`` between ``items`` and a download, or ``([], error)`` when
        two downloads in a row timed out."""
        error: TransferTimeout | None = None
        for _ in range(2):
            try:
                held = download(transfer, mission_type, None, cancellable=False)
            except TransferTimeout as exc:
                error = exc
                continue
            return plan_differences(items, held), None
        return [], error

    def download(
        self,
        mission_type: MissionType = MissionType.MISSION,
        *,
        progress: Progress | None = None,
        blocking: bool = True,
    ) -> list[MissionItem]:
        """The items the vehicle holds for ``mission_type``."""
        mission_type = _mission_type(mission_type)
        with self._transfer(blocking) as transfer:
            return download(transfer, mission_type, progress)

    def clear(
        self, mission_type: MissionType = MissionType.MISSION, *, blocking: bool = True
    ) -> None:
        """Delete the vehicle's items of ``mission_type`` (``MissionType.ALL``: all three)."""
        mission_type = _mission_type(mission_type, allow_all=True)
        with self._transfer(blocking) as transfer:
            commands.clear(transfer, mission_type)

    def set_current(
        self, seq: int, *, method: SetCurrentMethod = "auto", blocking: bool = True
    ) -> str:
        """Make flight-plan item ``seq`` the current one; returns the way that worked.

        ``"command"`` sends MAV_CMD_DO_SET_MISSION_CURRENT (224), which the devguide now
        prefers; ``"message"`` the older MISSION_SET_CURRENT; ``"auto"`` tries the command and
        falls back to the message when the vehicle answers UNSUPPORTED.
        """
        if not isinstance(seq, int) or not 0 <= seq <= MAX_ITEMS:
            reason = f"must be an item number 0..{MAX_ITEMS}, got {seq!r}"
            raise InvalidMission("seq", reason, value=seq, message=f"seq {reason}")
        if method not in ("auto", "command", "message"):
            reason = f"must be 'auto', 'command' or 'message', got {method!r}"
            raise InvalidMission("method", reason, value=method, message=f"method {reason}")
        with self._transfer(blocking) as transfer:
            return commands.set_current(transfer, seq, method)

    def wait_vehicle(self, timeout: float = 5.0, *, blocking: bool = True) -> VehicleInfo:
        """Wait for the target's HEARTBEAT and ask for its AUTOPILOT_VERSION.

        This also measures the link's round trip, so the first transfer's timeouts adapt.
        """
        with self._transfer(blocking, wait_for_peer=timeout) as transfer:
            heartbeat = commands.wait_for_heartbeat(transfer, timeout)
            version = commands.autopilot_version(transfer)
        return VehicleInfo(
            system=heartbeat.get_srcSystem(),
            component=heartbeat.get_srcComponent(),
            autopilot=heartbeat.autopilot,
            vehicle_type=heartbeat.type,
            signed=frame_is_signed(heartbeat),
            capabilities=version.capabilities if version is not None else None,
        )

    def cancel(self) -> None:
        """Cancel the transfer in progress (from any thread); no effect when idle."""
        active = self._active
        if active is not None:
            active.set()

    # -- the lock and the session -------------------------------------------------------------

    @contextmanager
    def _transfer(
        self, blocking: bool, *, wait_for_peer: float | None = None
    ) -> Iterator[Transfer]:
        if not self._lock.acquire(blocking=blocking):
            raise LinkBusy(
                f"another mission transfer is in progress with {self.link.url}; "
                "try again when it has finished"
            )
        cancel = threading.Event()
        self._active = cancel
        expiry = None
        if self.deadline is not None:
            expiry = threading.Timer(max(self.deadline - time.monotonic(), 0.0), cancel.set)
            expiry.start()
        try:
            self.link.drain()  # late answers to an earlier transfer must not be taken as ours
            self._await_peer(wait_for_peer, cancel)
            yield Transfer(self.link, self.target, self.timing, self._rtt, cancel)
        finally:
            if expiry is not None:
                expiry.cancel()
            self._active = None
            self._lock.release()

    def _await_peer(self, within: float | None, cancel: threading.Event) -> None:
        """A listening link has nobody to send to until the vehicle has spoken."""
        if self.link.can_send:
            return
        if within is None:
            within = self.timing.patience
        deadline = self.link.clock.monotonic() + within
        while not self.link.can_send:
            if cancel.is_set():
                raise TransferCancelled("cancelled while waiting for the vehicle to speak first")
            remaining = deadline - self.link.clock.monotonic()
            if remaining <= 0:
                raise LinkError(
                    f"nothing has been heard on {self.link.url} within {within} s: "
                    "a listening link cannot send until the vehicle speaks first"
                )
            # In slices, so that cancel() is seen within one of them.
            self.link.recv(min(remaining, _CANCEL_POLL_S))
