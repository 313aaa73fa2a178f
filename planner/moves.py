"""The lattice a mission is planned on: the paper's node numbering, the eight moves, the move sets.

Nodes sit on a ``rows x cols`` lattice. Node 1 is the start corner (south-east); ids grow westward
along a row, then northward row by row, exactly as in the paper's ``matrix[1,2] = {2,3}``:

.. math::

    \\mathrm{id}(r, c) = r \\cdot \\mathrm{cols} + c + 1

A move changes ``(row, col)`` by one of eight deltas (``N`` is +1 row, ``W`` is +1 col, ``S`` and
``E`` their reverses, and the four diagonals). A move set names the moves a path may make.

>>> node_rc(4, 4, "node", 6)
(1, 1)
>>> inside(2, 3, "W").tolist()
[[True, True, False], [True, True, False]]
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

import numpy as np

from planner.checks import is_integer
from planner.errors import GridError, PlannerError

#: Move deltas ``(drow, dcol)``. This order is also the order in which tied paths are listed:
#: paths compare move by move, ``N < W < S < E < NW < NE < SW < SE``.
DIRECTIONS: Mapping[str, tuple[int, int]] = MappingProxyType({
    "N": (1, 0), "W": (0, 1), "S": (-1, 0), "E": (0, -1),
    "NW": (1, 1), "NE": (1, -1), "SW": (-1, 1), "SE": (-1, -1),
})
DIRECTION_ORDER: tuple[str, ...] = tuple(DIRECTIONS)
#: The direction of each delta: which move joins two neighbouring nodes.
DELTA_TO_DIRECTION: Mapping[tuple[int, int], str] = MappingProxyType(
    {delta: name for name, delta in DIRECTIONS.items()}
)

#: Move sets by name: the paper's monotone moves, the 4-neighbourhood and the 8-neighbourhood.
MOVE_SETS: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "NW": ("N", "W"),
    "4": ("N", "W", "S", "E"),
    "8": DIRECTION_ORDER,
})


def check_moves(moves: object) -> tuple[str, ...]:
    """The directions of move set ``moves``; :class:`PlannerError` naming ``moves`` if unknown."""
    if not isinstance(moves, str) or moves not in MOVE_SETS:
        known = ", ".join(repr(name) for name in MOVE_SETS)
        raise PlannerError("moves", f"unknown move set {moves!r}; expected one of {known}")
    return MOVE_SETS[moves]


def node_rc(rows: int, cols: int, field: str, node_id: object) -> tuple[int, int]:
    """``(row, col)`` of a 1-based node id of a ``rows x cols`` grid; :class:`GridError` naming
    ``field`` when it is no node id of that grid."""
    if not is_integer(node_id):
        raise GridError(field, f"must be an integer node id, got {node_id!r}")
    if not 1 <= node_id <= rows * cols:
        raise GridError(
            field, f"node {node_id} is not on the {rows} x {cols} grid (ids 1..{rows * cols})"
        )
    return divmod(int(node_id) - 1, cols)


def off_grid(values: np.ndarray, direction: str) -> list[np.ndarray]:
    """The entries of ``values`` (``(..., rows, cols)``) whose edge in ``direction`` leaves the
    grid, as views: the row and/or the column along the side that the move crosses."""
    drow, dcol = DIRECTIONS[direction]
    strips = []
    if drow:
        strips.append(values[..., -1 if drow > 0 else 0, :])
    if dcol:
        strips.append(values[..., :, -1 if dcol > 0 else 0])
    return strips


def inside(rows: int, cols: int, direction: str) -> np.ndarray:
    """Bool ``(rows, cols)``: the edge leaving the node in ``direction`` stays on the grid."""
    mask = np.ones((rows, cols), dtype=bool)
    for strip in off_grid(mask, direction):
        strip[...] = False
    return mask


def shifted(values: np.ndarray, drow: int, dcol: int, fill: object) -> np.ndarray:
    """``out[r, c] = values[r + drow, c + dcol]`` over the first two axes, ``fill`` where that
    index is off the grid: what the node one move away holds. A fresh array."""
    rows, cols = values.shape[:2]
    out = np.full_like(values, fill)
    out[max(0, -drow):rows - max(0, drow), max(0, -dcol):cols - max(0, dcol)] = (
        values[max(0, drow):rows + min(0, drow), max(0, dcol):cols + min(0, dcol)]
    )
    return out
