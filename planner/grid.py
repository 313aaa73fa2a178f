"""The grid a mission is planned on: nodes, the paper's numbering, and multi-objective edge weights.

Nodes sit on a ``rows x cols`` lattice. Node 1 is the start corner (south-east); ids grow westward
along a row, then northward row by row, exactly as in the paper's ``matrix[1,2] = {2,3}``:

.. math::

    \\mathrm{id}(r, c) = r \\cdot \\mathrm{cols} + c + 1

A move changes ``(row, col)`` by one of eight deltas (``N`` is +1 row, ``W`` is +1 col, ``S`` and
``E`` their reverses, and the four diagonals). Every edge carries one non-negative finite value
per named objective (``distance``, ``time``, or any the user brings); an edge that was never given
does not exist and cannot be travelled. Blocked nodes can be neither entered nor left.

Storage: ``edge_costs[direction]`` is a float64 array of shape ``(n_objectives, rows, cols)`` whose
``[k, r, c]`` entry is objective ``k`` of the edge *leaving* node ``(r, c)`` in that direction,
NaN where there is no such edge (in particular where it would leave the grid). Directions without
a single edge are simply absent from the mapping.

All validation happens in the constructors, with messages naming the field of the request JSON
(``weights.edges[3].cost.time: must be finite and >= 0, got nan``); the solvers trust a Grid.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from planner.errors import GridError, PlannerError

#: Move deltas ``(drow, dcol)``. This order is also the order in which tied paths are listed:
#: paths compare move by move, ``N < W < S < E < NW < NE < SW < SE``.
DIRECTIONS: Mapping[str, tuple[int, int]] = MappingProxyType({
    "N": (1, 0), "W": (0, 1), "S": (-1, 0), "E": (0, -1),
    "NW": (1, 1), "NE": (1, -1), "SW": (-1, 1), "SE": (-1, -1),
})
DIRECTION_ORDER: tuple[str, ...] = tuple(DIRECTIONS)
_DELTA_TO_DIRECTION = {delta: name for name, delta in DIRECTIONS.items()}

#: Move sets by name: the paper's monotone moves, the 4-neighbourhood and the 8-neighbourhood.
MOVE_SETS: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "NW": ("N", "W"),
    "4": ("N", "W", "S", "E"),
    "8": DIRECTION_ORDER,
})

#: Objective names the solver gives a meaning of its own, so a weight may not use them.
RESERVED_OBJECTIVES = ("combined", "pareto")


def check_moves(moves: object) -> tuple[str, ...]:
    """The directions of move set ``moves``; :class:`PlannerError` naming ``moves`` if unknown."""
    if not isinstance(moves, str) or moves not in MOVE_SETS:
        known = ", ".join(repr(name) for name in MOVE_SETS)
        raise PlannerError("moves", f"unknown move set {moves!r}; expected one of {known}")
    return MOVE_SETS[moves]


def _is_integer(value: object) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _is_number(value: object) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _check_count(name: str, value: object) -> int:
    if not _is_integer(value) or value < 1:
        raise GridError(name, f"must be an integer >= 1, got {value!r}")
    return int(value)


def _check_cell_size(value: object) -> float:
    if not _is_number(value) or not math.isfinite(value) or value <= 0:
        raise GridError("grid.cell_size_m", f"must be finite and > 0, got {value!r}")
    return float(value)


def _check_objective_name(where: str, name: object) -> str:
    if not isinstance(name, str) or not name:
        raise GridError(where, f"objective names must be non-empty strings, got {name!r}")
    if name in RESERVED_OBJECTIVES:
        raise GridError(
            f"{where}.{name}", f"{name!r} is reserved (objective='combined' sums every objective, "
            "objective='pareto' asks for the front); rename the objective"
        )
    return name


def _check_weight(where: str, value: object) -> float:
    if not _is_number(value):
        raise GridError(where, f"must be a number, got {value!r}")
    if not math.isfinite(value) or value < 0:
        raise GridError(where, f"must be finite and >= 0, got {value}")
    return float(value)


def shifted(values: np.ndarray, drow: int, dcol: int, fill: object) -> np.ndarray:
    """``out[r, c] = values[r + drow, c + dcol]`` over the first two axes, ``fill`` where that
    index is off the grid: what the node one move away holds. A fresh array."""
    rows, cols = values.shape[:2]
    out = np.full_like(values, fill)
    out[max(0, -drow):rows - max(0, drow), max(0, -dcol):cols - max(0, dcol)] = (
        values[max(0, drow):rows + min(0, drow), max(0, dcol):cols + min(0, dcol)]
    )
    return out


def _inside(rows: int, cols: int, direction: str) -> np.ndarray:
    """Bool ``(rows, cols)``: the edge leaving the node in ``direction`` stays on the grid."""
    drow, dcol = DIRECTIONS[direction]
    r = np.arange(rows)[:, None] + drow
    c = np.arange(cols)[None, :] + dcol
    return (r >= 0) & (r < rows) & (c >= 0) & (c < cols)


@dataclass(frozen=True, eq=False, repr=False)
class Grid:
    """A rows x cols lattice with named, non-negative edge weights (see the module docstring).

    Build one with :meth:`from_edges` (the paper's matrix form), :meth:`from_arrays` (one
    ``(rows, cols)`` array per objective and direction) or :meth:`random` (seeded integer weights,
    as the paper drew them). The arrays are copies, read-only; equality is identity.
    """

    rows: int
    cols: int
    objectives: tuple[str, ...]
    edge_costs: Mapping[str, np.ndarray]
    blocked: np.ndarray
    cell_size_m: float = 1.0

    def __post_init__(self) -> None:
        rows = _check_count("grid.rows", self.rows)
        cols = _check_count("grid.cols", self.cols)
        cell = _check_cell_size(self.cell_size_m)
        objectives = tuple(self.objectives)
        if not objectives:
            raise GridError("objectives", "must name at least one objective")
        for name in objectives:
            _check_objective_name("objectives", name)
        if len(set(objectives)) != len(objectives):
            raise GridError("objectives", f"names must be unique, got {objectives!r}")
        blocked = np.array(self.blocked, dtype=bool)
        if blocked.shape != (rows, cols):
            raise GridError(
                "blocked", f"shape {blocked.shape} does not match the grid {(rows, cols)}"
            )
        costs: dict[str, np.ndarray] = {}
        for direction in DIRECTION_ORDER:  # canonical order, whatever order the caller used
            if direction not in self.edge_costs:
                continue
            array = np.array(self.edge_costs[direction], dtype=np.float64)
            where = f"edge_costs.{direction}"
            if array.shape != (len(objectives), rows, cols):
                raise GridError(
                    where, f"shape {array.shape} must be (n_objectives, rows, cols) = "
                    f"{(len(objectives), rows, cols)}"
                )
            absent = np.isnan(array)
            if np.any(absent != absent[0]):
                raise GridError(where, "an edge must be absent (NaN) in every objective or none")
            if np.any(np.isinf(array) | (array < 0)):
                raise GridError(where, "weights must be finite and >= 0 (NaN = no edge)")
            if not np.all(absent[:, ~_inside(rows, cols, direction)]):
                raise GridError(where, "edges leaving the grid must be NaN")
            costs[direction] = array
        unknown = set(self.edge_costs) - set(DIRECTION_ORDER)
        if unknown:
            raise GridError("edge_costs", f"unknown directions {sorted(unknown)}")
        self._freeze(rows, cols, objectives, costs, blocked, cell)

    @classmethod
    def _trusted(cls, rows: int, cols: int, objectives: tuple[str, ...],
                 costs: Mapping[str, np.ndarray], blocked: np.ndarray, cell_size_m: float) -> Grid:
        """A grid from fresh arrays that one of the constructors below built and validated
        itself: taken as they are, without the copies and the checks of ``__post_init__`` (every
        one of which those constructors already guarantee), which cost more than building a
        small grid."""
        grid = object.__new__(cls)
        grid._freeze(rows, cols, objectives, costs, blocked, cell_size_m)
        return grid

    def _freeze(self, rows: int, cols: int, objectives: tuple[str, ...],
                costs: Mapping[str, np.ndarray], blocked: np.ndarray, cell_size_m: float) -> None:
        """Set the fields from validated values: the arrays read-only, the directions in
        canonical order whatever order they were built in."""
        canonical = {d: costs[d] for d in DIRECTION_ORDER if d in costs}
        for array in (*canonical.values(), blocked):
            array.setflags(write=False)
        object.__setattr__(self, "rows", rows)
        object.__setattr__(self, "cols", cols)
        object.__setattr__(self, "cell_size_m", cell_size_m)
        object.__setattr__(self, "objectives", objectives)
        object.__setattr__(self, "blocked", blocked)
        object.__setattr__(self, "edge_costs", MappingProxyType(canonical))

    @cached_property
    def _closed(self) -> Mapping[str, np.ndarray]:
        """Per direction, bool ``(rows, cols)``: the edge does not exist or touches a blocked
        node. Derived once, when a solver first asks (the grid is immutable)."""
        closed: dict[str, np.ndarray] = {}
        any_blocked = bool(self.blocked.any())
        for direction, costs in self.edge_costs.items():
            # An edge leaving the grid is absent (NaN), so with nothing blocked absence is all.
            closed_here = np.isnan(costs[0])
            if any_blocked:
                closed_here |= self.blocked
                closed_here |= shifted(self.blocked, *DIRECTIONS[direction], fill=True)
            closed_here.setflags(write=False)
            closed[direction] = closed_here
        return MappingProxyType(closed)

    @cached_property
    def _flat_costs(self) -> tuple[memoryview | None, ...]:
        """Per direction code (index into :data:`DIRECTION_ORDER`): the edge weights as one flat
        memoryview, objective ``k`` of the edge leaving node ``u = r * cols + c`` at
        ``k * rows * cols + u`` (``None`` for a direction without edges). Its items are Python
        floats, the same doubles, read without numpy's per-item overhead: what path
        totals of a few moves read (see :func:`planner.paths.make_path`)."""
        return tuple(
            memoryview(self.edge_costs[d].reshape(-1)) if d in self.edge_costs else None
            for d in DIRECTION_ORDER
        )

    # ----------------------------------------------------------------- constructors

    @classmethod
    def from_edges(
        cls,
        rows: int,
        cols: int,
        edges: Iterable[tuple[int, int, Mapping[str, float]]]
        | Mapping[tuple[int, int], Mapping[str, float]],
        *,
        blocked: Iterable[int] = (),
        cell_size_m: float = 1.0,
    ) -> Grid:
        """A grid from the paper's matrix form: ``edges[(1, 2)] = {"distance": 2, "time": 3}``.

        ``edges`` is a mapping ``(from_id, to_id) -> costs`` or an iterable of
        ``(from_id, to_id, costs)``; ids are 1-based. Every edge joins a node to one of its eight
        neighbours and carries every objective that any edge carries. Edges not listed do not
        exist. Raises :class:`GridError` naming ``weights.edges[i]...`` for the first bad edge.
        """
        rows = _check_count("grid.rows", rows)
        cols = _check_count("grid.cols", cols)
        cell = _check_cell_size(cell_size_m)
        items = cls._edge_items(edges)
        names: dict[str, None] = {}  # objective names in order of first appearance
        for _, _, cost in items:
            if isinstance(cost, Mapping):
                names.update(dict.fromkeys(cost))
        objectives = tuple(names)
        index = {name: k for k, name in enumerate(objectives)}
        # Per direction: flat indices into its (n_objectives, rows, cols) array, and the weights.
        slots: dict[str, tuple[list[int], list[float]]] = {}
        seen: dict[tuple[int, int], int] = {}
        for i, (source, target, cost) in enumerate(items):
            direction, r1, c1, weights = cls._checked_edge(rows, cols, objectives, seen, i,
                                                           source, target, cost)
            seen[source, target] = i
            positions, values = slots.setdefault(direction, ([], []))
            node = r1 * cols + c1
            positions.extend(index[name] * rows * cols + node for name in cost)
            values.extend(weights)
        mask = cls._blocked_mask(rows, cols, blocked)
        if not objectives:  # every cost was empty: __post_init__ names the error
            return cls(rows, cols, objectives, {}, mask, cell)
        costs: dict[str, np.ndarray] = {}
        for direction, (positions, values) in slots.items():
            costs[direction] = np.full((len(objectives), rows, cols), np.nan)
            costs[direction].put(positions, values)
        return cls._trusted(rows, cols, objectives, costs, mask, cell)

    @classmethod
    def from_arrays(
        cls,
        rows: int,
        cols: int,
        arrays: Mapping[str, Mapping[str, ArrayLike]],
        *,
        blocked: Iterable[int] = (),
        cell_size_m: float = 1.0,
    ) -> Grid:
        """A grid from ``arrays[objective][direction]``, each of shape ``(rows, cols)``.

        Entry ``[r][c]`` is the cost of leaving node ``(r, c)`` in that direction; entries whose
        edge would leave the grid are ignored (they may be anything, including None or NaN). Every
        objective must give the same directions; every other entry must be finite and >= 0.
        Raises :class:`GridError` naming e.g. ``weights.arrays.time.N[2][3]``.
        """
        rows = _check_count("grid.rows", rows)
        cols = _check_count("grid.cols", cols)
        cell = _check_cell_size(cell_size_m)
        if not isinstance(arrays, Mapping) or not arrays:
            raise GridError(
                "weights.arrays", "must map at least one objective name to its directions"
            )
        objectives = tuple(_check_objective_name("weights.arrays", name) for name in arrays)
        first = objectives[0]
        expected: list[str] | None = None
        costs: dict[str, np.ndarray] = {}
        for k, name in enumerate(objectives):
            per_direction = arrays[name]
            where = f"weights.arrays.{name}"
            if not isinstance(per_direction, Mapping) or not per_direction:
                raise GridError(where, "must map direction names to (rows, cols) arrays")
            for direction in per_direction:
                if direction not in DIRECTIONS:
                    known = ", ".join(DIRECTION_ORDER)
                    raise GridError(
                        f"{where}.{direction}", f"unknown direction; expected one of {known}"
                    )
            given = [d for d in DIRECTION_ORDER if d in per_direction]
            if expected is None:
                expected = given
            elif given != expected:
                raise GridError(
                    where, f"gives directions {', '.join(given)} but weights.arrays.{first} "
                    f"gives {', '.join(expected)} (every objective must give the same directions)"
                )
            for direction in given:
                values = cls._direction_array(f"{where}.{direction}", rows, cols, direction,
                                              per_direction[direction])
                if direction not in costs:
                    costs[direction] = np.full((len(objectives), rows, cols), np.nan)
                costs[direction][k] = values
        return cls(rows, cols, objectives, costs, cls._blocked_mask(rows, cols, blocked), cell)

    @classmethod
    def random(
        cls,
        rows: int,
        cols: int,
        objectives: Sequence[str] = ("distance", "time"),
        *,
        low: int = 1,
        high: int = 9,
        seed: int = 0,
        moves: str = "NW",
        blocked: Iterable[int] = (),
        cell_size_m: float = 1.0,
    ) -> Grid:
        """Seeded integer weights drawn uniformly from ``[low, high]`` for every edge of ``moves``.

        This is how the paper built its 4 x 4 example. The draw is one call to
        ``numpy.random.default_rng(seed).integers`` of shape
        ``(n_directions, n_objectives, rows, cols)``, so a seed always gives the same grid.
        """
        rows = _check_count("grid.rows", rows)
        cols = _check_count("grid.cols", cols)
        cell = _check_cell_size(cell_size_m)
        if not _is_integer(low) or low < 0:
            raise GridError("weights.random.low", f"must be an integer >= 0, got {low!r}")
        if not _is_integer(high) or high < low:
            raise GridError(
                "weights.random.high", "must be an integer >= weights.random.low "
                f"({low}), got {high!r}"
            )
        if not _is_integer(seed):
            raise GridError("weights.random.seed", f"must be an integer, got {seed!r}")
        if isinstance(objectives, str) or not isinstance(objectives, Sequence) or not objectives:
            raise GridError(
                "weights.random.objectives",
                f"must be a non-empty list of names, got {objectives!r}",
            )
        names: list[str] = []
        for i, name in enumerate(objectives):
            _check_objective_name(f"weights.random.objectives[{i}]", name)
            if name in names:
                raise GridError(f"weights.random.objectives[{i}]", f"duplicate objective {name!r}")
            names.append(name)
        directions = check_moves(moves)
        rng = np.random.default_rng(seed)
        draw = rng.integers(low, high, size=(len(directions), len(names), rows, cols),
                            endpoint=True).astype(np.float64)
        costs = {}
        for d, direction in enumerate(directions):
            costs[direction] = np.where(_inside(rows, cols, direction), draw[d], np.nan)
        return cls._trusted(rows, cols, tuple(names), costs,
                            cls._blocked_mask(rows, cols, blocked), cell)

    # ----------------------------------------------------------------- node numbering

    @property
    def n_nodes(self) -> int:
        return self.rows * self.cols

    def node_id(self, row: int, col: int) -> int:
        """The paper's 1-based id of node ``(row, col)``: ``row * cols + col + 1``."""
        if not (0 <= row < self.rows and 0 <= col < self.cols):
            raise GridError("node", f"(row {row}, col {col}) is not on the {self._size} grid")
        return int(row) * self.cols + int(col) + 1

    def node_rc(self, node_id: int) -> tuple[int, int]:
        """``(row, col)`` of a 1-based node id."""
        return self._rc_of(self.rows, self.cols, "node", node_id)

    def positions(self, nodes: Sequence[int]) -> np.ndarray:
        """Float64 ``(n, 2)``: metres ``(east, north)`` of each node from node 1.

        .. math::

            \\mathrm{east} = -c \\cdot s, \\qquad \\mathrm{north} = r \\cdot s,
            \\qquad s = \\mathrm{cell\\_size\\_m}
        """
        ids = np.asarray(nodes, dtype=np.int64).reshape(-1)
        if ids.size and (ids.min() < 1 or ids.max() > self.n_nodes):
            bad = ids[(ids < 1) | (ids > self.n_nodes)][0]
            raise GridError("nodes", f"node {bad} is not on the {self._size} grid {self._ids}")
        row, col = np.divmod(ids - 1, self.cols)
        return np.column_stack([-col * self.cell_size_m, row * self.cell_size_m]).astype(np.float64)

    def edge_cost(self, from_id: int, to_id: int) -> dict[str, float]:
        """The weights of the edge ``from_id -> to_id``, one per objective (blocking ignored)."""
        r1, c1 = self._rc_of(self.rows, self.cols, "from", from_id)
        r2, c2 = self._rc_of(self.rows, self.cols, "to", to_id)
        direction = _DELTA_TO_DIRECTION.get((r2 - r1, c2 - c1))
        costs = self.edge_costs.get(direction) if direction else None
        if costs is None or np.isnan(costs[0, r1, c1]):
            raise GridError("edge", f"there is no edge {from_id} -> {to_id} on this grid")
        return {name: float(costs[k, r1, c1]) for k, name in enumerate(self.objectives)}

    @staticmethod
    def directions(moves: str) -> tuple[str, ...]:
        """The direction names of move set ``moves`` (``"NW"``, ``"4"`` or ``"8"``)."""
        return check_moves(moves)

    # ----------------------------------------------------------------- what solvers read

    def travel_costs(self, direction: str, rows: slice = slice(None),
                     cols: slice = slice(None)) -> np.ndarray:
        """Float64 ``(n_objectives, r, c)`` over the ``[rows, cols]`` window: the weights of the
        edges leaving each node in ``direction``, ``inf`` where the edge cannot be travelled (it
        does not exist, leaves the grid, or touches a blocked node). A fresh array."""
        costs = self.edge_costs.get(direction)
        if costs is None:
            return np.full((len(self.objectives), *self._window(rows, cols)), np.inf)
        out = costs[:, rows, cols].copy()
        np.copyto(out, np.inf, where=self._closed[direction][rows, cols])
        return out

    def scalar_costs(self, direction: str, weights: np.ndarray, rows: slice = slice(None),
                     cols: slice = slice(None)) -> np.ndarray:
        """Float64 ``(r, c)``: :math:`\\sum_k w_k c_k` of the edges leaving each node of the
        window in ``direction``; ``inf`` where the edge cannot be travelled. A fresh array.

        ``weights`` is float64 ``(n_objectives,)``, finite, >= 0. A single objective with weight 1
        is copied, not multiplied, so its sums stay exactly those of the user's numbers.
        """
        costs = self.edge_costs.get(direction)
        if costs is None:
            return np.full(self._window(rows, cols), np.inf)
        listed = weights.tolist()  # a few Python floats: cheaper to inspect than the array
        nonzero = [k for k, weight in enumerate(listed) if weight]
        if len(nonzero) == 1 and listed[nonzero[0]] == 1.0:
            out = costs[nonzero[0], rows, cols].copy()
        elif all(weight == 1.0 for weight in listed):  # combined: plain sums, no multiplications
            out = costs[:, rows, cols].sum(axis=0)
        else:
            out = np.tensordot(weights, costs[:, rows, cols], axes=1)
        np.copyto(out, np.inf, where=self._closed[direction][rows, cols])
        return out

    def is_blocked(self, node_id: int) -> bool:
        row, col = self.node_rc(node_id)
        return bool(self.blocked[row, col])

    # ----------------------------------------------------------------- helpers

    def _window(self, rows: slice, cols: slice) -> tuple[int, int]:
        return len(range(*rows.indices(self.rows))), len(range(*cols.indices(self.cols)))

    @property
    def _size(self) -> str:
        return f"{self.rows} x {self.cols}"

    @property
    def _ids(self) -> str:
        return f"(ids 1..{self.n_nodes})"

    def __repr__(self) -> str:
        return (
            f"Grid(rows={self.rows}, cols={self.cols}, objectives={self.objectives!r}, "
            f"directions={tuple(self.edge_costs)!r}, blocked={int(self.blocked.sum())} nodes, "
            f"cell_size_m={self.cell_size_m})"
        )

    @staticmethod
    def _rc_of(rows: int, cols: int, where: str, node_id: object) -> tuple[int, int]:
        if type(node_id) is int and 0 < node_id <= rows * cols:  # the common case, by exact type
            return divmod(node_id - 1, cols)
        if not _is_integer(node_id):
            raise GridError(where, f"must be an integer node id, got {node_id!r}")
        if not 1 <= node_id <= rows * cols:
            raise GridError(
                where, f"node {node_id} is not on the {rows} x {cols} grid (ids 1..{rows * cols})"
            )
        return divmod(int(node_id) - 1, cols)

    @classmethod
    def _blocked_mask(cls, rows: int, cols: int, blocked: Iterable[int]) -> np.ndarray:
        if isinstance(blocked, str | bytes) or not isinstance(blocked, Iterable):
            raise GridError("blocked", f"must be a list of node ids, got {blocked!r}")
        mask = np.zeros((rows, cols), dtype=bool)
        for i, node_id in enumerate(blocked):
            mask[cls._rc_of(rows, cols, f"blocked[{i}]", node_id)] = True
        return mask

    @classmethod
    def _checked_edge(cls, rows: int, cols: int, objectives: tuple[str, ...],
                      seen: Mapping[tuple[Any, Any], int], i: int, source: Any, target: Any,
                      cost: Any) -> tuple[str, int, int, list[float]]:
        """``(direction, row, col, weights in cost order)`` of edge ``i``, every check in order:
        :class:`GridError` naming the field that fails first."""
        where = f"weights.edges[{i}]"
        r1, c1 = cls._rc_of(rows, cols, f"{where}.from", source)
        r2, c2 = cls._rc_of(rows, cols, f"{where}.to", target)
        direction = _DELTA_TO_DIRECTION.get((r2 - r1, c2 - c1))
        if direction is None:
            raise GridError(
                f"{where}.to", f"node {target} is not a neighbour of node {source} "
                "(an edge joins a node to one of its 8 neighbours)"
            )
        if (source, target) in seen:
            raise GridError(
                where, f"duplicates weights.edges[{seen[source, target]}] "
                f"(edge {source} -> {target})"
            )
        if not isinstance(cost, Mapping):
            raise GridError(f"{where}.cost", f"must map objective names to numbers, got {cost!r}")
        for name in cost:
            _check_objective_name(f"{where}.cost", name)
        for name in objectives:
            if name not in cost:
                known = ", ".join(repr(n) for n in objectives)
                raise GridError(
                    f"{where}.cost", f"missing objective {name!r} (every edge must carry every "
                    f"objective that any edge carries: {known})"
                )
        weights = [_check_weight(f"{where}.cost.{name}", value) for name, value in cost.items()]
        return direction, r1, c1, weights

    @staticmethod
    def _edge_items(edges: Any) -> list[tuple[Any, Any, Any]]:
        if isinstance(edges, Mapping):
            items = []
            for i, (key, cost) in enumerate(edges.items()):
                if not isinstance(key, tuple) or len(key) != 2:
                    raise GridError(f"weights.edges[{i}]", f"key must be (from, to), got {key!r}")
                items.append((key[0], key[1], cost))
        elif isinstance(edges, Iterable) and not isinstance(edges, str | bytes):
            items = []
            for i, edge in enumerate(edges):
                if type(edge) is tuple and len(edge) == 3:  # the common case, by exact type
                    items.append(edge)
                    continue
                if not isinstance(edge, Sequence) or isinstance(edge, str) or len(edge) != 3:
                    raise GridError(
                        f"weights.edges[{i}]", f"must be (from, to, cost), got {edge!r}"
                    )
                items.append(tuple(edge))
        else:
            raise GridError("weights.edges", f"must be a list or mapping of edges, got {edges!r}")
        if not items:
            raise GridError("weights.edges", "must hold at least one edge")
        return items

    @staticmethod
    def _direction_array(where: str, rows: int, cols: int, direction: str,
                         value: ArrayLike) -> np.ndarray:
        """Float64 ``(rows, cols)`` of one objective and direction, NaN off the grid."""
        try:
            raw = np.asarray(value)
            if raw.dtype.kind not in "iuf":  # keep the caller's objects: [1, "x"] stays mixed
                raw = np.asarray(value, dtype=object)
        except ValueError as exc:  # ragged nested lists
            raise GridError(where, "must be a (rows, cols) array of numbers") from exc
        if raw.shape != (rows, cols):
            raise GridError(
                where, f"shape {raw.shape} does not match the grid's (rows, cols) = "
                f"{(rows, cols)}"
            )
        inside = _inside(rows, cols, direction)
        if raw.dtype.kind in "iuf":
            values = np.where(inside, raw.astype(np.float64), np.nan)
            bad = inside & ~(np.isfinite(values) & (values >= 0))
            if bad.any():
                r, c = np.argwhere(bad)[0]
                _check_weight(f"{where}[{r}][{c}]", raw[r, c].item())
            return values
        # Objects, strings or booleans: check entry by entry, in row-major order.
        values = np.full((rows, cols), np.nan)
        for r, c in np.argwhere(inside):
            entry = raw[r, c]
            values[r, c] = _check_weight(f"{where}[{r}][{c}]",
                                         entry.item() if isinstance(entry, np.generic) else entry)
        return values
