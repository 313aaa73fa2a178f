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

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import sparse
from scipy.sparse import csgraph

from planner.errors import ZoneError
from planner.grid import Grid
from planner.moves import DIRECTIONS, check_moves, node_rc, shifted
from planner.zones import Closure, Zone, ZoneEffect, zone_effect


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
        r, c = node_rc(self.grid.rows, self.grid.cols, "node", node_id)
        for name, closure in self.effect.closures.items():
            rows, cols = closure.rows, closure.cols
            if rows.start <= r < rows.stop and cols.start <= c < cols.stop and \
                    closure.nodes[r - rows.start, c - cols.start]:
                return name
        return None

    def check_endpoints(self, start: int, goal: int) -> None:
        """Raise :class:`ZoneError` naming the zone that closes the start or the goal."""
        for role, node in (("start", start), ("goal", goal)):
            zone = self.closing_zone(node)
            if zone is not None:
                raise ZoneError(zone, f"closes the {role}, node {node} (the margin counts)")

    def sealing_zone(self, start: int, goal: int, moves: str) -> str | None:
        """The zone that alone keeps the goal out of the start's reach, or None (the goal is
        reached, the grid itself keeps it away, or no zone does it alone).

        Every edge leaving what the start reaches is closed, by the grid or by the zones. The
        zones that close some of those are the suspects: each of the first
        :data:`MAX_SUSPECTS` (those closing most first) is tried alone on the grid."""
        original = self.original
        directions = [d for d in check_moves(moves) if d in original.edge_costs]
        goal_rc = node_rc(original.rows, original.cols, "goal", goal)
        grid_open = {d: ~_closed(original, d) for d in directions}
        zoned_open = {d: ~_closed(self.grid, d) for d in directions}
        reach = _reach(original, start, zoned_open)
        if reach[goal_rc]:
            return None
        leaving = {d: reach & ~shifted(reach, *DIRECTIONS[d], fill=True) & grid_open[d]
                   for d in directions}
        suspects = sorted(
            ((sum(int(closes.sum()) for closes in _closing(closure, leaving).values()), name)
             for name, closure in self.effect.closures.items()), reverse=True)
        for count, name in suspects[:MAX_SUSPECTS]:
            if count == 0:
                break
            alone = self.effect.closures[name]
            open_alone = {d: grid_open[d] & ~closed
                          for d, closed in _closing(alone, grid_open).items()}
            if not _reach(original, start, open_alone)[goal_rc]:
                return name
        return None


#: How many zones :meth:`ZonedGrid.sealing_zone` tries alone: each costs one search of the grid.
MAX_SUSPECTS = 8


def apply_zones(grid: Grid, zones: Sequence[Zone], margin_m: float = 0.0,
                max_window_nodes: int | None = None) -> ZonedGrid:
    """``grid`` with the nodes and edges ``zones`` close removed and the weights under cost
    zones multiplied (see :mod:`planner.zones`, also for ``max_window_nodes``); raises
    :class:`ZoneError` for a cost zone naming an objective the grid does not have."""
    for zone in zones:
        for objective in zone.factor:
            if objective not in grid.objectives:
                raise ZoneError(f"{zone.name}.factor.{objective}", "not an objective of the grid; "
                                f"it has {', '.join(grid.objectives)}")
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


def _reach(grid: Grid, start: int, open_edges: dict[str, np.ndarray]) -> np.ndarray:
    """Bool ``(rows, cols)``: the nodes reachable from ``start`` along ``open_edges`` (per
    direction, bool ``(rows, cols)``: the edge leaving each node can be travelled)."""
    n = grid.rows * grid.cols
    sources, targets = [], []
    for direction, open_here in open_edges.items():
        drow, dcol = DIRECTIONS[direction]
        open_from = np.flatnonzero(open_here)
        sources.append(open_from)
        targets.append(open_from + drow * grid.cols + dcol)
    source, target = np.concatenate(sources), np.concatenate(targets)
    graph = sparse.csr_array((np.ones(source.size, dtype=np.int8), (source, target)), shape=(n, n))
    reached = np.zeros(n, dtype=bool)
    reached[csgraph.breadth_first_order(graph, start - 1, return_predecessors=False)] = True
    return reached.reshape(grid.rows, grid.cols)


def _closed(grid: Grid, direction: str) -> np.ndarray:
    """Bool ``(rows, cols)``: the edge leaving each node in ``direction`` cannot be travelled."""
    return np.isinf(grid.travel_costs(direction)[0])


def _closing(closure: Closure, edges: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Per direction, bool ``(rows, cols)``: the ``edges`` marked that ``closure`` closes (the
    edge itself, the node it leaves or the node it leads to)."""
    rows, cols = closure.rows, closure.cols
    closed_nodes = np.zeros(next(iter(edges.values())).shape, dtype=bool)
    closed_nodes[rows, cols] = closure.nodes
    result = {}
    for direction, marked in edges.items():
        closed = closed_nodes | shifted(closed_nodes, *DIRECTIONS[direction], fill=False)
        closed[rows, cols] |= closure.edges[direction]
        result[direction] = marked & closed
    return result
