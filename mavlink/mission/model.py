"""The mission: the items of one mission type, validated, with what mission files need.

A :class:`Mission` is what is uploaded, written to a file, downloaded back and compared: a tuple
of :class:`~mavlink.mission.items.MissionItem` with contiguous ``seq`` from 0, the autopilot
``flavour`` it was built for, and its ``home`` position. It is validated on construction, so a
``Mission`` that exists is one that can leave (every wire field in range, every position on the
globe, every altitude sane, see :func:`~mavlink.mission.checks.check_item`); the builder
(:mod:`mavlink.mission.builder`) and the file readers only make valid ones.

Flavours
    ``ardupilot`` keeps home at seq 0 of the flight plan (ArduPilot does, and Mission Planner
    files start with it); ``px4`` has no home item, and its home is separate and may be unknown.

Mission types
    A fence (``MAV_MISSION_TYPE_FENCE``) or a set of rally points (``MAV_MISSION_TYPE_RALLY``) is
    a ``Mission`` too, of items of that type. It has no home item in either flavour (its
    ``home``, if given, is the vehicle's, e.g. for the check that a fence contains it), and its
    items must make a fence or rally points as MAVLink defines them
    (:func:`~mavlink.mission.checks.check_fence_items`,
    :func:`~mavlink.mission.checks.check_rally_items`); :mod:`mavlink.mission.fence` builds them.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from mavlink.mission.checks import TYPE_CHECKS, MissionError, check_item, is_integer
from mavlink.mission.geo import Origin
from mavlink.mission.items import MAX_ITEMS, Command, Frame, MissionItem, MissionType
from mavlink.mission.wire import DEG_E7, GLOBAL_FRAMES, has_global_position

__all__ = [
    "FLAVOURS",
    "Mission",
    "check_choice",
    "check_fits",
    "check_flavour",
    "home_item",
]

FLAVOURS = ("ardupilot", "px4")


def check_choice(value: object, choices: Sequence[str], field: str) -> str:
    """``value`` if it is one of ``choices``, else a :class:`MissionError` naming them all."""
    if value not in choices:
        names = ", ".join(repr(c) for c in choices[:-1]) + f" or {choices[-1]!r}"
        raise MissionError(field, f"expected {names}, got {value!r}")
    return str(value)


def check_flavour(flavour: object) -> str:
    """``flavour`` if it is one of :data:`FLAVOURS` (``mission.flavour`` in errors)."""
    return check_choice(flavour, FLAVOURS, "mission.flavour")


def check_fits(count: int, capacity: int | None = None) -> None:
    """Raise :class:`MissionError` unless ``count`` items fit a vehicle holding ``capacity``
    items (``None``: any vehicle) and a ``MISSION_COUNT`` (:data:`MAX_ITEMS`)."""
    if capacity is not None and (not is_integer(capacity) or capacity < 1):
        raise MissionError("capacity", f"expected a positive whole number, got {capacity!r}")
    for limit in (capacity, MAX_ITEMS):
        if limit is not None and count > limit:
            raise MissionError("mission", f"{count} items exceed the capacity of {limit}")


def home_item(home: Origin, *, seq: int = 0, current: int = 1) -> MissionItem:
    """The home position as ArduPilot stores it at seq 0 and Mission Planner writes it on line 0:
    a NAV_WAYPOINT in frame GLOBAL (altitude above mean sea level), all params zero."""
    return MissionItem(
        seq=seq,
        frame=Frame.GLOBAL,
        command=Command.NAV_WAYPOINT,
        current=current,
        x=round(home.lat * DEG_E7),
        y=round(home.lon * DEG_E7),
        z=home.alt_m,
    )


def home_of(item: MissionItem) -> Origin:
    """The home an item with a global position stands for (the inverse of :func:`home_item`)."""
    return Origin(item.lat_deg, item.lon_deg, item.z)


@dataclass(frozen=True, slots=True)
class Mission:
    """The items of one mission type, validated, with the metadata mission files need.

    ``home`` is quantised as the wire carries it (1e-7 degree, float32 altitude) so that a mission
    written to a file and read back compares equal. For an ``ardupilot`` flight plan it is item 0
    (given or not: a different one is an error), a command with a position in a global frame,
    its altitude as that frame has it (GLOBAL's is above mean sea level); for ``px4``, and for
    fences and rally points, it is separate and may be unknown (``None``), e.g. for a mission
    downloaded from a vehicle.
    """

    items: tuple[MissionItem, ...]
    flavour: str = "ardupilot"
    home: Origin | None = None

    def __post_init__(self) -> None:
        items = tuple(self.items)
        object.__setattr__(self, "items", items)
        check_flavour(self.flavour)
        check_fits(len(items))
        for index, item in enumerate(items):
            _check_member(item, index, items[0])
        mission_type = self.mission_type
        if mission_type in TYPE_CHECKS:
            TYPE_CHECKS[mission_type](items, "mission")
        if self.home is not None and not isinstance(self.home, Origin):
            raise MissionError(
                "mission.home", f"expected an Origin, got {type(self.home).__name__}"
            )
        home = None if self.home is None else home_of(home_item(self.home))
        if self.flavour == "ardupilot" and mission_type == MissionType.MISSION and items:
            home = _ardupilot_home(items[0], home)
        object.__setattr__(self, "home", home)

    @classmethod
    def from_items(
        cls, items: Iterable[MissionItem], *, flavour: str = "ardupilot", home: Origin | None = None
    ) -> Mission:
        """A validated mission from items (e.g. downloaded from a vehicle or read from a file)."""
        return cls(tuple(items), flavour, home)

    @classmethod
    def _from_checked(
        cls, items: tuple[MissionItem, ...], flavour: str, home: Origin | None
    ) -> Mission:
        """The mission taken as it is, without ``__post_init__``: only for the builder, which
        checked every value its items are made of and made ``home`` as the wire carries it
        (what ``__post_init__`` would store). Checking its items again one by one would make
        building a mission of many waypoints take half as long again."""
        mission = object.__new__(cls)
        object.__setattr__(mission, "items", items)
        object.__setattr__(mission, "flavour", flavour)
        object.__setattr__(mission, "home", home)
        return mission

    @property
    def mission_type(self) -> MissionType:
        return MissionType(self.items[0].mission_type) if self.items else MissionType.MISSION

    @property
    def speed_mps(self) -> float | None:
        """The speed set by the first DO_CHANGE_SPEED item, or ``None`` if there is none."""
        for item in self.items:
            if item.command == Command.DO_CHANGE_SPEED:
                return item.param2
        return None

    def check_capacity(self, capacity: int) -> None:
        """Raise :class:`MissionError` if the items do not fit a vehicle holding ``capacity``."""
        check_fits(len(self.items), capacity)


def _check_member(item: object, index: int, first: MissionItem) -> None:
    """Item ``index`` of a mission whose item 0 is ``first``: a sendable item, numbered in
    order, of the same mission type."""
    field = f"mission.items[{index}]"
    if not isinstance(item, MissionItem):
        raise MissionError(field, f"expected a MissionItem, got {type(item).__name__}")
    if item.seq != index:
        raise MissionError(f"{field}.seq", f"expected {index} (contiguous from 0), got {item.seq}")
    if item.mission_type != first.mission_type:
        raise MissionError(
            f"{field}.mission_type",
            f"{item.mission_type} differs from item 0's {first.mission_type}",
        )
    check_item(item, field)


def _ardupilot_home(first: MissionItem, given: Origin | None) -> Origin:
    """The home of an ardupilot mission: its item 0, which must have a position and agree with
    the home ``given`` (if any). Its frame may be any global one: ArduPilot replaces item 0 with
    the home it knows, and its own autotest files write some in frame 3."""
    if first.frame not in GLOBAL_FRAMES:
        raise MissionError(
            "mission.items[0].frame",
            "an ardupilot mission's item 0 is home, in a global frame (e.g. GLOBAL, 0); "
            f"got {first.frame}",
        )
    if not has_global_position(first.frame, first.command):
        raise MissionError(
            "mission.items[0].command",
            "an ardupilot mission's item 0 is home, a command with a position "
            f"(e.g. NAV_WAYPOINT, 16); got {first.command}",
        )
    home = home_of(first)
    if given is not None and given != home:
        raise MissionError(
            "mission.home", f"{given} differs from item 0 (the ardupilot home), {home}"
        )
    return home
