"""The forms a request gives a grid's edge weights in, read into the grid's cost arrays.

Three forms (the request's ``weights.edges``, ``weights.arrays`` and ``weights.random``), each
read by one function here into ``(objectives, costs)``: the objective names in order, and per
direction a float64 array ``(n_objectives, rows, cols)`` whose ``[k, r, c]`` entry is objective
``k`` of the edge leaving node ``(r, c)`` in that direction, NaN where there is no such edge
(:class:`planner.grid.Grid` describes the arrays). Every check names the field of the request
JSON at fault (``weights.edges[3].cost.time: must be finite and >= 0, got nan``), the first
that fails in reading order; :class:`~planner.grid.Grid` then checks the arrays as a whole.
Each form is read on any lattice by its ``*_nd`` function (a ``shape`` and a ``deltas`` table:
name -> step over the axes, in listing order), the plane's being the plain names;
:class:`planner.space.grid.SpaceGrid` reads its voxels with them.

>>> objectives, costs = from_edges(1, 2, [(1, 2, {"distance": 3})])
>>> objectives, costs["W"].tolist()
(('distance',), [[[3.0, nan]]])
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from planner.checks import check_weight, is_integer
from planner.errors import GridError
from planner.moves import DIRECTIONS, check_moves, leaves_lattice, node_index, off_lattice

#: Objective names the solver gives a meaning of its own, so a weight may not use them.
RESERVED_OBJECTIVES = ("combined", "pareto")

Costs = dict[str, np.ndarray]
#: The paper's matrix form: ``(from_id, to_id, costs)`` triples, or ``(from_id, to_id) -> costs``.
Edges = (Iterable[tuple[int, int, Mapping[str, float]]]
         | Mapping[tuple[int, int], Mapping[str, float]])
#: What each form reads: the objective names in order, and the cost arrays by direction.
Weights = tuple[tuple[str, ...], Costs]


def frozen(weights: Weights) -> Weights:
    """``weights`` with every array made read-only, down to the memory it views: what a form
    made is handed to the grid as it is (:func:`is_frozen`), not copied."""
    for array in weights[1].values():
        view: object = array
        while isinstance(view, np.ndarray):
            view.flags.writeable = False
            view = view.base
    return weights


def is_frozen(value: object) -> bool:
    """True for a float64 array that nothing can write: it and every array it views are
    read-only, down to one that owns its memory (:func:`frozen` makes them so)."""
    if not isinstance(value, np.ndarray) or value.dtype != np.float64:
        return False
    view: object = value
    while isinstance(view, np.ndarray):
        if view.flags.writeable:
            return False
        if view.base is None:
            return True
        view = view.base
    return False  # the memory of some other object, which may be writable


def _is_mapping(value: object) -> bool:
    """A mapping of any kind; a plain ``dict`` (every edge's cost, usually) recognised by its
    type, without the slower look-up of the abstract :class:`~collections.abc.Mapping`."""
    return type(value) is dict or isinstance(value, Mapping)


def _is_triple(value: object) -> bool:
    """A sequence of three, not a string; a plain ``tuple`` or ``list`` recognised by its type."""
    if type(value) in (tuple, list):
        return len(value) == 3
    return isinstance(value, Sequence) and not isinstance(value, str) and len(value) == 3


def is_objective_name(name: object) -> bool:
    """A non-empty string that is not reserved."""
    return isinstance(name, str) and bool(name) and name not in RESERVED_OBJECTIVES


def check_objective_name(field: str, name: object) -> str:
    """An objective name (:func:`is_objective_name`), or :class:`GridError` saying why not."""
    if not isinstance(name, str) or not name:
        raise GridError(field, f"objective names must be non-empty strings, got {name!r}")
    if name in RESERVED_OBJECTIVES:
        raise GridError(
            f"{field}.{name}", f"{name!r} is reserved (objective='combined' sums every objective, "
            "objective='pareto' asks for the front); rename the objective"
        )
    return name


def blocked_mask(rows: int, cols: int, blocked: Iterable[int]) -> np.ndarray:
    """Bool ``(rows, cols)``, True at the nodes of ``blocked`` (1-based ids)."""
    return blocked_mask_nd((rows, cols), blocked)


def blocked_mask_nd(shape: tuple[int, ...], blocked: Iterable[int]) -> np.ndarray:
    """Bool ``shape``, True at the nodes of ``blocked`` (1-based ids numbered row-major over
    ``shape``, as :func:`planner.moves.node_index`); :class:`GridError` naming ``blocked[i]``
    for the first id that is no node."""
    if isinstance(blocked, str | bytes) or not isinstance(blocked, Iterable):
        raise GridError("blocked", f"must be a list of node ids, got {blocked!r}")
    ids = list(blocked)
    flat = _node_indices(shape, ids)
    if (flat < 0).any():
        i = int(np.argmax(flat < 0))
        node_index(shape, f"blocked[{i}]", ids[i])  # raises, naming the first bad id
    mask = np.zeros(math.prod(shape), dtype=bool)
    mask[flat] = True
    return mask.reshape(shape)


def _node_indices(shape: tuple[int, ...], ids: list[Any]) -> np.ndarray:
    """Int64: the 0-based flat index of each 1-based node id, -1 for anything that is not a node
    of the lattice (not an integer, or out of range). Plain ints convert in one numpy call; any
    other kind (numpy ints, bools, huge ints, strings) is looked at one by one."""
    total = math.prod(shape)
    flat = None
    if all(type(node) is int for node in ids):
        with contextlib.suppress(OverflowError):  # an id beyond int64: off the lattice
            flat = np.array(ids, dtype=np.int64) - 1
    if flat is None:
        flat = np.array([int(node) - 1 if is_integer(node) and 1 <= node <= total else -1
                         for node in ids], dtype=np.int64)
    flat[(flat < 0) | (flat >= total)] = -1
    return flat


# ----------------------------------------------------------------- weights.edges

def from_edges(rows: int, cols: int, edges: Edges) -> Weights:
    """The paper's matrix form: ``edges[(1, 2)] = {"distance": 2, "time": 3}``.

    ``edges`` is a mapping ``(from_id, to_id) -> costs`` or an iterable of
    ``(from_id, to_id, costs)``; ids are 1-based. Every edge joins a node to one of its eight
    neighbours and carries every objective that any edge carries (their order of first
    appearance is the objectives' order). Edges not listed do not exist.
    """
    return from_edges_nd((rows, cols), DIRECTIONS, edges)


def from_edges_nd(shape: tuple[int, ...], deltas: Mapping[str, tuple[int, ...]],
                  edges: Edges) -> Weights:
    """:func:`from_edges` on any lattice: ids numbered row-major over ``shape``, an edge joins a
    node to the neighbour one of ``deltas`` away (the cost arrays have shape
    ``(n_objectives, *shape)``).

    Where each edge goes is found for all edges at once (numpy); the edges are then checked in
    reading order, so the first bad field is reported, whatever its kind.
    """
    items = _edge_items(edges)
    names: dict[str, None] = {}  # objective names in order of first appearance
    for _, _, cost in items:
        if _is_mapping(cost):
            names.update(dict.fromkeys(cost))
    objectives = tuple(names)
    names_ok = all(is_objective_name(name) for name in objectives)
    index = {name: k for k, name in enumerate(objectives)}
    directions, sources = _edge_directions(shape, deltas, items)
    good = len(items) if (directions >= 0).all() else int(np.argmax(directions < 0))
    order = tuple(deltas)
    size = math.prod(shape)
    # Per direction: flat indices into its (n_objectives, *shape) array, and the weights.
    slots: dict[str, tuple[list[int], list[float]]] = {}
    seen: dict[tuple[Any, Any], int] = {}
    for i, (source, target, cost), d, node in zip(range(good), items, directions.tolist(),
                                                  sources.tolist(), strict=False):
        weights = _checked_edge_cost(objectives, names_ok, seen, i, source, target, cost)
        seen[source, target] = i
        positions, values = slots.setdefault(order[d], ([], []))
        positions.extend(index[name] * size + node for name in cost)
        values.extend(weights)
    if good < len(items):
        _raise_edge_end(shape, len(deltas), good, *items[good][:2])
    costs: Costs = {}
    if objectives:  # every cost empty: no arrays, and the grid names the error
        for direction, (positions, values) in slots.items():
            costs[direction] = np.full((len(objectives), *shape), np.nan)
            costs[direction].put(positions, values)
    return frozen((objectives, costs))


def _edge_items(edges: Any) -> list[tuple[Any, Any, Any]]:
    """``edges`` as a list of ``(from, to, cost)`` triples."""
    if isinstance(edges, Mapping):
        items = []
        for i, (key, cost) in enumerate(edges.items()):
            if not isinstance(key, tuple) or len(key) != 2:
                raise GridError(f"weights.edges[{i}]", f"key must be (from, to), got {key!r}")
            items.append((key[0], key[1], cost))
    elif isinstance(edges, Iterable) and not isinstance(edges, str | bytes):
        items = []
        for i, edge in enumerate(edges):
            if not _is_triple(edge):
                raise GridError(f"weights.edges[{i}]", f"must be (from, to, cost), got {edge!r}")
            items.append(tuple(edge))
    else:
        raise GridError("weights.edges", f"must be a list or mapping of edges, got {edges!r}")
    if not items:
        raise GridError("weights.edges", "must hold at least one edge")
    return items


def _edge_directions(shape: tuple[int, ...], deltas: Mapping[str, tuple[int, ...]],
                     items: list[tuple[Any, Any, Any]]) -> tuple[np.ndarray, np.ndarray]:
    """Int64 ``(n_edges,)`` twice: each edge's direction (its index in ``deltas``; -1 when an
    end is no node or the ends are no neighbours) and the flat index of its ``from`` node."""
    sources = _node_indices(shape, [item[0] for item in items])
    targets = _node_indices(shape, [item[1] for item in items])
    on = (sources >= 0) & (targets >= 0)
    step = (np.array(np.unravel_index(np.where(on, targets, 0), shape))
            - np.array(np.unravel_index(np.where(on, sources, 0), shape)))
    # Each delta (components -1, 0, 1) read as a base-3 number: its row in the look-up table.
    table = np.full(3 ** len(shape), -1, dtype=np.int64)
    for d, delta in enumerate(deltas.values()):
        table[np.ravel_multi_index(np.add(delta, 1), (3,) * len(shape))] = d
    near = on & (np.abs(step) <= 1).all(axis=0)
    code = np.ravel_multi_index(np.where(near, step + 1, 1), (3,) * len(shape))
    return np.where(near, table[code], -1), sources


def _raise_edge_end(shape: tuple[int, ...], neighbours: int, i: int, source: Any,
                    target: Any) -> None:
    """:class:`GridError` for edge ``i``, whose ends are no nodes or no neighbours."""
    where = f"weights.edges[{i}]"
    node_index(shape, f"{where}.from", source)
    node_index(shape, f"{where}.to", target)
    raise GridError(
        f"{where}.to", f"node {target} is not a neighbour of node {source} "
        f"(an edge joins a node to one of its {neighbours} neighbours)"
    )


def _checked_edge_cost(objectives: tuple[str, ...], names_ok: bool,
                       seen: Mapping[tuple[Any, Any], int], i: int, source: Any, target: Any,
                       cost: Any) -> list[float]:
    """The weights of edge ``i`` (whose ends are neighbours) in cost order, every check in
    order: :class:`GridError` naming the field that fails first.

    ``objectives`` are the names of every edge's cost: with ``names_ok`` (all of them valid)
    this edge's names are valid too, and it carries every objective when it carries as many.
    """
    where = f"weights.edges[{i}]"
    if (source, target) in seen:
        raise GridError(
            where, f"duplicates weights.edges[{seen[source, target]}] (edge {source} -> {target})"
        )
    if not _is_mapping(cost):
        raise GridError(f"{where}.cost", f"must map objective names to numbers, got {cost!r}")
    if not names_ok:
        for name in cost:
            check_objective_name(f"{where}.cost", name)
    if len(cost) != len(objectives):
        missing = next(name for name in objectives if name not in cost)
        known = ", ".join(repr(n) for n in objectives)
        raise GridError(
            f"{where}.cost", f"missing objective {missing!r} (every edge must carry every "
            f"objective that any edge carries: {known})"
        )
    return [check_weight(f"{where}.cost.{name}", value, GridError)
            for name, value in cost.items()]


# ----------------------------------------------------------------- weights.arrays

def from_arrays(
    rows: int, cols: int, arrays: Mapping[str, Mapping[str, ArrayLike]]
) -> Weights:
    """``arrays[objective][direction]``, each of shape ``(rows, cols)``.

    Entry ``[r][c]`` is the cost of leaving node ``(r, c)`` in that direction; entries whose
    edge would leave the grid are ignored (they may be anything, including None or NaN). Every
    objective must give the same directions; every other entry must be finite and >= 0.
    """
    return from_arrays_nd((rows, cols), DIRECTIONS, arrays)


def from_arrays_nd(shape: tuple[int, ...], deltas: Mapping[str, tuple[int, ...]],
                   arrays: Mapping[str, Mapping[str, ArrayLike]]) -> Weights:
    """:func:`from_arrays` on any lattice: each array has shape ``shape``, its directions are
    those of ``deltas``, an entry is named by one index per axis (``...U[1][2][3]``)."""
    if not isinstance(arrays, Mapping) or not arrays:
        raise GridError(
            "weights.arrays", "must map at least one objective name to its directions"
        )
    objectives = tuple(check_objective_name("weights.arrays", name) for name in arrays)
    first = objectives[0]
    expected: list[str] | None = None
    costs: Costs = {}
    for k, name in enumerate(objectives):
        per_direction = arrays[name]
        where = f"weights.arrays.{name}"
        if not isinstance(per_direction, Mapping) or not per_direction:
            raise GridError(where, f"must map direction names to ({_axes(shape)}) arrays")
        for direction in per_direction:
            if direction not in deltas:
                known = ", ".join(deltas)
                raise GridError(
                    f"{where}.{direction}", f"unknown direction; expected one of {known}"
                )
        given = [d for d in deltas if d in per_direction]
        if expected is None:
            expected = given
        elif given != expected:
            raise GridError(
                where, f"gives directions {', '.join(given)} but weights.arrays.{first} "
                f"gives {', '.join(expected)} (every objective must give the same directions)"
            )
        for direction in given:
            values = _direction_array(f"{where}.{direction}", shape, deltas[direction],
                                      per_direction[direction])
            if direction not in costs:
                costs[direction] = np.full((len(objectives), *shape), np.nan)
            costs[direction][k] = values
    return frozen((objectives, costs))


def _axes(shape: tuple[int, ...]) -> str:
    """The axes of a lattice as messages name them: ``rows, cols`` or ``layers, rows, cols``."""
    return ", ".join(("layers", "rows", "cols")[-len(shape):])


def _direction_array(where: str, shape: tuple[int, ...], delta: tuple[int, ...],
                     value: ArrayLike) -> np.ndarray:
    """Float64 ``shape`` of one objective and direction, NaN off the lattice."""
    try:
        raw = np.asarray(value)
        if raw.dtype.kind not in "iuf":  # keep the caller's objects: [1, "x"] stays mixed
            raw = np.asarray(value, dtype=object)
    except ValueError as exc:  # ragged nested lists
        raise GridError(where, f"must be a ({_axes(shape)}) array of numbers") from exc
    if raw.shape != shape:
        noun = "grid" if len(shape) == 2 else "lattice"
        raise GridError(
            where, f"shape {raw.shape} does not match the {noun}'s ({_axes(shape)}) = {shape}"
        )
    on_grid = ~leaves_lattice(shape, delta)
    if raw.dtype.kind in "iuf":
        values = np.where(on_grid, raw.astype(np.float64), np.nan)
        bad = on_grid & ~(np.isfinite(values) & (values >= 0))
        if bad.any():
            at = tuple(np.argwhere(bad)[0])
            check_weight(f"{where}{_entry(at)}", raw[at].item(), GridError)
        return values
    # Objects, strings or booleans: check entry by entry, in row-major order.
    values = np.full(shape, np.nan)
    for at in map(tuple, np.argwhere(on_grid)):
        entry = raw[at]
        values[at] = check_weight(f"{where}{_entry(at)}",
                                  entry.item() if isinstance(entry, np.generic) else entry,
                                  GridError)
    return values


def _entry(index: tuple[int, ...]) -> str:
    """An array entry as a request names it: ``[2][3]``."""
    return "".join(f"[{i}]" for i in index)


# ----------------------------------------------------------------- weights.random

def from_random(
    rows: int,
    cols: int,
    objectives: Sequence[str],
    *,
    low: int,
    high: int,
    seed: int,
    moves: str,
) -> Weights:
    """Seeded integer weights drawn uniformly from ``[low, high]`` for every edge of ``moves``.

    This is how the paper built its 4 x 4 example. The draw is one call to
    ``numpy.random.default_rng(seed).integers`` of shape
    ``(n_directions, n_objectives, rows, cols)``, so a seed always gives the same grid.
    """
    return from_random_nd((rows, cols), DIRECTIONS, objectives, low=low, high=high, seed=seed,
                          moves=moves, move_set=check_moves)


#: Entries converted at a time by :func:`_as_floats_in_place`: 512 KB of work space.
CONVERSION_CHUNK = 1 << 16


def _as_floats_in_place(integers: np.ndarray) -> np.ndarray:
    """The int64 ``integers`` as float64 in their own memory (weights up to 2**53 convert
    exactly): a million-node grid's draw is 32 MB, and ``astype`` would need 32 more. Chunk by
    chunk; numpy reads each chunk before it writes it, as it does for any overlapping copy."""
    floats = integers.view(np.float64)
    source, target = integers.reshape(-1), floats.reshape(-1)
    for start in range(0, source.size, CONVERSION_CHUNK):
        chunk = slice(start, start + CONVERSION_CHUNK)
        target[chunk] = source[chunk]
    return floats


def from_random_nd(
    shape: tuple[int, ...],
    deltas: Mapping[str, tuple[int, ...]],
    objectives: Sequence[str],
    *,
    low: int,
    high: int,
    seed: int,
    moves: str,
    move_set: Callable[[object], tuple[str, ...]],
) -> Weights:
    """:func:`from_random` on any lattice: ``move_set(moves)`` names the directions (checking
    ``moves``), the draw has shape ``(n_directions, n_objectives, *shape)``."""
    if not is_integer(low) or low < 0:
        raise GridError("weights.random.low", f"must be an integer >= 0, got {low!r}")
    if not is_integer(high) or high < low:
        raise GridError(
            "weights.random.high", "must be an integer >= weights.random.low "
            f"({low}), got {high!r}"
        )
    if not is_integer(seed):
        raise GridError("weights.random.seed", f"must be an integer, got {seed!r}")
    if isinstance(objectives, str) or not isinstance(objectives, Sequence) or not objectives:
        raise GridError(
            "weights.random.objectives", f"must be a non-empty list of names, got {objectives!r}"
        )
    names: list[str] = []
    for i, name in enumerate(objectives):
        check_objective_name(f"weights.random.objectives[{i}]", name)
        if name in names:
            raise GridError(f"weights.random.objectives[{i}]", f"duplicate objective {name!r}")
        names.append(name)
    directions = move_set(moves)
    rng = np.random.default_rng(seed)
    draw = _as_floats_in_place(
        rng.integers(low, high, size=(len(directions), len(names), *shape), endpoint=True)
    )
    costs: Costs = {}
    for d, direction in enumerate(directions):
        costs[direction] = draw[d]
        for strip in off_lattice(costs[direction], deltas[direction]):
            strip[...] = np.nan
    return frozen((tuple(names), costs))
