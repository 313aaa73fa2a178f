"""The voxel lattice: its node numbering, its 26 moves and the move sets a path may use.

Nodes sit on ``layers x rows x cols`` voxels, layer 0 the lowest. Ids extend the paper's
numbering layer by layer, so layer 0 is numbered exactly as the plane is:

.. math::

    \\mathrm{id}(l, r, c) = l \\cdot \\mathrm{rows} \\cdot \\mathrm{cols} + r \\cdot \\mathrm{cols}
    + c + 1

A move changes ``(layer, row, col)`` by one of 26 deltas. The eight moves of the plane come
first, with the plane's names and in the plane's order (so a path that keeps its layer has the
plane's direction codes), then ``U`` (+1 layer) and ``D`` (-1 layer), then each planar move
with a climb or a descent (``NWU``: north-west and up). That order is also the order in which
tied paths are listed.

>>> node_lrc(2, 3, 4, "node", 13)
(1, 0, 0)
>>> DIRECTIONS_3D["NWU"], DIRECTION_ORDER_3D.index("U")
((1, 1, 1), 8)
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

from planner.errors import PlannerError
from planner.moves import DIRECTIONS, leaves_lattice, node_index, shifted_nd

#: ``shifted_nd`` and ``leaves_lattice`` live in :mod:`planner.moves` (any number of axes).
__all__ = [
    "DELTA_TO_DIRECTION_3D",
    "DIRECTIONS_3D",
    "DIRECTION_ORDER_3D",
    "MOVE_SETS_3D",
    "PLANE_MOVES",
    "check_moves_3d",
    "leaves_lattice",
    "node_lrc",
    "shifted_nd",
]

#: Move deltas ``(dlayer, drow, dcol)``, in listing order (module docstring).
DIRECTIONS_3D: Mapping[str, tuple[int, int, int]] = MappingProxyType({
    **{name: (0, drow, dcol) for name, (drow, dcol) in DIRECTIONS.items()},
    "U": (1, 0, 0),
    "D": (-1, 0, 0),
    **{f"{name}{vertical}": (dlayer, drow, dcol)
       for name, (drow, dcol) in DIRECTIONS.items()
       for vertical, dlayer in (("U", 1), ("D", -1))},
})
DIRECTION_ORDER_3D: tuple[str, ...] = tuple(DIRECTIONS_3D)
#: The direction of each delta: which move joins two neighbouring voxels.
DELTA_TO_DIRECTION_3D: Mapping[tuple[int, int, int], str] = MappingProxyType(
    {delta: name for name, delta in DIRECTIONS_3D.items()}
)

#: Move sets by name: the paper's moves plus climbing (monotone), monotone in the plane and free
#: in altitude, the 6 face neighbours, and all 26 neighbours.
MOVE_SETS_3D: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "NWU": ("N", "W", "U"),
    "NWUD": ("N", "W", "U", "D"),
    "6": ("N", "W", "S", "E", "U", "D"),
    "26": DIRECTION_ORDER_3D,
})
#: What each move set is on a lattice of one layer, where no move can change layer: the plane's.
PLANE_MOVES: Mapping[str, str] = MappingProxyType({"NWU": "NW", "NWUD": "NW", "6": "4", "26": "8"})


def check_moves_3d(moves: object) -> tuple[str, ...]:
    """The directions of 3-D move set ``moves``; :class:`PlannerError` naming ``moves`` if
    unknown."""
    if not isinstance(moves, str) or moves not in MOVE_SETS_3D:
        known = ", ".join(repr(name) for name in MOVE_SETS_3D)
        raise PlannerError(
            "moves",
            f"unknown move set {moves!r} for a lattice with layers; expected one of {known}",
        )
    return MOVE_SETS_3D[moves]


def node_lrc(layers: int, rows: int, cols: int, field: str,
             node_id: object) -> tuple[int, int, int]:
    """``(layer, row, col)`` of a 1-based node id of a ``layers x rows x cols`` lattice;
    :class:`GridError` naming ``field`` when it is no node id of that lattice."""
    layer, row, col = node_index((layers, rows, cols), field, node_id)
    return layer, row, col
