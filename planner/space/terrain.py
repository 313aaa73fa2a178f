"""The flown curve over the terrain: how high above the ground it stays, and where it comes
nearer than the clearance the lattice was planned with.

The lattice keeps the clearance at its voxels (every voxel below the ground plus the clearance
is blocked), but a curve flies between the voxels and cuts their corners, so the curve itself is
measured. The ground under a point is the terrain interpolated bilinearly between the four
nodes around it (held at the edge's height beyond the lattice):

.. math::

    g(e, n) = \\mathrm{bilinear}(\\mathrm{terrain\\_m})(n / s, -e / s)

with :math:`s` the cell size. The curve is measured at the clearance samples
(:func:`planner.clearance.check_samples`, at most an eighth of a cell apart): its height above
the ground there, less the chord deviation (how far the curve strays from the chords between
samples). Between two samples the bilinear ground rises at most its slope
(:func:`ground_slope`) times half their spacing above the higher of them; that is not taken off
(the tests hold the measured height to it), so a curve flying exactly at the clearance over a
node, where the lattice keeps it, is not refused for the model's slope.

>>> from planner.tiebreak import CurveReport
>>> report = CurveReport([[0.0, 0.0, 10.0], [-20.0, 0.0, 10.0]], "bezier", cell_size_m=10.0)
>>> check = terrain_clearance(report, [[0.0, 4.0, 0.0]], base_alt_m=20.0, cell_size_m=10.0,
...                           clearance_m=10.0)
>>> round(check.min_height_m, 9), round(check.at_m, 9), check.ok
(26.0, 10.0, True)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.ndimage import map_coordinates

from planner.clearance import Violation, check_samples, chord_deviation, flagged_runs
from planner.tiebreak import CurveReport


def ground_under(terrain_m: ArrayLike, cell_size_m: float, east_north: ArrayLike) -> np.ndarray:
    """Float64 ``(m,)``: the ground's height above home under the points ``(m, 2)`` (east,
    north metres of node 1), bilinear between the nodes around each point (module docstring)."""
    points = np.asarray(east_north, dtype=np.float64)
    row, col = points[:, 1] / cell_size_m, -points[:, 0] / cell_size_m
    return map_coordinates(np.asarray(terrain_m, dtype=np.float64), [row, col], order=1,
                           mode="nearest")


@dataclass(frozen=True)
class TerrainClearance:
    """The flown curve over the terrain: ``min_height_m`` its smallest height above the ground
    (module docstring), at ``at_m`` metres along it; ``below`` the stretches ``(from_m, to_m)``
    of arc nearer to the ground than ``clearance_m``."""

    clearance_m: float
    min_height_m: float
    at_m: float
    below: tuple[tuple[float, float], ...]

    @property
    def ok(self) -> bool:
        return not self.below

    def violations(self) -> tuple[Violation, ...]:
        """The curve's nearest approach to the ground as a violation of ``grid.terrain_m``
        (:func:`planner.clearance.fly_clear` then tries another curve), or none when it keeps
        the clearance."""
        if self.ok:
            return ()
        return (Violation("grid.terrain_m", "terrain", self.min_height_m, self.at_m),)

    def as_dict(self) -> dict[str, object]:
        return {"clearance_m": self.clearance_m, "min_height_m": self.min_height_m,
                "at_m": self.at_m, "ok": self.ok,
                "below": [{"from_m": start, "to_m": stop} for start, stop in self.below]}


def terrain_clearance(report: CurveReport, terrain_m: Sequence[Sequence[float]], *,
                      base_alt_m: float, cell_size_m: float,
                      clearance_m: float) -> TerrainClearance:
    """How high ``report``'s curve (east, north and up from layer 0 at ``base_alt_m``; a plane
    curve flies at ``base_alt_m``) flies above ``terrain_m`` (heights above home,
    ``(rows, cols)``), and where it is nearer to the ground than ``clearance_m`` (module
    docstring)."""
    samples = check_samples(report.curve, cell_size_m)
    points = samples.position
    ground = ground_under(terrain_m, cell_size_m, points[:, :2])
    up = base_alt_m + (points[:, 2] if points.shape[1] == 3 else 0.0)
    height = up - ground - chord_deviation(report, samples)
    lowest = int(np.argmin(height))
    below = tuple((float(samples.s[start]), float(samples.s[stop - 1]))
                  for start, stop in flagged_runs(height < clearance_m))
    return TerrainClearance(clearance_m, float(height[lowest]), float(samples.s[lowest]), below)


def ground_slope(terrain_m: ArrayLike, cell_size_m: float) -> float:
    """An upper bound on the bilinear ground's slope (metres per metre): the steepest step
    between neighbouring nodes along the rows and along the columns, combined."""
    terrain = np.asarray(terrain_m, dtype=np.float64)
    steps = [np.abs(np.diff(terrain, axis=axis)).max(initial=0.0) for axis in (0, 1)]
    return float(np.hypot(*steps)) / cell_size_m
