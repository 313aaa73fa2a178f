"""The grid a mission is planned on: nodes, their numbering, and multi-objective edge weights.

The lattice and its numbering are :mod:`planner.moves`'s; the forms a request gives weights in
are read by :mod:`planner.weights`. Every edge carries one non-negative finite value per named
objective (``distance``, ``time``, or any the user brings); an edge that was never given does
not exist and cannot be travelled. Blocked nodes can be neither entered nor left.

Storage: ``edge_costs[direction]`` is a float64 array of shape ``(n_objectives, rows, cols)`` whose
``[k, r, c]`` entry is objective ``k`` of the edge *leaving* node ``(r, c)`` in that direction,
NaN where there is no such edge (in particular where it would leave the grid). Directions without
a single edge are simply absent from the mapping.

All validation happens when a grid is built, with messages naming the field of the request JSON
(``weights.edges[3].cost.time: must be finite and >= 0, got nan``); the solvers trust a Grid.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from planner import weights
from planner.checks import check_cell_size, check_integer
from planner.errors import GridError
from planner.lattice_weights import ScalarCosts, WeightedLattice
from planner.moves import DELTA_TO_DIRECTION, DIRECTIONS, check_moves, node_rc

#: The service reads the directions from here, beside the grid they index.
__all__ = ["DIRECTIONS", "Grid"]


@dataclass(frozen=True, eq=False, repr=False)
class Grid(WeightedLattice):
    """A rows x cols lattice with named, non-negative edge weights (see the module docstring).

    Build one with :meth:`from_edges` (the paper's matrix form), :meth:`from_arrays` (one
    ``(rows, cols)`` array per objective and direction) or :meth:`random` (seeded integer weights,
    as the paper drew them); each reads its form with :mod:`planner.weights` and then builds the
    grid as ``Grid(rows, cols, objectives, edge_costs, blocked, cell_size_m)`` does, which checks
    the arrays themselves. The arrays are copies, read-only; equality is identity.
    """

    rows: int
    cols: int
    objectives: tuple[str, ...]
    edge_costs: Mapping[str, np.ndarray]
    blocked: np.ndarray
    cell_size_m: float = 1.0

    #: How messages name the lattice and its axes (:mod:`planner.lattice_weights`).
    noun: ClassVar[str] = "grid"
    axes: ClassVar[str] = "rows, cols"

    def __post_init__(self) -> None:
        rows = check_integer("grid.rows", self.rows, 1, GridError)
        cols = check_integer("grid.cols", self.cols, 1, GridError)
        cell = check_cell_size(self.cell_size_m, GridError)
        objectives = self._checked_objectives()
        blocked = self._checked_blocked((rows, cols))
        costs = self._checked_edge_costs((len(objectives), rows, cols))
        self._check_directions()
        self._freeze(costs, blocked, rows=rows, cols=cols, cell_size_m=cell,
                     objectives=objectives)

    # ----------------------------------------------------------------- constructors

    @classmethod
    def from_edges(cls, rows: int, cols: int, edges: weights.Edges, *,
                   blocked: Iterable[int] = (), cell_size_m: float = 1.0) -> Grid:
        """A grid from the paper's matrix form: ``edges[(1, 2)] = {"distance": 2, "time": 3}``.

        ``edges`` is a mapping ``(from_id, to_id) -> costs`` or an iterable of
        ``(from_id, to_id, costs)``; ids are 1-based. Every edge joins a node to one of its eight
        neighbours and carries every objective that any edge carries. Edges not listed do not
        exist. Raises :class:`GridError` naming ``weights.edges[i]...`` for the first bad edge
        (see :func:`planner.weights.from_edges`).
        """
        read = partial(weights.from_edges, edges=edges)
        return cls._from_form(rows, cols, read, blocked, cell_size_m)

    @classmethod
    def from_arrays(cls, rows: int, cols: int, arrays: Mapping[str, Mapping[str, ArrayLike]], *,
                    blocked: Iterable[int] = (), cell_size_m: float = 1.0) -> Grid:
        """A grid from ``arrays[objective][direction]``, each of shape ``(rows, cols)``.

        Entry ``[r][c]`` is the cost of leaving node ``(r, c)`` in that direction; entries whose
        edge would leave the grid are ignored (they may be anything, including None or NaN). Every
        objective must give the same directions; every other entry must be finite and >= 0.
        Raises :class:`GridError` naming e.g. ``weights.arrays.time.N[2][3]``
        (see :func:`planner.weights.from_arrays`).
        """
        read = partial(weights.from_arrays, arrays=arrays)
        return cls._from_form(rows, cols, read, blocked, cell_size_m)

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

        This is how the paper built its 4 x 4 example; a seed always gives the same grid (see
        :func:`planner.weights.from_random`).
        """
        read = partial(weights.from_random, objectives=objectives, low=low, high=high, seed=seed,
                       moves=moves)
        return cls._from_form(rows, cols, read, blocked, cell_size_m)

    @classmethod
    def _from_form(cls, rows: object, cols: object, form: Callable[[int, int], weights.Weights],
                   blocked: Iterable[int], cell_size_m: object) -> Grid:
        """The grid whose weights ``form(rows, cols)`` reads: its size checked first, then the
        weights, then the blocked nodes, in the order a request's fields are reported."""
        rows, cols, cell = (check_integer("grid.rows", rows, 1, GridError),
                            check_integer("grid.cols", cols, 1, GridError),
                            check_cell_size(cell_size_m, GridError))
        objectives, costs = form(rows, cols)
        return cls(rows, cols, objectives, costs, weights.blocked_mask(rows, cols, blocked), cell)

    # ----------------------------------------------------------------- node numbering

    #: The lattice's moves, as every lattice names them (:class:`planner.space.SpaceGrid` too):
    #: direction name -> delta over the axes of :attr:`shape`, in listing order.
    deltas: ClassVar[Mapping[str, tuple[int, ...]]] = DIRECTIONS

    @property
    def shape(self) -> tuple[int, int]:
        """The lattice's axes, ``(rows, cols)``: node index ``u = r * cols + c`` is row-major."""
        return self.rows, self.cols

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
        return node_rc(self.rows, self.cols, "node", node_id)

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
        r1, c1 = node_rc(self.rows, self.cols, "from", from_id)
        r2, c2 = node_rc(self.rows, self.cols, "to", to_id)
        direction = DELTA_TO_DIRECTION.get((r2 - r1, c2 - c1))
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
        return self._travel_costs(direction, (rows, cols))

    def scalar_costs(self, direction: str, weights: np.ndarray, rows: slice = slice(None),
                     cols: slice = slice(None)) -> np.ndarray:
        """Float64 ``(r, c)``: :math:`\\sum_k w_k c_k` of the edges leaving each node of the
        window in ``direction``; ``inf`` where the edge cannot be travelled. A fresh array.

        ``weights`` is float64 ``(n_objectives,)``, finite, >= 0. A single objective with weight 1
        gives the user's numbers, all weights 1 their plain sums (:class:`ScalarCosts`).
        """
        return self._scalar_costs(direction, weights, (rows, cols))

    def lazy_scalar_costs(self, direction: str, weights: np.ndarray, rows: slice = slice(None),
                          cols: slice = slice(None)) -> ScalarCosts:
        """:meth:`scalar_costs`, made as they are read (:class:`ScalarCosts`): what the DP
        sweeps a block of rows at a time, with no window-sized array."""
        return self._lazy_scalar_costs(direction, weights, (rows, cols))

    def is_blocked(self, node_id: int) -> bool:
        row, col = self.node_rc(node_id)
        return bool(self.blocked[row, col])

    # ----------------------------------------------------------------- helpers

    @property
    def _ids(self) -> str:
        return f"(ids 1..{self.n_nodes})"

    def __repr__(self) -> str:
        return (
            f"Grid(rows={self.rows}, cols={self.cols}, objectives={self.objectives!r}, "
            f"directions={tuple(self.edge_costs)!r}, blocked={int(self.blocked.sum())} nodes, "
            f"cell_size_m={self.cell_size_m})"
        )

