"""What every weighted lattice shares: its checks, closed edges and the costs the solvers read.

:class:`planner.grid.Grid` (the plane) and :class:`planner.space.SpaceGrid` (the voxel lattice)
store their weights alike: ``edge_costs[direction]`` is float64 ``(n_objectives, *shape)``, NaN
where there is no edge, ``blocked`` is bool ``shape``, and ``deltas`` names each direction's
move over the axes of ``shape``. :class:`WeightedLattice` is written once over those; a lattice
says how its messages name it (:attr:`WeightedLattice.noun`, "grid" or "lattice") and its axes
(:attr:`WeightedLattice.axes`, "rows, cols" or "layers, rows, cols").
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Mapping
from functools import cached_property
from types import MappingProxyType
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from planner import weights
from planner.errors import GridError
from planner.moves import off_lattice, shifted_nd

_ALL = slice(None)  # every objective
#: Nodes per block of rows that ScalarCosts sums at a time: its arrays (256 KiB each) stay in a
#: core's L2 cache from one term to the next.
_SUM_BLOCK = 2**15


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
        array: the whole of :meth:`_lazy_scalar_costs`."""
        return self._lazy_scalar_costs(direction, weights, at).whole()

    def _lazy_scalar_costs(self, direction: str, weights: np.ndarray,
                           at: tuple[slice, ...]) -> ScalarCosts:
        """The :class:`ScalarCosts` of ``direction`` over the window ``at``: made as read."""
        terms = [(k, weight) for k, weight in enumerate(weights.tolist()) if weight]
        if direction in self.edge_costs:
            return ScalarCosts(self.edge_costs[direction], terms, self._closed[direction], at)
        window = self._window_shape(at)  # no edges: every one closed, whatever the weights
        return ScalarCosts(np.zeros((1, *window)), [], np.ones(window, dtype=bool),
                           tuple(slice(None) for _ in window))

    def _window_shape(self, at: tuple[slice, ...]) -> tuple[int, ...]:
        return tuple(len(range(*s.indices(size))) for s, size in zip(at, self.shape, strict=True))

    @property
    def _size(self) -> str:
        return " x ".join(map(str, self.shape))


class ScalarCosts:
    """:math:`\\sum_k w_k c_k` of one direction's edges over a window of a lattice, made as it
    is read, so that no window-sized array need exist: a block of rows along the first axis
    (``costs[lo:hi]``, what :func:`planner.lattice.monotone_costs` sweeps), one edge
    (:meth:`cost_at`, what :func:`planner.lattice.count_on_band` tests), or the whole window
    (:meth:`whole`). ``inf`` where the edge cannot be travelled.

    ``costs`` is the lattice's ``(n_objectives, *shape)`` weights of the direction, ``closed``
    its bool ``shape``, ``at`` the window (a slice per axis, step 1), ``terms`` the ``(k, w_k)``
    of the nonzero weights. The sum is taken term by term in order, then ``+ 0.0``: numpy over a
    block and Python over one edge do the same IEEE operations, so every read gives the same
    bits. A weight of 1 is not multiplied (a product by 1.0 is exact anyway), so a single
    objective gives its user's numbers, and the ``combined`` objective, all weights 1, adds them
    as ``sum(axis=0)`` does (the ``+ 0.0`` makes an edge of -0.0 weights sum's +0.0).
    """

    def __init__(self, costs: np.ndarray, terms: list[tuple[int, float]], closed: np.ndarray,
                 at: tuple[slice, ...]) -> None:
        self._costs, self._terms, self._closed_all, self._at = costs, terms, closed, at
        self._objectives, self._closed = costs[(_ALL, *at)], closed[at]
        self.shape: tuple[int, ...] = self._closed.shape
        self._buffers: tuple[np.ndarray, np.ndarray] | None = None  # a block's sum, a product

    def __getitem__(self, rows: slice) -> np.ndarray:
        """The costs of the window's rows ``rows`` (a slice of the first axis), in a buffer
        that the next block read overwrites: a sweep reads a block, uses it, reads the next."""
        lo, hi, _ = rows.indices(self.shape[0])
        count = max(hi - lo, 0)
        if self._buffers is None or len(self._buffers[0]) < count:
            block = (count, *self.shape[1:])
            self._buffers = np.empty(block), np.empty(block)
        out, product = (buffer[:count] for buffer in self._buffers)
        return self._sum(slice(lo, hi), out, product)

    def whole(self) -> np.ndarray:
        """The costs of the whole window, a fresh array, summed a block of rows at a time: the
        block's terms and products stay in cache, and the sum is written once."""
        out = np.empty(self.shape)
        step = max(1, _SUM_BLOCK // max(1, math.prod(self.shape[1:])))
        if step >= len(out):  # a single block: no buffer for the products, no loop
            return self._sum(slice(None), out, None)
        product = np.empty((step, *self.shape[1:]))
        for lo in range(0, len(out), step):
            rows = slice(lo, lo + step)
            self._sum(rows, out[rows], product[:len(out[rows])])
        return out

    def _sum(self, rows: slice, out: np.ndarray, product: np.ndarray | None) -> np.ndarray:
        """The costs of ``rows`` into ``out``; the products of weights other than 1 into
        ``product`` (fresh arrays if ``None``)."""
        objectives = self._objectives[:, rows]
        total = None  # the sum so far; a view of the weights while it is one term of weight 1
        for k, weight in self._terms:
            term = objectives[k] if weight == 1.0 else np.multiply(
                objectives[k], weight, out=out if total is None else product)
            total = term if total is None else np.add(total, term, out=out)
        if total is None:
            out.fill(0.0)
        else:
            np.add(total, 0.0, out=out)
        np.copyto(out, np.inf, where=self._closed[rows])
        return out

    @cached_property
    def cost_at(self) -> Callable[[int], float]:
        """The cost of the edge at flat index ``j`` of the window as a Python float, the double
        :meth:`whole` holds there: a closure over flat memoryviews of the lattice's arrays, for
        walks that read a few thousand edges of a million.

        The window's ``j`` is the lattice's ``base + j + sum((j // span) * gap)``, a gap for
        each axis but the last whose window is narrower than the lattice (none for the whole);
        the views start at ``base``.
        """
        shape, window = self._closed_all.shape, self.shape
        starts = [part.indices(size)[0] for part, size in zip(self._at, shape, strict=True)]
        strides = [math.prod(shape[axis + 1:]) for axis in range(len(shape))]
        base = sum(map(operator.mul, starts, strides))
        skips = [(math.prod(window[axis:]), strides[axis - 1] - window[axis] * strides[axis])
                 for axis in range(1, len(shape)) if window[axis] != shape[axis]]
        closed = memoryview(self._closed_all.reshape(-1))[base:]
        views = [memoryview(objective.reshape(-1))[base:] for objective in self._costs]
        terms = [(weight, views[k]) for k, weight in self._terms] or [(0.0, views[0])]
        inf = math.inf
        if not skips and [weight for weight, _ in terms] == [1.0, 1.0]:
            # The combined objective of two over whole rows, the band walk's usual case: the
            # same sum, without the general case's loops (a third of the walk's time).
            (_, first), (_, second) = terms
            return lambda j: inf if closed[j] else first[j] + second[j] + 0.0
        (first_weight, first), *rest = terms

        def cost_at(j: int) -> float:
            g = j
            for span, gap in skips:
                g += j // span * gap
            if closed[g]:
                return inf
            total = first_weight * first[g]
            for weight, view in rest:
                total += weight * view[g]
            return total + 0.0

        return cost_at
