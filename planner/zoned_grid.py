"""A grid with its zones applied: the nodes and edges they close taken out, the weights under
cost zones multiplied; and, when a plan fails for them, which zone is to blame.

>>> import shapely
>>> from planner.grid import Grid
>>> from planner.zones import Zone
>>> grid = Grid.random(4, 4, ("distance",), seed=1)
>>> wall = Zone("zones[0]", "exclusion", shapely.box(-3.5, 1.2, 0.5, 1.8))
>>> zoned = apply_zones(grid, [wall])
>>> zoned.grid.blocked.sum(), zoned.closing_zone(5)
(np.int64(0), None)
>>> zoned.sealing_zone(1, 16, "NW")
'zones[0]'
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from typing import Protocol

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph

from planner.errors import ZoneError
from planner.grid import Grid
from planner.moves import DIRECTIONS, check_moves, node_index, node_rc, shifted_nd
from planner.zones import Closure, Zone, ZoneEffect, check_factors, zone_effect

#: Moves by name, as the step along each axis of a lattice: ``(drow, dcol)`` on the plane,
#: ``(dlayer, drow, dcol)`` on the voxel lattice.
Deltas = Mapping[str, tuple[int, ...]]


@dataclass(frozen=True)
class ZonedGrid:
    """``grid``: ``original`` with what ``zones`` do to it (their ``effect``) applied (see
    :func:`apply_zones`)."""

    original: Grid
    grid: Grid
    zones: tuple[Zone, ...]
    effect: ZoneEffect

    def closing_zone(self, node_id: int) -> str | None:
        """The first zone that closes node ``node_id``, or None."""
        return first_closing(self.effect.closures.items(),
                             *node_rc(self.grid.rows, self.grid.cols, "node", node_id))

    def check_endpoints(self, start: int, goal: int) -> None:
        """Raise :class:`ZoneError` naming the zone that closes the start or the goal."""
        check_zoned_endpoints(self.closing_zone, start, goal, "the margin counts")

    def sealing_zone(self, start: int, goal: int, moves: str) -> str | None:
        """The zone that alone keeps the goal out of the start's reach, or None (the goal is
        reached, the grid itself keeps it away, or no zone does it alone): see
        :func:`find_sealing_zone`."""
        original = self.original
        deltas = {d: DIRECTIONS[d] for d in check_moves(moves) if d in original.edge_costs}
        closing = {name: partial(_closing_alone, closure, original.shape, deltas)
                   for name, closure in self.effect.closures.items()}
        return find_sealing_zone(original, self.grid, start, goal, deltas, closing)


#: How many zones :func:`find_sealing_zone` tries alone: each costs one search of the grid.
MAX_SUSPECTS = 8


class Lattice(Protocol):
    """What :func:`find_sealing_zone` reads of a grid or a voxel lattice."""

    @property
    def shape(self) -> tuple[int, ...]: ...

    def travel_costs(self, direction: str) -> np.ndarray: ...


def first_closing(closures: Iterable[tuple[str, Closure]], row: int, col: int) -> str | None:
    """The name of the first of ``closures`` (name, closure) that closes node ``(row, col)`` of
    the plane, or None."""
    return next((name for name, closure in closures if closure.closes_node(row, col)), None)


def check_zoned_endpoints(closing_zone: Callable[[int], str | None], start: int, goal: int,
                          counts: str) -> None:
    """Raise :class:`ZoneError` naming the zone that closes the start or the goal, by
    ``closing_zone`` (node id -> zone name or None); ``counts`` says what of the margin does."""
    for role, node in (("start", start), ("goal", goal)):
        zone = closing_zone(node)
        if zone is not None:
            raise ZoneError(zone, f"closes the {role}, node {node} ({counts})")


def find_sealing_zone(original: Lattice, zoned: Lattice, start: int, goal: int,
                      deltas: Deltas, closing: Mapping[str, Callable[[], Mapping[str, np.ndarray]]]
                      ) -> str | None:
    """The zone that alone keeps the goal out of the start's reach on ``zoned`` (``original``
    with the zones applied), moving by ``deltas``, or None (the goal is reached, ``original``
    itself keeps it away, or no zone does it alone). ``closing[name]()`` gives, per direction of
    ``deltas``, the edges that zone closes alone (bool ``original.shape``: the edge itself, the
    node it leaves or the node it leads to, see :func:`closes_alone`).

    Every edge leaving what the start reaches is closed, by the grid or by the zones. The
    zones that close some of those are the suspects: each of the first :data:`MAX_SUSPECTS`
    (those closing most first) is tried alone on ``original``. A zone's edges are built once to
    count them and again to try it, so that no more than one zone's are held at a time."""
    shape = original.shape
    goal_at = node_index(shape, "goal", goal)
    grid_open = open_edges(original, deltas)
    reached = reachable(shape, start, open_edges(zoned, deltas), deltas)
    if reached[goal_at]:
        return None
    leaving = {d: reached & ~shifted_nd(reached, delta, fill=True) & grid_open[d]
               for d, delta in deltas.items()}
    suspects = sorted(((_count(leaving, closes()), name) for name, closes in closing.items()),
                      reverse=True)
    for count, name in suspects[:MAX_SUSPECTS]:
        if count == 0:
            break
        closed = closing[name]()
        open_alone = {d: grid_open[d] & ~closed[d] for d in deltas}
        if not reachable(shape, start, open_alone, deltas)[goal_at]:
            return name
    return None


def _count(edges: Mapping[str, np.ndarray], closed: Mapping[str, np.ndarray]) -> int:
    return sum(int((marked & closed[d]).sum()) for d, marked in edges.items())


def open_edges(grid: Lattice, directions: Iterable[str]) -> dict[str, np.ndarray]:
    """Per direction, bool ``grid.shape``: the edge leaving each node can be travelled."""
    return {d: ~np.isinf(grid.travel_costs(d)[0]) for d in directions}


def closes_alone(nodes: np.ndarray, edges: Mapping[str, np.ndarray],
                 deltas: Deltas) -> dict[str, np.ndarray]:
    """Per direction of ``deltas``, bool ``nodes.shape``: the edges closed by what one zone
    closes, ``nodes`` and ``edges[d]`` (the edge itself, the node it leaves or the node it
    leads to)."""
    return {d: edges[d] | nodes | shifted_nd(nodes, delta, fill=False)
            for d, delta in deltas.items()}


def reachable(shape: tuple[int, ...], start: int, open_here: Mapping[str, np.ndarray],
              deltas: Deltas) -> np.ndarray:
    """Bool ``shape``: the nodes reachable from node ``start`` (1-based, row-major) along
    ``open_here`` (per direction, bool ``shape``: the edge leaving each node by ``deltas[d]``
    can be travelled; none leaves the lattice), on a lattice of any number of axes."""
    n = math.prod(shape)
    strides = np.cumprod((1, *shape[:0:-1]))[::-1]  # row-major: the last axis fastest
    sources, targets = [np.zeros(0, dtype=np.int64)], [np.zeros(0, dtype=np.int64)]
    for direction, travelled in open_here.items():
        open_from = np.flatnonzero(travelled)
        sources.append(open_from)
        targets.append(open_from + int(np.dot(deltas[direction], strides)))
    source, target = np.concatenate(sources), np.concatenate(targets)
    graph = sparse.csr_array((np.ones(source.size, dtype=np.int8), (source, target)), shape=(n, n))
    reached = np.zeros(n, dtype=bool)
    reached[csgraph.breadth_first_order(graph, start - 1, return_predecessors=False)] = True
    return reached.reshape(shape)


def apply_zones(grid: Grid, zones: Sequence[Zone], margin_m: float = 0.0,
                max_window_nodes: int | None = None) -> ZonedGrid:
    """``grid`` with the nodes and edges ``zones`` close removed and the weights under cost
    zones multiplied (see :mod:`planner.zones`, also for ``max_window_nodes``); raises
    :class:`ZoneError` for a cost zone naming an objective the grid does not have."""
    check_factors(zones, grid.objectives)
    directions = {d: DIRECTIONS[d] for d in grid.edge_costs}
    effect = zone_effect(grid.rows, grid.cols, grid.cell_size_m, directions, zones, margin_m,
                         max_window_nodes)
    costs = {}
    for direction, original in grid.edge_costs.items():
        array = original.copy()
        for objective, factor in effect.cost_factors.get(direction, {}).items():
            array[grid.objectives.index(objective)] *= factor
        if np.isinf(array).any():
            raise ZoneError("zones", "the cost factors multiply weights beyond the largest float")
        array[:, effect.closed_edges[direction]] = np.nan
        costs[direction] = array
    zoned = Grid(grid.rows, grid.cols, grid.objectives, costs,
                 grid.blocked | effect.closed_nodes, grid.cell_size_m)
    return ZonedGrid(grid, zoned, tuple(zones), effect)


def _closing_alone(closure: Closure, shape: tuple[int, int],
                   deltas: Deltas) -> dict[str, np.ndarray]:
    """Per direction of ``deltas``, bool ``shape``: the edges ``closure`` closes alone."""
    return closes_alone(*closure.spread(shape), deltas)
