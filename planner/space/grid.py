"""The voxel lattice a spatial mission is planned on: ``layers x rows x cols`` nodes and their
multi-objective edge weights, :class:`planner.grid.Grid` with altitude layers.

Numbering, moves and move sets are :mod:`planner.space.moves`'s (layer 0 lowest, numbered as the
plane); the weight forms are read by :mod:`planner.weights`'s ``*_nd`` readers, the same code as
the plane's, so a request reports the same fields and reasons, with one index more
(``weights.arrays.time.U[1][2][3]``).

Storage: ``edge_costs[direction]`` is a float64 array ``(n_objectives, layers, rows, cols)`` whose
``[k, l, r, c]`` entry is objective ``k`` of the edge *leaving* voxel ``(l, r, c)`` in that
direction, NaN where there is no such edge (in particular where it would leave the lattice).
Directions without an edge are absent from the mapping.

Positions, metres from node 1 (east, north, up):

.. math::

    \\mathrm{east} = -c \\cdot s, \\qquad \\mathrm{north} = r \\cdot s, \\qquad
    \\mathrm{up} = l \\cdot h

with :math:`s` = ``cell_size_m`` and :math:`h` = ``layer_height_m``.

>>> grid = SpaceGrid.random(2, 2, 3, seed=1)
>>> grid.shape, grid.n_nodes, grid.node_lrc(7)
((2, 2, 3), 12, (1, 0, 0))
>>> grid.positions([1, 12]).tolist()
[[0.0, 0.0, 0.0], [-2.0, 1.0, 1.0]]
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from planner import weights
from planner.checks import check_cell_size, check_integer, check_positive, is_number
from planner.errors import GridError
from planner.grid import Grid
from planner.lattice_weights import WeightedLattice
from planner.moves import DIRECTION_ORDER
from planner.space.moves import (
    DELTA_TO_DIRECTION_3D,
    DIRECTIONS_3D,
    check_moves_3d,
    node_lrc,
)

if TYPE_CHECKING:
    from planner.space.energy import EnergyModel

#: A layer height a lattice may have, metres: as the request's cell size, a centimetre (a
#: position on the wire holds 1e-7 degrees, about 1 cm) to ten kilometres.
LAYER_HEIGHT_RANGE_M = (0.01, 10_000.0)

#: A window over the lattice: one slice per axis (layers, rows, cols), or None for all of it.
Window = tuple[slice, slice, slice] | None


def check_layers(layers: object) -> int:
    """The number of layers, an integer >= 1; :class:`GridError` naming ``grid.layers``."""
    return check_integer("grid.layers", layers, 1, GridError)


def check_layer_height(layer_height_m: object) -> float:
    """The height between neighbouring layers in metres, within :data:`LAYER_HEIGHT_RANGE_M`;
    :class:`GridError` naming ``grid.layer_height_m``.

    >>> check_layer_height(0.001)
    Traceback (most recent call last):
        ...
    planner.errors.GridError: grid.layer_height_m: must lie in [0.01, 10000.0] m, got 0.001
    """
    height = check_positive("grid.layer_height_m", layer_height_m, GridError)
    low, high = LAYER_HEIGHT_RANGE_M
    if not low <= height <= high:
        raise GridError("grid.layer_height_m", f"must lie in [{low}, {high}] m, got {height!r}")
    return height


@dataclass(frozen=True, eq=False, repr=False)
class SpaceGrid(WeightedLattice):
    """A layers x rows x cols lattice with named, non-negative edge weights (module docstring).

    Build one with :meth:`from_edges` (the paper's matrix form, 3-D ids), :meth:`from_arrays`
    (one ``(layers, rows, cols)`` array per objective and direction) or :meth:`random`; each
    reads its form with :mod:`planner.weights` and builds the lattice as the constructor does,
    which checks the arrays themselves. The arrays are copies, read-only; equality is identity.
    """

    layers: int
    rows: int
    cols: int
    objectives: tuple[str, ...]
    edge_costs: Mapping[str, np.ndarray]
    blocked: np.ndarray
    cell_size_m: float = 1.0
    layer_height_m: float = 1.0

    #: The lattice's moves: direction name -> ``(dlayer, drow, dcol)``, in listing order.
    deltas: ClassVar[Mapping[str, tuple[int, ...]]] = DIRECTIONS_3D

    #: How messages name the lattice and its axes (:mod:`planner.lattice_weights`).
    noun: ClassVar[str] = "lattice"
    axes: ClassVar[str] = "layers, rows, cols"

    def __post_init__(self) -> None:
        layers = check_layers(self.layers)
        rows = check_integer("grid.rows", self.rows, 1, GridError)
        cols = check_integer("grid.cols", self.cols, 1, GridError)
        cell = check_cell_size(self.cell_size_m, GridError)
        height = check_layer_height(self.layer_height_m)
        objectives = self._checked_objectives()
        blocked = self._checked_blocked((layers, rows, cols))
        self._check_directions()
        costs = self._checked_edge_costs((len(objectives), layers, rows, cols))
        self._freeze(costs, blocked, layers=layers, rows=rows, cols=cols, cell_size_m=cell,
                     layer_height_m=height, objectives=objectives)

    # ----------------------------------------------------------------- constructors

    @classmethod
    def from_edges(cls, layers: int, rows: int, cols: int, edges: weights.Edges, *,
                   blocked: Iterable[int] = (), cell_size_m: float = 1.0,
                   layer_height_m: float = 1.0) -> SpaceGrid:
        """A lattice from the paper's matrix form with 3-D ids: ``edges[(1, 2)] = {"time": 3}``.

        As :meth:`planner.grid.Grid.from_edges`; an edge joins a voxel to one of its 26
        neighbours. Raises :class:`GridError` naming ``weights.edges[i]...`` for the first bad
        edge (see :func:`planner.weights.from_edges_nd`).
        """
        read = partial(weights.from_edges_nd, deltas=DIRECTIONS_3D, edges=edges)
        return cls._from_form(layers, rows, cols, read, blocked, cell_size_m, layer_height_m)

    @classmethod
    def from_arrays(cls, layers: int, rows: int, cols: int,
                    arrays: Mapping[str, Mapping[str, ArrayLike]], *,
                    blocked: Iterable[int] = (), cell_size_m: float = 1.0,
                    layer_height_m: float = 1.0) -> SpaceGrid:
        """A lattice from ``arrays[objective][direction]``, each ``(layers, rows, cols)``.

        Entry ``[l][r][c]`` is the cost of leaving voxel ``(l, r, c)`` that way; entries whose
        edge would leave the lattice are ignored (anything, None or NaN included). Every
        objective gives the same directions; every other entry is finite and >= 0. Raises
        :class:`GridError` naming e.g. ``weights.arrays.time.U[1][2][3]``.
        """
        read = partial(weights.from_arrays_nd, deltas=DIRECTIONS_3D, arrays=arrays)
        return cls._from_form(layers, rows, cols, read, blocked, cell_size_m, layer_height_m)

    @classmethod
    def random(
        cls,
        layers: int,
        rows: int,
        cols: int,
        objectives: Sequence[str] = ("distance", "time"),
        *,
        low: int = 1,
        high: int = 9,
        seed: int = 0,
        moves: str = "NWU",
        blocked: Iterable[int] = (),
        cell_size_m: float = 1.0,
        layer_height_m: float = 1.0,
    ) -> SpaceGrid:
        """Seeded integer weights drawn uniformly from ``[low, high]`` for every edge of ``moves``
        (a 3-D move set); a seed always gives the same lattice (one draw of shape
        ``(n_directions, n_objectives, layers, rows, cols)``)."""
        read = partial(weights.from_random_nd, deltas=DIRECTIONS_3D, objectives=objectives,
                       low=low, high=high, seed=seed, moves=moves, move_set=check_moves_3d)
        return cls._from_form(layers, rows, cols, read, blocked, cell_size_m, layer_height_m)

    @classmethod
    def _from_form(cls, layers: object, rows: object, cols: object,
                   form: Callable[[tuple[int, int, int]], weights.Weights],
                   blocked: Iterable[int], cell_size_m: object,
                   layer_height_m: object) -> SpaceGrid:
        """The lattice whose weights ``form(shape)`` reads: its size checked first, then the
        weights, then the blocked voxels, in the order a request's fields are reported."""
        shape = (check_layers(layers), check_integer("grid.rows", rows, 1, GridError),
                 check_integer("grid.cols", cols, 1, GridError))
        cell, height = check_cell_size(cell_size_m, GridError), check_layer_height(layer_height_m)
        objectives, costs = form(shape)
        return cls(*shape, objectives, costs, weights.blocked_mask_nd(shape, blocked), cell,
                   height)

    # ----------------------------------------------------------------- numbering

    @property
    def shape(self) -> tuple[int, int, int]:
        """The lattice's axes ``(layers, rows, cols)``; voxel index ``u = id - 1`` is row-major."""
        return self.layers, self.rows, self.cols

    @property
    def n_nodes(self) -> int:
        return self.layers * self.rows * self.cols

    def node_id(self, layer: int, row: int, col: int) -> int:
        """The 1-based id of voxel ``(layer, row, col)``:
        ``layer * rows * cols + row * cols + col + 1``."""
        if not all(0 <= i < size for i, size in zip((layer, row, col), self.shape, strict=True)):
            raise GridError("node", f"(layer {layer}, row {row}, col {col}) is not on the "
                            f"{self._size} lattice")
        return (int(layer) * self.rows + int(row)) * self.cols + int(col) + 1

    def node_lrc(self, node_id: int) -> tuple[int, int, int]:
        """``(layer, row, col)`` of a 1-based voxel id."""
        return node_lrc(*self.shape, "node", node_id)

    def positions(self, nodes: Sequence[int]) -> np.ndarray:
        """Float64 ``(n, 3)``: metres ``(east, north, up)`` of each voxel from node 1 (module
        docstring)."""
        ids = np.asarray(nodes, dtype=np.int64).reshape(-1)
        if ids.size and (ids.min() < 1 or ids.max() > self.n_nodes):
            bad = ids[(ids < 1) | (ids > self.n_nodes)][0]
            raise GridError("nodes", f"node {bad} is not on the {self._size} lattice "
                            f"(ids 1..{self.n_nodes})")
        layer, row, col = np.unravel_index(ids - 1, self.shape)
        return np.column_stack([-col * self.cell_size_m, row * self.cell_size_m,
                                layer * self.layer_height_m]).astype(np.float64)

    def edge_cost(self, from_id: int, to_id: int) -> dict[str, float]:
        """The weights of the edge ``from_id -> to_id``, one per objective (blocking ignored)."""
        start = node_lrc(*self.shape, "from", from_id)
        end = node_lrc(*self.shape, "to", to_id)
        direction = DELTA_TO_DIRECTION_3D.get(tuple(b - a for a, b in zip(start, end,
                                                                            strict=True)))
        costs = self.edge_costs.get(direction) if direction else None
        if costs is None or np.isnan(costs[(0, *start)]):
            raise GridError("edge", f"there is no edge {from_id} -> {to_id} on this lattice")
        return {name: float(costs[(k, *start)]) for k, name in enumerate(self.objectives)}

    def is_blocked(self, node_id: int) -> bool:
        return bool(self.blocked[self.node_lrc(node_id)])

    @staticmethod
    def directions(moves: str) -> tuple[str, ...]:
        """The direction names of 3-D move set ``moves`` (``"NWU"``, ``"NWUD"``, ``"6"``,
        ``"26"``)."""
        return check_moves_3d(moves)

    # ----------------------------------------------------------------- what solvers read

    def travel_costs(self, direction: str, window: Window = None) -> np.ndarray:
        """Float64 ``(n_objectives, *w)`` over ``window`` (3 slices, None for the lattice): the
        weights of the edges leaving each voxel in ``direction``, ``inf`` where the edge cannot
        be travelled (absent, leaves the lattice, or touches a blocked voxel). A fresh array."""
        return self._travel_costs(direction, _window(window))

    def scalar_costs(self, direction: str, weights: np.ndarray,
                     window: Window = None) -> np.ndarray:
        """Float64 ``w``: :math:`\\sum_k w_k c_k` of the edges leaving each voxel of ``window``
        in ``direction``; ``inf`` where the edge cannot be travelled. A fresh array.

        As :meth:`planner.grid.Grid.scalar_costs`: a single objective of weight 1 gives the
        user's numbers and all weights 1 their plain sums, so they add up exactly.
        """
        return self._scalar_costs(direction, weights, _window(window))

    # ----------------------------------------------------------------- derived lattices

    def with_blocked(self, mask: ArrayLike) -> SpaceGrid:
        """This lattice with the voxels of bool ``mask`` ``(layers, rows, cols)`` blocked too
        (terrain, zones)."""
        extra = np.asarray(mask)
        if extra.shape != self.shape or extra.dtype != bool:
            raise GridError("blocked", f"a mask must be bool {self.shape}, got {extra.dtype} "
                            f"{extra.shape}")
        return SpaceGrid(*self.shape, self.objectives, self.edge_costs, self.blocked | extra,
                         self.cell_size_m, self.layer_height_m)

    def with_energy(self, model: EnergyModel) -> SpaceGrid:
        """This lattice with objective ``"energy"`` appended: joules of each edge by ``model``
        (:func:`planner.space.energy.edge_energy`), wherever the lattice has an edge."""
        if "energy" in self.objectives:
            raise GridError("energy", "the grid already has an objective called 'energy'; "
                            "rename it to add the energy model's")
        costs = {}
        for direction, values in self.edge_costs.items():
            joules = model.edge_energy(DIRECTIONS_3D[direction], self.cell_size_m,
                                       self.layer_height_m)
            energy = np.where(np.isnan(values[0]), np.nan, joules)
            costs[direction] = np.concatenate([values, energy[np.newaxis]])
        return SpaceGrid(*self.shape, (*self.objectives, "energy"), costs, self.blocked,
                         self.cell_size_m, self.layer_height_m)

    def plane(self) -> Grid:
        """The 2-D :class:`planner.grid.Grid` of a one-layer lattice: the same objectives, the
        planar directions (the vertical ones cannot have an edge on one layer), ``blocked[0]``,
        the cell size; the ids are the same. :class:`GridError` naming ``grid.layers`` otherwise.
        """
        if self.layers != 1:
            raise GridError("grid.layers", f"only a lattice of one layer is a plane, this one "
                            f"has {self.layers}")
        planar = {d: self.edge_costs[d][:, 0] for d in DIRECTION_ORDER if d in self.edge_costs}
        return Grid(self.rows, self.cols, self.objectives, planar, self.blocked[0],
                    self.cell_size_m)

    def __repr__(self) -> str:
        return (
            f"SpaceGrid(layers={self.layers}, rows={self.rows}, cols={self.cols}, "
            f"objectives={self.objectives!r}, directions={tuple(self.edge_costs)!r}, "
            f"blocked={int(self.blocked.sum())} voxels, cell_size_m={self.cell_size_m}, "
            f"layer_height_m={self.layer_height_m})"
        )


def _window(window: Window) -> tuple[slice, ...]:
    """The window as an index of 3 slices."""
    if window is None:
        return (slice(None),) * 3
    at = tuple(window)
    if len(at) != 3 or not all(isinstance(s, slice) for s in at):
        raise GridError("window", f"must be 3 slices (layers, rows, cols), got {window!r}")
    return at


def terrain_blocked(terrain_m: ArrayLike, layers: int, layer_height_m: float,
                    base_alt_m: float = 0.0, clearance_m: float = 0.0, *,
                    shape: tuple[int, int] | None = None) -> np.ndarray:
    """Bool ``(layers, rows, cols)``: the voxels too close to the ground to be flown.

    Voxel ``(l, r, c)`` is blocked when

    .. math::

        \\mathrm{base\\_alt\\_m} + l \\cdot \\mathrm{layer\\_height\\_m}
        < \\mathrm{terrain\\_m}[r][c] + \\mathrm{clearance\\_m}

    (heights in metres above home, the mission's relative frame): a voxel exactly at the
    clearance is free. ``terrain_m`` is ``rows`` lists of ``cols`` finite numbers; with
    ``shape = (rows, cols)`` its shape is checked against the lattice's.
    :class:`GridError` naming ``grid.terrain_m`` (the reason names the entry) or the bad scalar.

    >>> blocked = terrain_blocked([[0.0, 10.0]], layers=4, layer_height_m=5.0, clearance_m=5.0)
    >>> blocked[:, 0].tolist()  # per layer, up from 0 m: ground + clearance is 5 m and 15 m
    [[True, True], [False, True], [False, True], [False, False]]
    """
    layers, height = check_layers(layers), check_layer_height(layer_height_m)
    base = _finite("grid.base_alt_m", base_alt_m)
    clearance = _finite("grid.terrain_clearance_m", clearance_m)
    if clearance < 0:
        raise GridError("grid.terrain_clearance_m", f"must be >= 0, got {clearance!r}")
    ground = _terrain(terrain_m, shape)
    altitude = base + np.arange(layers, dtype=np.float64) * height
    return altitude[:, np.newaxis, np.newaxis] < (ground + clearance)[np.newaxis]


def _finite(field: str, value: object) -> float:
    if not is_number(value) or not math.isfinite(value):
        raise GridError(field, f"must be a finite number, got {value!r}")
    return float(value)


def _terrain(terrain_m: ArrayLike, shape: tuple[int, int] | None) -> np.ndarray:
    """Float64 ``(rows, cols)`` ground heights, checked: rows lists of cols finite numbers."""
    expected = "rows lists of cols numbers" if shape is None else (
        f"{shape[0]} lists (rows) of {shape[1]} numbers (cols)")
    try:
        raw = np.asarray(terrain_m)
        if raw.dtype.kind not in "iuf":
            raw = np.asarray(terrain_m, dtype=object)
    except ValueError as exc:  # ragged nested lists
        raise GridError("grid.terrain_m", f"must be {expected}: its rows differ in length") from exc
    if raw.ndim != 2 or (shape is not None and raw.shape != tuple(shape)) or raw.size == 0:
        raise GridError("grid.terrain_m", f"must be {expected}, got shape {raw.shape}")
    if raw.dtype.kind not in "iuf":
        for r, c in np.ndindex(raw.shape):
            if not is_number(raw[r, c]):
                raise GridError("grid.terrain_m",
                                f"height [{r}][{c}] must be a number, got {raw[r, c]!r}")
    ground = raw.astype(np.float64)
    bad = ~np.isfinite(ground)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise GridError("grid.terrain_m", f"height [{r}][{c}] must be finite, got {ground[r, c]}")
    return ground
