"""Which vehicles an upload may go to: the operator's list, never the caller's choice.

A caller names a target (``embedded`` or a link URL); the service talks only to the vehicles
its settings allow (:attr:`~service.settings.Settings.autopilot_targets`, and the embedded mock
autopilot). Anything else is refused with 403 before a packet is sent or a name looked up, so
the service can be made neither a port scanner nor a listener on an interface of the caller's
choosing, nor made to open a device.

Host names are resolved once, when the service starts, and only those of the allowed targets:
a request's target matches an allowed vehicle by its IPv4 address (``localhost`` is 127.0.0.1)
or by a host name spelt as in the settings, and is never looked up itself.
"""

from __future__ import annotations

import ipaddress
from collections.abc import Iterable

from mavlink.errors import InvalidLinkUrl
from mavlink.gcs.vehicles import Vehicle, resolve_host, vehicle_at
from mavlink.mock.autopilot import ground_station_url
from mavlink.protocol.link import parse_url
from service.problems.document import ProblemError
from service.problems.mapping import invalid_input, mavlink_problem

EMBEDDED = "embedded"


def _without_lookup(host: str) -> str:
    """A request's host as an address without asking the network: an IPv4 literal, or
    ``localhost``; any other name raises LookupError, to be matched by its spelling."""
    if host.lower() != "localhost":
        try:
            ipaddress.IPv4Address(host)
        except ValueError:
            raise LookupError(host) from None
    return resolve_host(host)


class Targets:
    """The vehicles uploads may go to: ``allowed`` link URLs (resolved now, DNS included) and
    the ``embedded`` mock autopilot's ground-station URL, when one runs."""

    def __init__(self, allowed: Iterable[str], embedded: str | None) -> None:
        self.embedded = vehicle_at(embedded) if embedded is not None else None
        self._vehicles: set[Vehicle] = set()
        self._by_name: dict[tuple[str, str, int], Vehicle] = {}
        for url in allowed:
            vehicle = vehicle_at(url)
            self._vehicles.add(vehicle)
            address = parse_url(url)
            if address.kind != "serial":
                self._by_name[address.kind, address.host.lower(), address.port] = vehicle
        if self.embedded is not None:
            self._vehicles.add(self.embedded)

    @classmethod
    def from_settings(
        cls, targets: list[str], autopilot_address: str, embedded: str | None
    ) -> Targets:
        """With no ``targets`` configured: the vehicle at the ground-station end of
        ``autopilot_address`` (the embedded mock itself, when it runs there)."""
        if not targets:
            default = ground_station_url(autopilot_address)
            targets = [default] if default is not None else []
        return cls(targets, embedded)

    def vehicle(self, target: str, field: str) -> Vehicle:
        """The allowed vehicle ``target`` names; 422 naming ``field`` for a malformed target,
        403 for one the settings do not allow. Never blocks."""
        if target == EMBEDDED:
            if self.embedded is None:
                raise invalid_input(
                    field, "no embedded autopilot runs (CURVEPLAN_AUTOPILOT_EMBEDDED is off)"
                )
            return self.embedded
        try:
            address = parse_url(target)
        except InvalidLinkUrl as exc:
            raise mavlink_problem(exc, target_field=field) from exc
        try:
            vehicle = vehicle_at(target, resolve=_without_lookup)
        except LookupError:
            vehicle = self._by_name.get((address.kind, address.host.lower(), address.port))
        if vehicle is None or vehicle not in self._vehicles:
            raise ProblemError(
                403,
                "target-not-allowed",
                "Target not allowed",
                f"{field}: {address.url} is not a vehicle this service may talk to; the "
                "operator lists those in CURVEPLAN_AUTOPILOT_TARGETS",
            )
        return vehicle
