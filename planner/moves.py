"""The lattice a mission is planned on: the paper's node numbering, the eight moves, the move sets.

Nodes sit on a ``rows x cols`` lattice. Node 1 is the start corner (south-east); ids grow westward
along a row, then northward row by row, exactly as in the paper's ``matrix[1,2] = {2,3}``:

.. math::

    \\mathrm{id}(r, c) = r \\cdot \\mathrm{cols} + c + 1

A move changes ``(row, col)`` by one of eight deltas (``N`` is +1 row, ``W`` is +1 col, ``S`` and
``E`` their reverses, and the four diagonals). A move set names the moves a path may make.
The helpers named ``*_nd``, :func:`node_index` and :func:`leaves_lattice` take a lattice of any
number of axes, numbered row-major the same way (:mod:`planner.space.moves` adds altitude layers).

>>> node_rc(4, 4, "node", 6)
(1, 1)
>>> inside(2, 3, "W").tolist()
[[True, True, False], [True, True, False]]
"""

from __future__ import annotations

import math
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


def node_index(shape: tuple[int, ...], field: str, node_id: object) -> tuple[int, ...]:
    """The index over ``shape``'s axes of a 1-based node id, numbered row-major (the last axis
    fastest); :class:`GridError` naming ``field`` when it is no node id of that lattice.

    >>> node_index((2, 3, 4), "node", 13)
    (1, 0, 0)
    """
    if not is_integer(node_id):
        raise GridError(field, f"must be an integer node id, got {node_id!r}")
    total = math.prod(shape)
    if not 1 <= node_id <= total:
        raise GridError(field, f"node {node_id} is not on the {lattice_name(shape)} "
                        f"(ids 1..{total})")
    rest, index = int(node_id) - 1, []
    for size in reversed(shape[1:]):
        rest, i = divmod(rest, size)
        index.append(i)
    return (rest, *reversed(index))


def node_rc(rows: int, cols: int, field: str, node_id: object) -> tuple[int, int]:
    """``(row, col)`` of a 1-based node id of a ``rows x cols`` grid; :class:`GridError` naming
    ``field`` when it is no node id of that grid (:func:`node_index` of the plane)."""
    row, col = node_index((rows, cols), field, node_id)
    return row, col


def lattice_name(shape: tuple[int, ...]) -> str:
    """How messages name a lattice: ``"4 x 4 grid"`` (the plane), ``"2 x 4 x 4 lattice"``."""
    return f"{' x '.join(map(str, shape))} {'grid' if len(shape) == 2 else 'lattice'}"


def off_grid(values: np.ndarray, direction: str) -> list[np.ndarray]:
    """The entries of ``values`` (``(..., rows, cols)``) whose edge in ``direction`` leaves the
    grid, as views: the row and/or the column along the side that the move crosses."""
    return off_lattice(values, DIRECTIONS[direction])


def off_lattice(values: np.ndarray, delta: tuple[int, ...]) -> list[np.ndarray]:
    """:func:`off_grid` over the last ``len(delta)`` axes of ``values``: per axis the move
    crosses, the view of the side it crosses (the last index when it steps up, the first when
    down)."""
    strips = []
    for axis, step in enumerate(delta):
        if step:
            after = (slice(None),) * (len(delta) - 1 - axis)
            strips.append(values[(..., -1 if step > 0 else 0, *after)])
    return strips


def inside(rows: int, cols: int, direction: str) -> np.ndarray:
    """Bool ``(rows, cols)``: the edge leaving the node in ``direction`` stays on the grid."""
    return ~leaves_lattice((rows, cols), DIRECTIONS[direction])


def shifted(values: np.ndarray, drow: int, dcol: int, fill: object) -> np.ndarray:
    """``out[r, c] = values[r + drow, c + dcol]`` over the first two axes, ``fill`` where that
    index is off the grid: what the node one move away holds. A fresh array."""
    return shifted_nd(values, (drow, dcol), fill)


def shifted_nd(values: np.ndarray, delta: tuple[int, ...], fill: object) -> np.ndarray:
    """``out[i] = values[i + delta]`` over the first ``len(delta)`` axes, ``fill`` where that
    index is off the lattice: what the node one move away holds. A fresh array."""
    out = np.full_like(values, fill)
    target: tuple[slice, ...] = ()
    source: tuple[slice, ...] = ()
    for step, size in zip(delta, values.shape, strict=False):  # tuples, not lists to convert
        if step > 0:
            target += (slice(0, size - step),)
            source += (slice(step, None),)
        elif step < 0:
            target += (slice(-step, None),)
            source += (slice(0, size + step),)
        else:
            target += (slice(None),)
            source += (slice(None),)
    out[target] = values[source]
    return out


def leaves_lattice(shape: tuple[int, ...], delta: tuple[int, ...]) -> np.ndarray:
    """Bool ``shape``: the edge leaving the node by ``delta`` leaves the lattice."""
    mask = np.zeros(shape, dtype=bool)
    for strip in off_lattice(mask, delta):
        strip[...] = True
    return mask
