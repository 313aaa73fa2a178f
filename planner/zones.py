"""Zones on the grid: which nodes and edges an exclusion or inclusion zone closes, and how much of
each edge a cost zone covers.

Zones are shapely polygons in the grid's own metres: node ``(row, col)`` stands at
``x = -col * cell_size_m`` (east), ``y = row * cell_size_m`` (north), as in every planner module.
A circle is a polygon too, drawn so that the rule stays safe: around the true circle for an
exclusion zone, inside it for an inclusion zone, within :data:`CIRCLE_TOLERANCE_M` of it.

The rules, for a node (a point) and an edge (the segment between its two nodes):

- an **exclusion** zone closes it when it comes within ``margin_m`` of the zone (touching the zone
  counts: a margin of 0 closes what meets it);
- the **inclusion** zones close it when it does not lie inside them (inside their union: the
  vehicle may cross from one into another) farther than ``margin_m`` from their boundary (so a
  node on the boundary is closed: the boundary is where the fence is breached);
- a **cost** zone covers a fraction of each edge: the length inside over the length. The zone's
  factor ``f`` for an objective multiplies that objective's weight by ``1 + (f - 1) * fraction``;
  overlapping cost zones multiply.

Only what lies near a zone is tested exactly. A zone's effect is confined to the nodes within
``margin_m`` plus one edge length of it, and there, only the nodes near its boundary (a band as
wide as ``margin_m`` plus one edge) can hold an edge that the zone cuts; every other node and the
edges leaving it are inside or outside as a whole, which one point-in-polygon test decides.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import shapely
from numpy.typing import ArrayLike
from scipy import ndimage

from planner.checks import check_positive, is_number
from planner.errors import ZoneError

ZONE_KINDS = ("exclusion", "inclusion", "cost")

#: How far a circle's polygon may stray from the circle (outward for exclusion, inward for
#: inclusion): a centimetre, far below any GNSS error...
CIRCLE_TOLERANCE_M = 0.01
#: ...up to this many sides, which hold it to 500 m of radius; a larger circle strays at most
#: 1/50,000 of its radius (2 cm at 1 km), still on the safe side, and costs no more to test.
MAX_CIRCLE_SIDES = 512

#: Moves by name, as (drow, dcol): planner.moves.DIRECTIONS or some of them.
Directions = Mapping[str, tuple[int, int]]


@dataclass(frozen=True)
class Zone:
    """One zone: ``name`` says where it came from (``zones[2]``), ``shape`` is in grid metres,
    ``factor`` (cost zones) maps objective names to multipliers."""

    name: str
    kind: str
    shape: shapely.Polygon | shapely.MultiPolygon
    factor: Mapping[str, float] = field(default_factory=dict)


def circle(center: tuple[float, float], radius_m: float, *, outward: bool) -> shapely.Polygon:
    """A regular polygon within :data:`CIRCLE_TOLERANCE_M` of the circle (see
    :data:`MAX_CIRCLE_SIDES`): around it (``outward``, its edges touch the circle) or inside it
    (its vertices on the circle)."""
    # A chord of angle 2a lies r * (1 - cos a) inside the circle.
    half_angle = math.acos(max(-1.0, 1.0 - CIRCLE_TOLERANCE_M / radius_m))
    sides = min(MAX_CIRCLE_SIDES, max(16, math.ceil(math.pi / half_angle)))
    vertex_radius = radius_m / math.cos(math.pi / sides) if outward else radius_m
    angles = np.linspace(0.0, 2.0 * math.pi, sides, endpoint=False)
    return shapely.Polygon(
        np.column_stack((center[0] + vertex_radius * np.cos(angles),
                         center[1] + vertex_radius * np.sin(angles)))
    )


@dataclass(frozen=True)
class Closure:
    """What one zone closes (or the inclusion zones together), over the window of the grid it
    can reach: ``nodes`` bool over the window, ``edges[d]`` the edges leaving its nodes in
    direction ``d``."""

    rows: slice
    cols: slice
    nodes: np.ndarray
    edges: Mapping[str, np.ndarray]

    def closes_node(self, row: int, col: int) -> bool:
        """Whether it closes node ``(row, col)`` of the grid."""
        rows, cols = self.rows, self.cols
        return bool(rows.start <= row < rows.stop and cols.start <= col < cols.stop
                    and self.nodes[row - rows.start, col - cols.start])

    def spread(self, shape: tuple[int, int]) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """The nodes and ``edges[d]`` it closes as bool arrays over the whole ``(rows, cols)``
        grid (False off its window)."""
        nodes = np.zeros(shape, dtype=bool)
        nodes[self.rows, self.cols] = self.nodes
        edges = {}
        for direction, window in self.edges.items():
            edges[direction] = np.zeros(shape, dtype=bool)
            edges[direction][self.rows, self.cols] = window
        return nodes, edges


@dataclass(frozen=True)
class ZoneEffect:
    """What the zones do to a ``rows x cols`` grid.

    ``closed_nodes`` is bool ``(rows, cols)``; ``closed_edges[d]`` bool ``(rows, cols)``, the
    edge leaving each node in direction ``d``; ``cost_factors[d][objective]`` float ``(rows,
    cols)``, the multiplier of that edge's weight (only for the directions and objectives a cost
    zone changes). ``closures[name]`` is each closing zone's own :class:`Closure` (the inclusion
    zones together under ``"inclusion"`` when there are several), so a caller can tell which
    zone shut a way."""

    closed_nodes: np.ndarray
    closed_edges: Mapping[str, np.ndarray]
    cost_factors: Mapping[str, Mapping[str, np.ndarray]]
    closures: Mapping[str, Closure]


@dataclass(frozen=True)
class _Lattice:
    rows: int
    cols: int
    cell: float
    directions: Directions

    @property
    def edge_length(self) -> float:
        """The longest edge: a diagonal when one is allowed."""
        return self.cell * max(math.hypot(dr, dc) for dr, dc in self.directions.values())

    def window(self, bounds: Sequence[float], reach: float) -> tuple[slice, slice]:
        """Rows and columns of the nodes within ``reach`` of the box ``bounds`` (minx, miny,
        maxx, maxy): x = -col * cell, so columns run the other way."""
        minx, miny, maxx, maxy = bounds
        r0 = max(0, math.floor((miny - reach) / self.cell))
        r1 = min(self.rows, math.ceil((maxy + reach) / self.cell) + 1)
        c0 = max(0, math.floor((-maxx - reach) / self.cell))
        c1 = min(self.cols, math.ceil((-minx + reach) / self.cell) + 1)
        return slice(r0, max(r0, r1)), slice(c0, max(c0, c1))

    def xy(self, rows: slice, cols: slice) -> tuple[np.ndarray, np.ndarray]:
        """Node coordinates over a window, each ``(len(rows), len(cols))``."""
        r = np.arange(rows.start, rows.stop, dtype=np.float64)[:, None]
        c = np.arange(cols.start, cols.stop, dtype=np.float64)[None, :]
        return np.broadcast_to(-c * self.cell, (r.size, c.size)), np.broadcast_to(
            r * self.cell, (r.size, c.size))

    def band(self, boundary: shapely.Geometry, rows: slice, cols: slice,
             width: float) -> np.ndarray:
        """Bool over a window: the nodes that may lie within ``width`` of ``boundary``, a
        superset found on the lattice: points sampled along the boundary mark their nearest
        nodes, and a distance transform finds the nodes near a marked one."""
        shape = (rows.stop - rows.start, cols.stop - cols.start)
        spacing = self.cell / 2
        samples = _samples(boundary, spacing)
        r = np.rint(samples[:, 1] / self.cell).astype(np.int64) - rows.start
        c = np.rint(-samples[:, 0] / self.cell).astype(np.int64) - cols.start
        # A node within `width` of the boundary is within width + spacing / 2 of a sample, and a
        # sample within half a cell's diagonal of the node it marks (which may be off the
        # window, by as much as the reach: such marks are kept on a margin around it).
        reach = width + spacing / 2 + self.cell * math.sqrt(0.5)
        pad = math.ceil(reach / self.cell)
        r = np.clip(r, -pad, shape[0] + pad - 1) + pad
        c = np.clip(c, -pad, shape[1] + pad - 1) + pad
        unmarked = np.ones((shape[0] + 2 * pad, shape[1] + 2 * pad), dtype=bool)
        unmarked[r, c] = False
        distance = ndimage.distance_transform_edt(unmarked, sampling=self.cell)
        return distance[pad:pad + shape[0], pad:pad + shape[1]] <= reach


def _samples(boundary: shapely.Geometry, spacing: float) -> np.ndarray:
    """Points ``(n, 2)`` along every line of ``boundary``, no two neighbours farther apart than
    ``spacing``: each segment's ends and evenly spaced points between them."""
    pieces = []
    for line in shapely.get_parts(boundary):
        vertices = shapely.get_coordinates(line)
        starts, ends = vertices[:-1], vertices[1:]
        counts = np.maximum(1, np.ceil(np.hypot(*(ends - starts).T) / spacing)).astype(np.int64)
        segment = np.repeat(np.arange(len(counts)), counts)
        # Offsets 0, 1/n, ..., (n-1)/n within each segment; the last vertex closes the line.
        first = np.repeat(np.cumsum(counts) - counts, counts)
        t = (np.arange(counts.sum()) - first) / counts[segment]
        pieces += [starts[segment] + t[:, None] * (ends - starts)[segment], vertices[-1:]]
    return np.concatenate(pieces)


class _Classifier:
    """One zone's tests over its window of the grid: which nodes lie inside the zone, which near
    its boundary (the band), and for those their exact distance."""

    def __init__(self, lattice: _Lattice, shape: shapely.Geometry, band_width: float,
                 reach: float | None) -> None:
        self.lattice = lattice
        self.band_width = band_width
        shapely.prepare(shape)
        if reach is None:
            self.rows, self.cols = slice(0, lattice.rows), slice(0, lattice.cols)
        else:
            self.rows, self.cols = lattice.window(shape.bounds, reach)
        self.x, self.y = lattice.xy(self.rows, self.cols)
        self.inside = shapely.contains_xy(shape, self.x, self.y)
        self.near = lattice.band(shape.boundary, self.rows, self.cols, band_width)
        self.band_points = shapely.points(self.x[self.near], self.y[self.near])

    def segments(self, step: tuple[int, int], where: np.ndarray) -> np.ndarray:
        """The edges leaving the ``where`` nodes by ``step`` (drow, dcol), as shapely segments."""
        x, y = self.x[where], self.y[where]
        dx, dy = -step[1] * self.lattice.cell, step[0] * self.lattice.cell
        return shapely.linestrings(
            np.stack((np.column_stack((x, y)), np.column_stack((x + dx, y + dy))), axis=1))

    def closure(self, directions: Directions, clearance: Callable[[np.ndarray], np.ndarray],
                off_band: tuple[float, float], closes: Callable[[np.ndarray], np.ndarray],
                margin_m: float) -> Closure:
        """What lies within ``margin_m`` of the forbidden set: the nodes by their clearance (its
        distance to the set: ``clearance`` in the band; off it ``off_band[0]`` inside the zone,
        ``off_band[1]`` outside, a lower bound) and the edges by the clearance of their ends,
        with the exact test ``closes`` only where the ends cannot decide.

        A point of an edge of length l is within l of both ends, so the edge's clearance lies
        between ``(c_a + c_b - l) / 2`` and ``min(c_a, c_b)``. An edge and its reverse are one
        segment: a direction whose reverse is done takes its answer, shifted by one move (the
        window reaches an edge farther than the zone can, so an edge leaving it is open)."""
        clear = np.where(self.inside, *off_band)
        clear[self.near] = clearance(self.band_points)
        nodes = clear <= margin_m
        edges: dict[str, np.ndarray] = {}
        done = {step: direction for direction, step in directions.items()}
        for direction, step in directions.items():
            reverse = done.get((-step[0], -step[1]))
            if reverse in edges:
                edges[direction] = _ahead(edges[reverse], step, fill=False)
                continue
            length = self.lattice.cell * math.hypot(*step)
            ahead = _ahead(clear, step, fill=self.band_width)
            closed = np.minimum(clear, ahead) <= margin_m
            unsure = ~closed & ((clear + ahead - length) / 2 <= margin_m)
            if unsure.any():
                closed[unsure] = closes(self.segments(step, unsure))
            edges[direction] = closed
        return Closure(self.rows, self.cols, nodes, edges)

    def fraction(self, step: tuple[int, int], shape: shapely.Geometry) -> np.ndarray:
        """Per window node: the fraction of the edge leaving it by ``step`` inside ``shape``."""
        result = self.inside.astype(np.float64)
        segments = self.segments(step, self.near)
        result[self.near] = shapely.length(shapely.intersection(segments, shape)) / \
            shapely.length(segments)
        return result


def _ahead(values: np.ndarray, step: tuple[int, int], fill: float) -> np.ndarray:
    """``out[r, c] = values[r + drow, c + dcol]``, ``fill`` off the window."""
    rows, cols = values.shape
    drow, dcol = step
    out = np.full_like(values, fill)
    out[max(0, -drow):rows - max(0, drow), max(0, -dcol):cols - max(0, dcol)] = (
        values[max(0, drow):rows + min(0, drow), max(0, dcol):cols + min(0, dcol)]
    )
    return out


# GEOS raises floating-point flags inside its own distance computations (on near-parallel
# segments) whose results are right; numpy would report each flag as a RuntimeWarning.
@np.errstate(divide="ignore", invalid="ignore")
def zone_effect(rows: int, cols: int, cell_size_m: float, directions: Directions,
                zones: Sequence[Zone], margin_m: float = 0.0,
                max_window_nodes: int | None = None) -> ZoneEffect:
    """What ``zones`` do to the grid's nodes and to its edges in ``directions`` (see the module
    docstring for the rules).

    Each zone is tested over the window of nodes it can reach (the inclusion zones together over
    the whole grid): the work and the memory grow with the windows' sizes, so with
    ``max_window_nodes`` a request whose windows hold more nodes in all is refused with a
    :class:`ZoneError` before any is tested."""
    lattice = _Lattice(rows, cols, cell_size_m, directions)
    band = margin_m + lattice.edge_length
    if max_window_nodes is not None:
        check_windows(rows, cols, cell_size_m, directions, zones, margin_m, max_window_nodes)
    closures: dict[str, Closure] = {}
    for zone in zones:
        if zone.kind == "exclusion":
            shape = zone.shape
            reach = _reach("exclusion", lattice, band)
            closures[zone.name] = _Classifier(lattice, shape, band, reach=reach).closure(
                directions,
                clearance=lambda g, shape=shape: shapely.distance(g, shape),
                off_band=(0.0, band),
                closes=lambda g, shape=shape: shapely.dwithin(g, shape, margin_m),
                margin_m=margin_m,
            )
    inclusions = [zone for zone in zones if zone.kind == "inclusion"]
    if inclusions:
        union = shapely.union_all([zone.shape for zone in inclusions])
        boundary = union.boundary
        shapely.prepare(boundary)

        def clearance(points: np.ndarray) -> np.ndarray:
            return np.where(shapely.within(points, union), shapely.distance(points, boundary), 0)

        def closes(segments: np.ndarray) -> np.ndarray:
            return ~shapely.within(segments, union) | shapely.dwithin(segments, boundary,
                                                                      margin_m)

        name = inclusions[0].name if len(inclusions) == 1 else "inclusion"
        # Over the whole grid: a node off the union's window is outside it.
        closures[name] = _Classifier(lattice, union, band, reach=None).closure(
            directions, clearance, off_band=(band, 0.0), closes=closes, margin_m=margin_m)

    closed_nodes = np.zeros((rows, cols), dtype=bool)
    closed_edges = {d: np.zeros((rows, cols), dtype=bool) for d in directions}
    for closure in closures.values():
        closed_nodes[closure.rows, closure.cols] |= closure.nodes
        for d, closed in closure.edges.items():
            closed_edges[d][closure.rows, closure.cols] |= closed

    cost_factors: dict[str, dict[str, np.ndarray]] = {}
    for zone in (zone for zone in zones if zone.kind == "cost"):
        test = _Classifier(lattice, zone.shape, lattice.edge_length,
                           reach=_reach("cost", lattice, band))
        for d, step in directions.items():
            fraction = test.fraction(step, zone.shape)
            for objective, factor in zone.factor.items():
                multiplier = cost_factors.setdefault(d, {}).setdefault(
                    objective, np.ones((rows, cols)))
                multiplier[test.rows, test.cols] *= 1.0 + (factor - 1.0) * fraction
    return ZoneEffect(closed_nodes, closed_edges, cost_factors, closures)


def _reach(kind: str, lattice: _Lattice, band: float) -> float | None:
    """How far from its bounds a zone of ``kind`` is tested (None: over the whole grid)."""
    if kind == "exclusion":
        # One edge beyond the band: every edge that leaves the window is open.
        return band + lattice.edge_length
    return None if kind == "inclusion" else lattice.edge_length


def check_windows(rows: int, cols: int, cell_size_m: float, directions: Directions,
                  zones: Sequence[Zone], margin_m: float, limit: int) -> None:
    """Refuse, with a :class:`ZoneError` naming ``zones``, zones whose windows (the nodes each
    is tested over by :func:`zone_effect` with these arguments) hold more than ``limit`` nodes
    in all. It tests nothing: a caller that applies the zones in groups checks them all first."""
    lattice = _Lattice(rows, cols, cell_size_m, directions)
    band = margin_m + lattice.edge_length
    total = rows * cols if any(z.kind == "inclusion" for z in zones) else 0
    for zone in zones:
        reach = _reach(zone.kind, lattice, band)
        if reach is not None:
            window_rows, window_cols = lattice.window(zone.shape.bounds, reach)
            total += (window_rows.stop - window_rows.start) * \
                (window_cols.stop - window_cols.start)
    if total > limit:
        raise ZoneError("zones", f"cover {total} grid nodes in all (a zone counts every node "
                        f"near its bounding box), more than the limit of {limit}")


def check_factors(zones: Sequence[Zone], objectives: Sequence[str],
                  lattice: str = "grid") -> None:
    """Refuse, with a :class:`ZoneError` naming ``zones[i].factor.<objective>``, a cost zone
    whose factor names none of ``objectives`` (those of the ``lattice``, as messages call it)."""
    for zone in zones:
        for objective in zone.factor:
            if objective not in objectives:
                raise ZoneError(f"{zone.name}.factor.{objective}", f"not an objective of the "
                                f"{lattice}; it has {', '.join(objectives)}")


def polygon_zone(name: str, kind: str, vertices: ArrayLike,
                 factor: Mapping[str, float] | None = None) -> Zone:
    """A zone from its outline ``vertices`` ``(n, 2)`` in grid metres (closed or not); raises
    :class:`ZoneError` naming ``name`` for fewer than 3 distinct vertices or an outline that
    crosses itself."""
    points = np.asarray(vertices, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2 or not np.isfinite(points).all():
        raise ZoneError(name, "a polygon is a list of [x, y] pairs of finite numbers")
    if len(np.unique(points, axis=0)) < 3:
        raise ZoneError(name, f"a polygon needs at least 3 distinct vertices, got {len(points)}")
    shape = shapely.Polygon(points)
    if not shapely.is_valid(shape):
        raise ZoneError(name, f"the polygon is not valid: {shapely.is_valid_reason(shape)}")
    return Zone(name, _kind(name, kind), shape, _factor(name, kind, factor))


def circle_zone(name: str, kind: str, center: tuple[float, float], radius_m: float,
                factor: Mapping[str, float] | None = None) -> Zone:
    """A circular zone, drawn as a polygon on the safe side of the circle (see :func:`circle`);
    raises :class:`ZoneError` naming ``name`` for a radius that is not finite and > 0."""
    radius_m = check_positive(f"{name}.radius_m", radius_m, ZoneError)
    kind = _kind(name, kind)
    return Zone(name, kind, circle(center, radius_m, outward=kind != "inclusion"),
                _factor(name, kind, factor))


def _kind(name: str, kind: object) -> str:
    if kind not in ZONE_KINDS:
        raise ZoneError(f"{name}.kind", f"must be one of {', '.join(ZONE_KINDS)}, got {kind!r}")
    return str(kind)


def _factor(name: str, kind: str, factor: Mapping[str, float] | None) -> Mapping[str, float]:
    """A cost zone's multipliers, each finite and >= 0; other kinds take none."""
    if kind != "cost":
        if factor:
            raise ZoneError(f"{name}.factor", f"only a cost zone has a factor, not {kind!r}")
        return {}
    if not factor:
        raise ZoneError(f"{name}.factor", "a cost zone multiplies at least one objective")
    for objective, value in factor.items():
        if not is_number(value) or not math.isfinite(value) or value < 0:
            raise ZoneError(f"{name}.factor.{objective}", f"must be finite and >= 0, got {value!r}")
    return {objective: float(value) for objective, value in factor.items()}
