"""The planner's exception tree.

Every error the planner raises is a :class:`ValueError`, so a caller that does not care which
input was wrong can catch one type::

    ValueError
     └── PlannerError            bad solver arguments: objective, method, moves, start, goal, caps
          ├── GridError          bad grid, weights or blocked nodes
          ├── UnreachableError   no path from start to goal with the chosen moves
          ├── TooManyPathsError  the permutation method would examine more paths than allowed
          ├── CurveError         bad curve or waypoint input (the curve modules)
          └── ZoneError          a bad zone, or one that closes the start, the goal or every path

Every error carries ``field``, the input it is about, named as in the request JSON the service
accepts (``weights.edges[3].cost.time``), and ``reason``, why it is wrong (``must be finite and
>= 0, got nan``); its message is ``"<field>: <reason>"``. Callers (the service) read the
attributes, never the message.

>>> error = GridError("grid.rows", "must be an integer >= 1, got 0")
>>> error.field, error.reason
('grid.rows', 'must be an integer >= 1, got 0')
>>> str(error)
'grid.rows: must be an integer >= 1, got 0'
"""

from __future__ import annotations

import copyreg


class PlannerError(ValueError):
    """Base of every planner error: ``field`` is the request field at fault, ``reason`` says
    why; the message is ``"<field>: <reason>"``."""

    def __init__(self, field: str, reason: str) -> None:
        super().__init__(f"{field}: {reason}")
        self.field = field
        self.reason = reason

    def __reduce__(self) -> tuple:
        # Pickled with its attributes, rebuilt without calling the constructor (whose
        # arguments vary by subclass): the service re-raises errors of its worker processes.
        return copyreg.__newobj__, (type(self), *self.args), self.__dict__


class GridError(PlannerError):
    """The grid, its weights or its blocked nodes are invalid."""


class UnreachableError(PlannerError):
    """The goal cannot be reached from the start with the chosen move set."""


class TooManyPathsError(PlannerError):
    """The permutation method would examine more complete paths than the configured limit.

    ``count`` is the exact number of paths it would examine and ``limit`` the configured cap.
    """

    def __init__(self, field: str, reason: str, *, count: int, limit: int) -> None:
        super().__init__(field, reason)
        self.count = count
        self.limit = limit


class CurveError(PlannerError):
    """A curve, curvature or waypoint input is invalid (``field`` e.g. ``"waypoints.count"``)."""


class ZoneError(PlannerError):
    """A zone is invalid, or it closes the start, the goal or every path (``field`` names the
    zone, e.g. ``"zones[2]"``)."""
