"""The forms a request gives a grid's edge weights in, read into the grid's cost arrays.

Three forms (the request's ``weights.edges``, ``weights.arrays`` and ``weights.random``), each
read by one function here into ``(objectives, costs)``: the objective names in order, and per
direction a float64 array ``(n_objectives, rows, cols)`` whose ``[k, r, c]`` entry is objective
``k`` of the edge leaving node ``(r, c)`` in that direction, NaN where there is no such edge
(:class:`planner.grid.Grid` describes the arrays). Every check names the field of the request
JSON at fault (``weights.edges[3].cost.time: must be finite and >= 0, got nan``), the first
that fails in reading order; :class:`~planner.grid.Grid` then checks the arrays as a whole.

>>> objectives, costs = from_edges(1, 2, [(1, 2, {"distance": 3})])
>>> objectives, costs["W"].tolist()
(('distance',), [[[3.0, nan]]])
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from planner.checks import check_weight, is_integer
from planner.errors import GridError
from planner.moves import (
    DELTA_TO_DIRECTION,
    DIRECTION_ORDER,
    DIRECTIONS,
    check_moves,
    inside,
    node_rc,
    off_grid,
)

#: Objective names the solver gives a meaning of its own, so a weight may not use them.
RESERVED_OBJECTIVES = ("combined", "pareto")

Costs = dict[str, np.ndarray]
#: The paper's matrix form: ``(from_id, to_id, costs)`` triples, or ``(from_id, to_id) -> costs``.
Edges = (Iterable[tuple[int, int, Mapping[str, float]]]
         | Mapping[tuple[int, int], Mapping[str, float]])
#: What each form reads: the objective names in order, and the cost arrays by direction.
Weights = tuple[tuple[str, ...], Costs]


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
    if isinstance(blocked, str | bytes) or not isinstance(blocked, Iterable):
        raise GridError("blocked", f"must be a list of node ids, got {blocked!r}")
    mask = np.zeros((rows, cols), dtype=bool)
    for i, node_id in enumerate(blocked):
        mask[node_rc(rows, cols, f"blocked[{i}]", node_id)] = True
    return mask


# ----------------------------------------------------------------- weights.edges

def from_edges(rows: int, cols: int, edges: Edges) -> Weights:
    """The paper's matrix form: ``edges[(1, 2)] = {"distance": 2, "time": 3}``.

    ``edges`` is a mapping ``(from_id, to_id) -> costs`` or an iterable of
    ``(from_id, to_id, costs)``; ids are 1-based. Every edge joins a node to one of its eight
    neighbours and carries every objective that any edge carries (their order of first
    appearance is the objectives' order). Edges not listed do not exist.
    """
    items = _edge_items(edges)
    names: dict[str, None] = {}  # objective names in order of first appearance
    for _, _, cost in items:
        if _is_mapping(cost):
            names.update(dict.fromkeys(cost))
    objectives = tuple(names)
    names_ok = all(is_objective_name(name) for name in objectives)
    index = {name: k for k, name in enumerate(objectives)}
    # Per direction: flat indices into its (n_objectives, rows, cols) array, and the weights.
    slots: dict[str, tuple[list[int], list[float]]] = {}
    seen: dict[tuple[Any, Any], int] = {}
    for i, (source, target, cost) in enumerate(items):
        direction, r1, c1, weights = _checked_edge(rows, cols, objectives, names_ok, seen, i,
                                                   source, target, cost)
        seen[source, target] = i
        positions, values = slots.setdefault(direction, ([], []))
        node = r1 * cols + c1
        positions.extend(index[name] * rows * cols + node for name in cost)
        values.extend(weights)
    costs: Costs = {}
    if objectives:  # every cost empty: no arrays, and the grid names the error
        for direction, (positions, values) in slots.items():
            costs[direction] = np.full((len(objectives), rows, cols), np.nan)
            costs[direction].put(positions, values)
    return objectives, costs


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


def _checked_edge(rows: int, cols: int, objectives: tuple[str, ...], names_ok: bool,
                  seen: Mapping[tuple[Any, Any], int], i: int, source: Any, target: Any,
                  cost: Any) -> tuple[str, int, int, list[float]]:
    """``(direction, row, col, weights in cost order)`` of edge ``i``, every check in order:
    :class:`GridError` naming the field that fails first.

    ``objectives`` are the names of every edge's cost: with ``names_ok`` (all of them valid)
    this edge's names are valid too, and it carries every objective when it carries as many.
    """
    where = f"weights.edges[{i}]"
    r1, c1 = node_rc(rows, cols, f"{where}.from", source)
    r2, c2 = node_rc(rows, cols, f"{where}.to", target)
    direction = DELTA_TO_DIRECTION.get((r2 - r1, c2 - c1))
    if direction is None:
        raise GridError(
            f"{where}.to", f"node {target} is not a neighbour of node {source} "
            "(an edge joins a node to one of its 8 neighbours)"
        )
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
    weights = [check_weight(f"{where}.cost.{name}", value, GridError)
               for name, value in cost.items()]
    return direction, r1, c1, weights


# ----------------------------------------------------------------- weights.arrays

def from_arrays(
    rows: int, cols: int, arrays: Mapping[str, Mapping[str, ArrayLike]]
) -> Weights:
    """``arrays[objective][direction]``, each of shape ``(rows, cols)``.

    Entry ``[r][c]`` is the cost of leaving node ``(r, c)`` in that direction; entries whose
    edge would leave the grid are ignored (they may be anything, including None or NaN). Every
    objective must give the same directions; every other entry must be finite and >= 0.
    """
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
            values = _direction_array(f"{where}.{direction}", rows, cols, direction,
                                      per_direction[direction])
            if direction not in costs:
                costs[direction] = np.full((len(objectives), rows, cols), np.nan)
            costs[direction][k] = values
    return objectives, costs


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
            where, f"shape {raw.shape} does not match the grid's (rows, cols) = {(rows, cols)}"
        )
    on_grid = inside(rows, cols, direction)
    if raw.dtype.kind in "iuf":
        values = np.where(on_grid, raw.astype(np.float64), np.nan)
        bad = on_grid & ~(np.isfinite(values) & (values >= 0))
        if bad.any():
            r, c = np.argwhere(bad)[0]
            check_weight(f"{where}[{r}][{c}]", raw[r, c].item(), GridError)
        return values
    # Objects, strings or booleans: check entry by entry, in row-major order.
    values = np.full((rows, cols), np.nan)
    for r, c in np.argwhere(on_grid):
        entry = raw[r, c]
        values[r, c] = check_weight(f"{where}[{r}][{c}]",
                                    entry.item() if isinstance(entry, np.generic) else entry,
                                    GridError)
    return values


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
    directions = check_moves(moves)
    rng = np.random.default_rng(seed)
    draw = rng.integers(low, high, size=(len(directions), len(names), rows, cols),
                        endpoint=True).astype(np.float64)
    costs: Costs = {}
    for d, direction in enumerate(directions):
        costs[direction] = draw[d]
        for strip in off_grid(costs[direction], direction):
            strip[...] = np.nan
    return tuple(names), costs
