"""A 3-D plan's lattice as the figures read it, in plain arrays: its voxels in metres, the
layers' altitudes, the terrain and which voxels it blocks.

The frame is the mission's: metres east and north of node 1, and altitude above home, where
voxel ``(l, r, c)`` sits at

.. math::

    (\\mathrm{east}, \\mathrm{north}, \\mathrm{alt}) = (-c \\cdot \\mathrm{cell},\\;
    r \\cdot \\mathrm{cell},\\; \\mathrm{base\\_alt} + l \\cdot \\mathrm{layer\\_height})

and the terrain ``terrain_m[r][c]`` is the ground's height above home under node ``(r, c)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from planner.space.grid import terrain_blocked
from planner.space.terrain import ground_under

#: Both 3-D figures draw the ground alike: its surface (or its profile under the curve) light,
#: the voxels it closes and the clearance line above it darker.
GROUND_COLOUR = "#c8b58f"
TERRAIN_COLOUR = "#8c6d46"


def in_space(points: np.ndarray) -> np.ndarray:
    """Float64 ``(n, 3)``: ``points`` ``(n, 2)`` or ``(n, 3)`` with an up column, zero when they
    have none (a lattice of one layer is planned, and its curve built, on the plane)."""
    points = np.asarray(points, dtype=np.float64)
    return np.pad(points, ((0, 0), (0, 3 - points.shape[1])))


@dataclass(frozen=True)
class Lattice:
    """The voxel lattice of a 3-D plan, as both 3-D figures draw it."""

    #: Bool ``(layers, rows, cols)``: voxels no path enters, the terrain's included.
    blocked: np.ndarray
    cell_size_m: float
    layer_height_m: float
    #: Altitude of layer 0 above home, metres.
    base_alt_m: float
    #: Float64 ``(rows, cols)``: the ground's height above home under each node; None for none.
    terrain_m: np.ndarray | None = None
    terrain_clearance_m: float = 0.0

    @property
    def shape(self) -> tuple[int, int, int]:
        """``(layers, rows, cols)``."""
        return self.blocked.shape

    @cached_property
    def layer_altitudes(self) -> np.ndarray:
        """Float64 ``(layers,)``: ``base_alt_m + l * layer_height_m``, lowest first."""
        return self.base_alt_m + np.arange(self.shape[0]) * self.layer_height_m

    @cached_property
    def under_terrain(self) -> np.ndarray:
        """Bool ``(layers, rows, cols)``: the voxels the terrain blocks (below the ground plus
        the clearance), as the planner blocks them; all False without terrain."""
        if self.terrain_m is None:
            return np.zeros(self.shape, dtype=bool)
        return terrain_blocked(self.terrain_m, self.shape[0], self.layer_height_m,
                               self.base_alt_m, self.terrain_clearance_m)

    def voxel_positions(self, mask: np.ndarray) -> np.ndarray:
        """Float64 ``(n, 3)``: east, north, altitude of the voxels where the bool
        ``(layers, rows, cols)`` ``mask`` holds, in id order."""
        layer, row, col = np.nonzero(mask)
        return np.column_stack([-col * self.cell_size_m, row * self.cell_size_m,
                                self.layer_altitudes[layer]])

    def terrain_under(self, east_north: np.ndarray) -> np.ndarray:
        """Float64 ``(m,)``: the ground's height above home under the points ``(m, 2)`` (east,
        north metres), bilinear between the four nodes around each point and held at the
        edge's height beyond the lattice."""
        if self.terrain_m is None:
            raise ValueError("the lattice has no terrain")
        return ground_under(self.terrain_m, self.cell_size_m, east_north)

    def extent(self) -> np.ndarray:
        """Float64 ``(3, 2)``: the east, north and altitude ranges the lattice and its terrain
        fill, with half a voxel around the voxel centres."""
        _, rows, cols = self.shape
        half_cell, half_layer = 0.5 * self.cell_size_m, 0.5 * self.layer_height_m
        low = [self.layer_altitudes[0] - half_layer]
        high = [self.layer_altitudes[-1] + half_layer]
        if self.terrain_m is not None:
            low.append(float(np.min(self.terrain_m)))
            high.append(float(np.max(self.terrain_m)))
        return np.array([[-(cols - 1) * self.cell_size_m - half_cell, half_cell],
                         [-half_cell, (rows - 1) * self.cell_size_m + half_cell],
                         [min(low), max(high)]])
