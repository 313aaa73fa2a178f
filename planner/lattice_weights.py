"""What every weighted lattice shares: its checks, closed edges and the costs the solvers read.

:class:`planner.grid.Grid` (the plane) and :class:`planner.space.SpaceGrid` (the voxel lattice)
store their weights alike: ``edge_costs[direction]`` is float64 ``(n_objectives, *shape)``, NaN
where there is no edge, ``blocked`` is bool ``shape``, and ``deltas`` names each direction's
move over the axes of ``shape``. :class:`WeightedLattice` is written once over those; a lattice
says how its messages name it (:attr:`WeightedLattice.noun`, "grid" or "lattice") and its axes
(:attr:`WeightedLattice.axes`, "rows, cols" or "layers, rows, cols").
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import cached_property
from types import MappingProxyType
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from planner import weights
from planner.errors import GridError
from planner.moves import off_lattice, shifted_nd

_ALL = slice(None)  # every objective


class WeightedLattice:
    """The shared part of :class:`~planner.grid.Grid` and :class:`~planner.space.SpaceGrid`
    (module docstring): the subclass, a frozen dataclass, holds ``objectives``, ``edge_costs``
    and ``blocked``, and gives ``shape`` and ``deltas``."""

    #: How messages name the lattice ("grid", "lattice") and its axes ("rows, cols").
    noun: ClassVar[str]
    axes: ClassVar[str]
    deltas: ClassVar[Mapping[str, tuple[int, ...]]]

    objectives: tuple[str, ...]
    edge_costs: Mapping[str, np.ndarray]
    blocked: np.ndarray

    @property
    def shape(self) -> tuple[int, ...]:
        raise NotImplementedError

    # ----------------------------------------------------------------- checks, when built

    def _checked_objectives(self) -> tuple[str, ...]:
        """``objectives`` as a tuple: at least one, each a valid name, no two alike."""
        objectives = tuple(self.objectives)
        if not objectives:
            raise GridError("objectives", "must name at least one objective")
        for name in objectives:
            weights.check_objective_name("objectives", name)
        if len(set(objectives)) != len(objectives):
            raise GridError("objectives", f"names must be unique, got {objectives!r}")
        return objectives

    def _checked_blocked(self, shape: tuple[int, ...]) -> np.ndarray:
        """``blocked`` as a fresh bool array of the lattice's ``shape``."""
        blocked = np.array(self.blocked, dtype=bool)
        if blocked.shape != shape:
            raise GridError(
                "blocked", f"shape {blocked.shape} does not match the {self.noun} {shape}"
            )
        return blocked

    def _check_directions(self) -> None:
        """No direction of ``edge_costs`` that the lattice does not have."""
        unknown = set(self.edge_costs) - set(self.deltas)
        if unknown:
            raise GridError("edge_costs", f"unknown directions {sorted(unknown)}")

    def _checked_edge_costs(self, shape: tuple[int, ...]) -> dict[str, np.ndarray]:
        """Each direction's costs checked (:meth:`_checked_costs`), in the canonical order
        whatever order the caller used; ``shape`` is ``(n_objectives, *lattice shape)``."""
        given, check = self.edge_costs, self._checked_costs
        return {direction: check(direction, given[direction], shape)
                for direction in self.deltas if direction in given}

    def _checked_costs(self, direction: str, value: ArrayLike,
                       shape: tuple[int, ...]) -> np.ndarray:
        """``edge_costs[direction]`` as a read-only-to-be float64 array, checked as a whole: its
        shape, absence (NaN) in every objective or none, weights finite and >= 0, and no edge
        that leaves the lattice. A copy, unless nothing can write the array given (the weight
        forms of :mod:`planner.weights` hand over theirs so: a million-node grid is 32 MB)."""
        array = value if weights.is_frozen(value) else np.array(value, dtype=np.float64)
        where = f"edge_costs.{direction}"
        if array.shape != shape:
            raise GridError(
                where, f"shape {array.shape} must be (n_objectives, {self.axes}) = {shape}"
            )
        absent = np.isnan(array)
        if (absent != absent[0]).any():
            raise GridError(where, "an edge must be absent (NaN) in every objective or none")
        if ((array < 0) | np.isinf(array)).any():
            raise GridError(where, "weights must be finite and >= 0 (NaN = no edge)")
        if not all(strip.all() for strip in off_lattice(absent[0], self.deltas[direction])):
            raise GridError(where, f"edges leaving the {self.noun} must be NaN")
        return array

    def _freeze(self, costs: dict[str, np.ndarray], blocked: np.ndarray,
                **fields: object) -> None:
        """Set the checked fields, the arrays made read-only and ``edge_costs`` a read-only
        mapping (the dataclass is frozen)."""
        for array in costs.values():
            array.setflags(write=False)
        blocked.setflags(write=False)
        fields["blocked"], fields["edge_costs"] = blocked, MappingProxyType(costs)
        for name, value in fields.items():
            object.__setattr__(self, name, value)

    # ----------------------------------------------------------------- derived once

    @cached_property
    def _closed(self) -> Mapping[str, np.ndarray]:
        """Per direction, bool ``shape``: the edge does not exist or touches a blocked node.
        Derived once, when a solver first asks (the lattice is immutable)."""
        closed: dict[str, np.ndarray] = {}
        any_blocked = bool(self.blocked.any())
        for direction, costs in self.edge_costs.items():
            # An edge leaving the lattice is absent (NaN), so with nothing blocked absence is all.
            closed_here = np.isnan(costs[0])
            if any_blocked:
                closed_here |= self.blocked
                closed_here |= shifted_nd(self.blocked, self.deltas[direction], fill=True)
            closed_here.setflags(write=False)
            closed[direction] = closed_here
        return MappingProxyType(closed)

    @cached_property
    def _flat_costs(self) -> tuple[memoryview | None, ...]:
        """Per direction code (index into ``deltas``' order): the edge weights as one flat
        memoryview, objective ``k`` of the edge leaving node ``u = id - 1`` at
        ``k * n_nodes + u`` (``None`` for a direction without edges). Its items are Python
        floats, the same doubles: what :func:`planner.paths.make_path` reads when it walks a
        short path move by move."""
        return tuple(
            memoryview(self.edge_costs[d].reshape(-1)) if d in self.edge_costs else None
            for d in self.deltas
        )

    # ----------------------------------------------------------------- what solvers read

    def _travel_costs(self, direction: str, at: tuple[slice, ...]) -> np.ndarray:
        """Float64 ``(n_objectives, *window)`` over the window ``at`` (one slice per axis): the
        weights of the edges leaving each node in ``direction``, ``inf`` where the edge cannot
        be travelled. A fresh array."""
        try:  # a subscript, not .get(): these run once per direction and solve
            costs = self.edge_costs[direction]
        except KeyError:
            return np.full((len(self.objectives), *self._window_shape(at)), np.inf)
        out = costs[(_ALL, *at)].copy()
        np.copyto(out, np.inf, where=self._closed[direction][at])
        return out

    def _scalar_costs(self, direction: str, weights: np.ndarray,
                      at: tuple[slice, ...]) -> np.ndarray:
        """Float64 ``window``: :math:`\\sum_k w_k c_k` of the edges leaving each node of the
        window ``at`` in ``direction``; ``inf`` where the edge cannot be travelled. A fresh
        array. A single objective with weight 1 is copied, not multiplied, and all weights 1
        are plain sums, so the user's numbers add up exactly."""
        try:
            costs = self.edge_costs[direction]
        except KeyError:
            return np.full(self._window_shape(at), np.inf)
        listed = weights.tolist()
        nonzero = [k for k, weight in enumerate(listed) if weight]
        if len(nonzero) == 1 and listed[nonzero[0]] == 1.0:
            out = costs[(nonzero[0], *at)].copy()
        elif listed.count(1.0) == len(listed):  # combined: plain sums, no multiplications
            # sum(axis=0)'s bits in a pass fewer: sum starts from 0.0 and adds the objectives in
            # order; adding them in the same order and 0.0 last differs only where that start
            # mattered, an edge whose every weight is -0.0 (sum's +0.0, not -0.0).
            out = np.add(costs[(0, *at)], costs[(1, *at)])
            for k in range(2, len(listed)):
                out += costs[(k, *at)]
            out += 0.0
        else:
            out = np.tensordot(weights, costs[(_ALL, *at)], axes=1)
        np.copyto(out, np.inf, where=self._closed[direction][at])
        return out

    def _window_shape(self, at: tuple[slice, ...]) -> tuple[int, ...]:
        return tuple(len(range(*s.indices(size))) for s, size in zip(at, self.shape, strict=True))

    @property
    def _size(self) -> str:
        return " x ".join(map(str, self.shape))
