"""Zones on the voxel lattice: a zone's footprint on the map (a :class:`planner.zones.Zone`)
acting between two altitudes, its *band*.

A zone's band ``(floor, ceiling)`` is in metres above home, ``-inf`` / ``+inf`` where the
request gives no ``floor_m`` / ``ceiling_m`` (from the ground up / without top). Voxel
``(l, r, c)`` flies at ``z_l = base_alt_m + l * layer_height_m`` above home. An exclusion or
inclusion zone's band is widened by the margin, ``[floor - margin_m, ceiling + margin_m]``: the
margin is a distance kept from a forbidden space, up and down as across. A cost zone's band is
not (it forbids nothing, and on the plane it takes no margin either).

The zones are first applied to the plane (:func:`planner.zones.zone_effect`, once per group of
zones sharing a band, in the plane's directions), then each group is folded into the lattice:

- voxel ``(l, r, c)`` is closed when the plane's node ``(r, c)`` is and ``z_l`` lies in the band;
- a planar edge (``N`` ... ``SE``) leaving a voxel of a band layer is closed where the plane's
  edge is (which it is when either end's node is);
- an edge that changes layer (``U``, ``D``, ``NU`` ... ``SED``) climbs through the altitudes
  between its ends, ``[min(z_l, z_l'), max(z_l, z_l')]``; it is closed when that span meets the
  band and its planar part is closed on the plane (a pure ``U`` / ``D`` edge: its node). This is
  on the safe side: the whole footprint of the edge counts although the edge lies within the
  band over part of its length only, so a band thinner than a layer still closes the edges that
  climb through it;
- a cost zone's factors multiply the planar edges of its band layers, and the edges climbing
  through its band by the factor of their planar part (the fraction of the ground track inside
  the zone, the plane's rule). A pure vertical edge is not made dearer: a cost zone prices
  travel across an area (time, risk, noise over the ground it covers), and an edge that climbs
  in place covers no ground; pricing it would make climbing out of the zone dearer than
  flying on through it.

Inclusion zones take no band: outside them every layer is closed, as on the plane.

The 3-D arrays are built once: each group's plane effect is folded into them at once, so the
memory is that of the lattice (one copy of its weights, a bool per voxel and edge) whatever the
number of zones.

The curve flown between the voxels is checked against the banded exclusion zones by
:func:`banded_violations` (the zones without a band keep to :func:`planner.fly_clear`, which
measures on the map).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from functools import partial

import numpy as np
import shapely

from planner.clearance import Violation, check_samples, chord_deviation
from planner.errors import ZoneError
from planner.moves import DIRECTIONS
from planner.space.grid import SpaceGrid
from planner.space.moves import DIRECTIONS_3D, check_moves_3d, leaves_lattice, node_lrc
from planner.tiebreak import CurveReport
from planner.zoned_grid import (
    Deltas,
    check_zoned_endpoints,
    closes_alone,
    find_sealing_zone,
    first_closing,
)
from planner.zones import Closure, Zone, ZoneEffect, check_factors, check_windows, zone_effect

#: A zone's altitudes above home, ``(floor, ceiling)``; unbounded below and above by default.
Band = tuple[float, float]
UNBOUNDED: Band = (-math.inf, math.inf)

#: The plane's move of each lattice move: ``NWU`` -> ``NW``, ``U`` -> None (none).
_PLANAR = {name: next((p for p, step in DIRECTIONS.items() if step == delta[1:]), None)
           for name, delta in DIRECTIONS_3D.items()}


@dataclass(frozen=True)
class BandEffect:
    """What the zones sharing one ``band`` do to the plane (:func:`planner.zones.zone_effect`)."""

    band: Band
    effect: ZoneEffect


@dataclass(frozen=True)
class SpaceEffect:
    """What the zones do to the lattice: ``closed_nodes`` bool ``(layers, rows, cols)`` (the
    voxels), ``closed_edges[d]`` bool ``(layers, rows, cols)`` (the edges leaving each voxel in
    direction ``d`` that stay on the lattice), and each band's effect on the plane (``groups``),
    which names the zones."""

    closed_nodes: np.ndarray
    closed_edges: Mapping[str, np.ndarray]
    groups: tuple[BandEffect, ...]


@dataclass(frozen=True)
class _Altitudes:
    """The lattice's layer altitudes ``z`` (metres above home, ``layer_height_m`` apart) and the
    tests against a band."""

    z: np.ndarray
    layer_height_m: float

    def meets(self, band: Band, dlayer: int = 0) -> np.ndarray:
        """Bool per layer: the altitudes an edge from layer ``l`` to ``l + dlayer`` climbs
        through meet the band, ends included (``dlayer`` 0: ``z_l`` lies in it; an edge leaving
        the lattice is never travelled, whatever the answer)."""
        other = self.z + dlayer * self.layer_height_m
        return (np.minimum(self.z, other) <= band[1]) & (np.maximum(self.z, other) >= band[0])


def _widened(band: Band, margin_m: float) -> Band:
    return band[0] - margin_m, band[1] + margin_m


@dataclass(frozen=True)
class ZonedSpace:
    """``grid``: ``original`` with what ``zones`` (each between its ``bands`` entry's altitudes)
    do to it applied (see :func:`apply_space_zones`)."""

    original: SpaceGrid
    grid: SpaceGrid
    zones: tuple[Zone, ...]
    bands: tuple[Band, ...]
    base_alt_m: float
    margin_m: float
    effect: SpaceEffect

    @property
    def unbanded_zones(self) -> tuple[Zone, ...]:
        """The zones without altitude bounds: on the map, at every altitude (what
        :func:`planner.fly_clear` keeps the curve clear of)."""
        return tuple(zone for zone, band in zip(self.zones, self.bands, strict=True)
                     if band == UNBOUNDED)

    @property
    def banded_exclusions(self) -> tuple[str, ...]:
        """The names of the exclusion zones with altitude bounds: no MAVLink fence holds them."""
        return tuple(zone.name for zone, band in zip(self.zones, self.bands, strict=True)
                     if zone.kind == "exclusion" and band != UNBOUNDED)

    def _altitudes(self) -> _Altitudes:
        return _layer_altitudes(self.original, self.base_alt_m)

    def _closures(self) -> Iterator[tuple[str, Band, Closure]]:
        """Each closing zone's (or the inclusion zones') name, widened band and closure."""
        for group in self.effect.groups:
            for name, closure in group.effect.closures.items():
                yield name, _widened(group.band, self.margin_m), closure

    def closing_zone(self, node_id: int) -> str | None:
        """The first zone that closes voxel ``node_id``, or None."""
        layer, r, c = node_lrc(*self.grid.shape, "node", node_id)
        z = self._altitudes().z[layer]
        return first_closing(((name, closure) for name, band, closure in self._closures()
                              if band[0] <= z <= band[1]), r, c)

    def check_endpoints(self, start: int, goal: int) -> None:
        """Raise :class:`ZoneError` naming the zone that closes the start or the goal voxel."""
        check_zoned_endpoints(self.closing_zone, start, goal,
                              "the margin counts, across and up and down")

    def sealing_zone(self, start: int, goal: int, moves: str) -> str | None:
        """The zone that alone keeps the goal out of the start's reach, or None (the goal is
        reached, the lattice itself keeps it away, or no zone does it alone): the rule of
        :meth:`planner.ZonedGrid.sealing_zone` (:func:`planner.zoned_grid.find_sealing_zone`),
        on the lattice, a zone closing what its closure closes on the plane within its band."""
        original = self.original
        deltas = {d: DIRECTIONS_3D[d] for d in check_moves_3d(moves) if d in original.edge_costs}
        altitudes = self._altitudes()
        closing = {name: partial(self._closing_alone, band, closure, deltas, altitudes)
                   for name, band, closure in self._closures()}
        return find_sealing_zone(original, self.grid, start, goal, deltas, closing)

    def _closing_alone(self, band: Band, closure: Closure, deltas: Deltas,
                       altitudes: _Altitudes) -> dict[str, np.ndarray]:
        """Per direction of ``deltas``, bool ``(layers, rows, cols)``: the edges one zone closes
        alone (the edge itself, the voxel it leaves or the voxel it leads to)."""
        shape = self.original.shape
        nodes, edges = closure.spread(shape[1:])
        voxels = np.zeros(shape, dtype=bool)
        closed = {d: np.zeros(shape, dtype=bool) for d in deltas}
        _fold(voxels, closed, nodes, edges, band, altitudes)
        return closes_alone(voxels, closed, deltas)


def apply_space_zones(grid: SpaceGrid, zones: Sequence[Zone], bands: Sequence[Band],
                      base_alt_m: float, margin_m: float = 0.0,
                      max_window_nodes: int | None = None) -> ZonedSpace:
    """``grid`` with what ``zones`` close between their ``bands`` (``bands[i]`` = ``(floor,
    ceiling)`` of ``zones[i]`` above home, ``-inf`` / ``+inf`` without) removed and the weights
    under cost zones multiplied (see the module docstring); layer 0 at ``base_alt_m`` above
    home. Raises :class:`ZoneError` naming ``zones[i].floor_m`` for a band whose floor is not
    below its ceiling or for an inclusion zone with a band, ``zones[i].factor.<objective>`` for
    an objective the lattice does not have. ``max_window_nodes`` holds the windows of all the
    zones together, whatever their bands (:func:`planner.zones.check_windows`, checked before
    any zone is tested; each group of zones sharing a band is then tested over its windows)."""
    if len(bands) != len(zones):
        raise ZoneError("zones", f"{len(zones)} zones but {len(bands)} altitude bands")
    checked = tuple(_check_band(zone, band) for zone, band in zip(zones, bands, strict=True))
    groups: dict[Band, list[Zone]] = {}
    for zone, band in zip(zones, checked, strict=True):
        groups.setdefault(band, []).append(zone)
    check_factors(zones, grid.objectives, "lattice")
    planar = {p: DIRECTIONS[p] for p in (_PLANAR[d] for d in grid.edge_costs) if p is not None}
    # The nodes alone (a lattice of U and D only): zone_effect sizes its windows by a move.
    planar = planar or {"N": DIRECTIONS["N"]}
    if max_window_nodes is not None:
        check_windows(grid.rows, grid.cols, grid.cell_size_m, planar, zones, margin_m,
                      max_window_nodes)
    altitudes = _layer_altitudes(grid, base_alt_m)
    if max_window_nodes is not None:
        _check_band_work(grid, groups, altitudes, margin_m, max_window_nodes)
    voxels = np.zeros(grid.shape, dtype=bool)
    closed = {d: np.zeros(grid.shape, dtype=bool) for d in grid.edge_costs}
    costs = {d: array.copy() for d, array in grid.edge_costs.items()}
    effects = []
    for band, members in groups.items():
        effect = zone_effect(grid.rows, grid.cols, grid.cell_size_m, planar, members, margin_m)
        effects.append(BandEffect(band, effect))
        _fold(voxels, closed, effect.closed_nodes, effect.closed_edges,
              _widened(band, margin_m), altitudes)
        _price(costs, grid.objectives, effect, band, altitudes)
    for d, array in costs.items():
        if np.isinf(array).any():
            raise ZoneError("zones", "the cost factors multiply weights beyond the largest float")
        closed[d] &= ~leaves_lattice(grid.shape, DIRECTIONS_3D[d])
        array[:, closed[d]] = np.nan
    zoned = SpaceGrid(grid.layers, grid.rows, grid.cols, grid.objectives, costs,
                      grid.blocked | voxels, grid.cell_size_m, grid.layer_height_m)
    return ZonedSpace(grid, zoned, tuple(zones), checked, float(base_alt_m), float(margin_m),
                      SpaceEffect(voxels, closed, tuple(effects)))


def _check_band_work(grid: SpaceGrid, groups: Mapping[Band, Sequence[Zone]],
                     altitudes: _Altitudes, margin_m: float, limit: int) -> None:
    """Refuse, with a :class:`ZoneError` naming ``zones``, bands whose folding would cost more
    than ``limit`` voxels: each band is folded into every layer it meets (and the edges that
    climb into it), over the whole plane, so many bands cost that many times the lattice
    although their zones' windows are small."""
    voxels = 0
    for band in groups:
        widened = _widened(band, margin_m)
        touched = altitudes.meets(widened, 1) | altitudes.meets(widened, -1)
        voxels += max(1, int(touched.sum())) * grid.rows * grid.cols
    if voxels > limit:
        raise ZoneError("zones", f"their {len(groups)} altitude bands cover {voxels} voxels in "
                        f"all (a band counts every voxel of each layer it meets), more than the "
                        f"limit of {limit}; give zones that may share a band the same floor_m "
                        "and ceiling_m")


def _check_band(zone: Zone, band: Band) -> Band:
    """``band`` as floats, checked: floor below ceiling, none for an inclusion zone."""
    floor, ceiling = float(band[0]), float(band[1])
    if math.isnan(floor) or math.isnan(ceiling) or floor >= ceiling:
        raise ZoneError(f"{zone.name}.floor_m", f"must be below the ceiling, {ceiling:g} m; "
                        f"got {floor:g} m")
    if zone.kind == "inclusion" and (floor, ceiling) != UNBOUNDED:
        raise ZoneError(f"{zone.name}.floor_m", "an inclusion zone takes no altitude bounds: "
                        "its fence holds at every altitude")
    return floor, ceiling


def _layer_altitudes(grid: SpaceGrid, base_alt_m: float) -> _Altitudes:
    return _Altitudes(base_alt_m + np.arange(grid.layers) * grid.layer_height_m,
                      grid.layer_height_m)


def _fold(voxels: np.ndarray, closed: Mapping[str, np.ndarray], nodes: np.ndarray,
          edges: Mapping[str, np.ndarray], band: Band, altitudes: _Altitudes) -> None:
    """Fold what closes on the plane (``nodes`` and ``edges[planar direction]``, bool ``(rows,
    cols)``) between the altitudes of ``band`` into the lattice's ``voxels`` and ``closed[d]``
    (bool ``(layers, rows, cols)``, in place), by the rules of the module docstring."""
    voxels[altitudes.meets(band)] |= nodes
    for d, out in closed.items():
        planar = _PLANAR[d]
        out[altitudes.meets(band, DIRECTIONS_3D[d][0])] |= nodes if planar is None else \
            edges[planar]


def _price(costs: Mapping[str, np.ndarray], objectives: Sequence[str], effect: ZoneEffect,
           band: Band, altitudes: _Altitudes) -> None:
    """Multiply ``costs[d]`` (``(K, layers, rows, cols)``, in place) by the cost factors of the
    plane's ``effect`` on the edges within ``band`` (module docstring; not the vertical ones)."""
    for d, array in costs.items():
        planar = _PLANAR[d]
        if planar is None:
            continue
        layers = altitudes.meets(band, DIRECTIONS_3D[d][0])
        for objective, factor in effect.cost_factors.get(planar, {}).items():
            array[objectives.index(objective), layers] *= factor


# GEOS raises floating-point flags inside its own distance computations (on near-parallel
# segments) whose results are right; numpy would report each flag as a RuntimeWarning.
@np.errstate(divide="ignore", invalid="ignore")
def banded_violations(report: CurveReport, zones: Sequence[Zone], bands: Sequence[Band], *,
                      base_alt_m: float, cell_size_m: float, margin_m: float = 0.0
                      ) -> tuple[Violation, ...]:
    """The banded exclusion zones (``bands[i]`` not unbounded) that ``report``'s 3-D curve
    (east, north, up above layer 0) cuts into, nearest first.

    The curve is measured on its clearance samples (:func:`planner.clearance.check_samples`),
    the chords between them within ``d`` of it (:func:`planner.clearance.chord_deviation`). A
    chord counts for a zone when the altitudes it spans (``base_alt_m + up``) meet the band
    widened by ``margin_m + d``; the zone is violated when such a chord's footprint comes within
    ``margin_m + d`` of the zone on the map. ``clearance_m`` is that horizontal distance less
    ``d`` (0 inside), ``at_m`` the arc length of the nearest point."""
    banded = [(zone, band) for zone, band in zip(zones, bands, strict=True)
              if zone.kind == "exclusion" and band != UNBOUNDED]
    if not banded:
        return ()
    samples = check_samples(report.curve, cell_size_m)
    deviation = chord_deviation(report, samples)
    position, s = samples.position, samples.s
    up = position[:, 2] if position.shape[1] > 2 else np.zeros(len(position))
    z = base_alt_m + up
    low, high = np.minimum(z[:-1], z[1:]), np.maximum(z[:-1], z[1:])
    footprint = shapely.linestrings(np.stack((position[:-1, :2], position[1:, :2]), axis=1))
    found = []
    for zone, (floor, ceiling) in banded:
        reach = margin_m + deviation
        chords = np.flatnonzero((low <= ceiling + reach) & (high >= floor - reach))
        if chords.size == 0:
            continue
        distance = shapely.distance(footprint[chords], zone.shape)
        nearest = int(np.argmin(distance))
        clearance = max(0.0, float(distance[nearest]) - deviation)
        if clearance <= margin_m:
            found.append(Violation(zone.name, zone.kind, clearance,
                                   _arc_at(footprint, s, int(chords[nearest]), zone.shape)))
    return tuple(sorted(found, key=lambda v: v.clearance_m))


def _arc_at(footprint: np.ndarray, s: np.ndarray, index: int, shape: shapely.Geometry) -> float:
    """The arc length of chord ``index``'s point nearest ``shape`` (its footprint's point,
    carried to the chord's arc length in proportion)."""
    start, end = shapely.get_coordinates(footprint[index])
    nearest = shapely.get_coordinates(shapely.shortest_line(footprint[index], shape))[0]
    across = float(np.hypot(*(end - start)))
    t = float(np.hypot(*(nearest - start))) / across if across > 0 else 0.0
    return float(s[index] + t * (s[index + 1] - s[index]))
