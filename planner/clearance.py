"""The flown curve against the zones and the vehicle: how far it keeps from every zone, where it
turns tighter than the vehicle can, and which curve to fly when the chosen one cuts into a zone.

A Bézier curve through every node of a path cuts its corners, so it can enter a zone the grid
path keeps out of. The curve is measured on a polyline sampled from it every
:func:`sampling_spacing` metres of arc length, and the polyline's distance to the curve, bounded
by the curve's own :meth:`~planner.curve.Curve.max_deviation`, is taken off every clearance: a
clearance reported here is one the curve has.

:func:`fly_clear` tries the curves in turn: the tie-break's winner as asked, then in the other
curve kind, then the other tied paths in the tie-break's order, each as asked and then in the
other kind; the first that keeps clear of every zone (and of what else the caller measures: in
3-D, the zones with altitude bounds and the terrain) is flown.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import ArrayLike

from planner.arclength import Waypoints
from planner.curve import CURVE_KINDS, Curve
from planner.errors import ZoneError
from planner.tiebreak import CurveReport, TieBreak
from planner.zones import Zone

#: Clearance samples per cell of the grid: their chords stray from the curve by some
#: 1/128 of the curve's radius of turn over a cell, which the deviation bound takes off.
SAMPLES_PER_CELL = 8
#: At most this many samples for one curve (20,000 cells at the finest spacing).
MAX_SAMPLES = 160_000


@dataclass(frozen=True)
class Violation:
    """The curve comes within the margin of ``zone`` (an exclusion zone; for the inclusion
    zones: it leaves them or comes within the margin of their boundary): ``clearance_m`` is the
    distance there (0 inside), ``at_m`` the arc length where the curve is nearest."""

    zone: str
    kind: str
    clearance_m: float
    at_m: float

    def as_dict(self) -> dict[str, object]:
        return {"zone": self.zone, "kind": self.kind, "clearance_m": self.clearance_m,
                "at_m": self.at_m}


@dataclass(frozen=True)
class Clearance:
    """``clearance_m``: the smallest distance from the curve to an exclusion zone or, inside
    the inclusion zones, to their boundary (None without such zones); ``violations``: the zones
    the curve comes nearer to than the margin, nearest first."""

    clearance_m: float | None
    violations: tuple[Violation, ...]

    def as_dict(self) -> dict[str, object]:
        return {"clearance_m": self.clearance_m,
                "violations": [violation.as_dict() for violation in self.violations]}


def sampling_spacing(length_m: float, cell_size_m: float) -> float:
    """Metres of arc between the samples a curve is measured on."""
    return max(cell_size_m / SAMPLES_PER_CELL, length_m / MAX_SAMPLES)


# GEOS raises floating-point flags inside its own distance computations (on near-parallel
# segments) whose results are right; numpy would report each flag as a RuntimeWarning.
@np.errstate(divide="ignore", invalid="ignore")
def curve_clearance(points: ArrayLike, s: ArrayLike, deviation_m: float, zones: Sequence[Zone],
                    margin_m: float = 0.0) -> Clearance:
    """The clearance of a curve sampled as ``points`` ``(n, 2)`` (east, north) at arc lengths
    ``s``, the curve lying within ``deviation_m`` of the polyline through them."""
    points, s = np.asarray(points, dtype=np.float64), np.asarray(s, dtype=np.float64)
    segments = shapely.linestrings(np.stack((points[:-1], points[1:]), axis=1))
    tree = shapely.STRtree(segments)
    found = [(zone.name, zone.kind, *_nearest(tree, zone.shape, segments, s))
             for zone in zones if zone.kind == "exclusion"]
    inclusions = [zone for zone in zones if zone.kind == "inclusion"]
    if inclusions:
        union = shapely.union_all([zone.shape for zone in inclusions])
        name = inclusions[0].name if len(inclusions) == 1 else "inclusion"
        distance, at = _nearest(tree, union.boundary, segments, s)
        if not shapely.within(shapely.linestrings(points), union):
            distance = 0.0
        found.append((name, "inclusion", distance, at))
    if not found:
        return Clearance(None, ())
    measured = [Violation(name, kind, max(0.0, distance - deviation_m), at)
                for name, kind, distance, at in found]
    violations = sorted((v for v in measured if v.clearance_m <= margin_m),
                        key=lambda v: v.clearance_m)
    return Clearance(min(v.clearance_m for v in measured), tuple(violations))


def check_samples(curve: Curve, cell_size_m: float) -> Waypoints:
    """The samples a curve is measured on (see the module docstring)."""
    return curve.sample(spacing_m=sampling_spacing(curve.length, cell_size_m),
                        max_waypoints=MAX_SAMPLES + 1)


def report_clearance(report: CurveReport, zones: Sequence[Zone], *, cell_size_m: float,
                     margin_m: float = 0.0) -> Clearance:
    """The clearance of a tie-break candidate's curve (on the map: east and north only)."""
    samples = check_samples(report.curve, cell_size_m)
    return curve_clearance(samples.position[:, :2], samples.s, chord_deviation(report, samples),
                           zones, margin_m)


def chord_deviation(report: CurveReport, samples: Waypoints) -> float:
    """How far the curve strays from the chords between its samples: an arc of length ``h``
    whose curvature stays within ``k`` lies within ``h**2 * k / 8`` of its chord (the circle's
    sagitta is the most, while ``h * k`` stays within pi), ``k`` the curve's exact largest
    curvature; the measured distance where that bound does not hold or is not small."""
    bound = samples.spacing_m**2 * report.summary.max_abs / 8.0
    if samples.spacing_m * report.summary.max_abs <= 1.0:
        return bound
    return report.curve.max_deviation(samples.position)


@dataclass(frozen=True)
class Attempt:
    """One curve :func:`fly_clear` tried: tied path ``tie`` as a ``kind`` curve, and the zones
    it violated (none for the one flown)."""

    tie: int
    kind: str
    violated: tuple[str, ...]

    def as_dict(self) -> dict[str, object]:
        return {"tie": self.tie, "kind": self.kind, "violated": list(self.violated)}


@dataclass(frozen=True)
class Flight:
    """The curve to fly: tied path ``tie`` as ``report``, its ``clearance``, and every curve
    tried before it (``attempts``, the flown one last)."""

    tie: int
    report: CurveReport
    clearance: Clearance
    attempts: tuple[Attempt, ...]

    @property
    def fallback(self) -> str | None:
        """The curve kind flown when it is not the one asked for, else None."""
        asked = self.attempts[0].kind
        return None if self.report.curve.kind == asked else self.report.curve.kind


def fly_clear(tie_break: TieBreak, candidates: Sequence[ArrayLike], zones: Sequence[Zone], *,
              kind: str, cell_size_m: float, profile_samples: int, margin_m: float = 0.0,
              also: Callable[[CurveReport], Sequence[Violation]] | None = None) -> Flight:
    """The first curve, in the order of the module docstring, that keeps clear of ``zones``
    and has none of the violations ``also`` finds in it; ``candidates`` are the tied paths' node
    positions, in the order of ``tie_break``'s reports. Raises :class:`ZoneError` naming what
    the last curve tried violated first (a zone, or the field ``also`` names) when none is
    clear."""
    other = next(k for k in CURVE_KINDS if k != kind)
    attempts: list[Attempt] = []
    for tie in tie_break.order:
        for curve_kind in (kind, other):
            report = tie_break.reports[tie] if curve_kind == kind else CurveReport(
                candidates[tie], curve_kind, cell_size_m=cell_size_m,
                profile_samples=profile_samples)
            clearance = report_clearance(report, zones, cell_size_m=cell_size_m,
                                         margin_m=margin_m)
            violations = (*clearance.violations, *(also(report) if also else ()))
            attempts.append(Attempt(tie, curve_kind, tuple(v.zone for v in violations)))
            if not violations:
                return Flight(tie, report, clearance, tuple(attempts))
    worst = violations[0]
    raise ZoneError(worst.zone, f"no curve through the planned paths keeps clear of it "
                    f"({len(attempts)} tried: {len(tie_break.order)} tied paths in both curve "
                    f"kinds, margin_m {margin_m:g}); the last comes within "
                    f"{worst.clearance_m:.3g} m of it, {worst.at_m:.1f} m along the curve")


@dataclass(frozen=True)
class TurnCheck:
    """The curve against the vehicle's smallest turn radius: ``min_radius_m`` is the curve's,
    ``tighter`` the stretches ``(from_m, to_m, min_radius_m)`` of arc that turn tighter."""

    min_turn_radius_m: float
    min_radius_m: float
    tighter: tuple[tuple[float, float, float], ...]

    @property
    def ok(self) -> bool:
        return self.min_radius_m >= self.min_turn_radius_m

    def as_dict(self) -> dict[str, object]:
        return {
            "min_turn_radius_m": self.min_turn_radius_m,
            "curve_min_radius_m": None if math.isinf(self.min_radius_m) else self.min_radius_m,
            "ok": self.ok,
            "tighter": [{"from_m": a, "to_m": b, "min_radius_m": r} for a, b, r in self.tighter],
        }


def turn_radius(speed_mps: float, max_bank_deg: float, gravity: float = 9.80665) -> float:
    """The smallest radius of a level, coordinated turn at ``speed_mps`` banked at most
    ``max_bank_deg``: ``v**2 / (g tan(phi))``, the radius ArduPilot's L1 controller turns at.

    >>> round(turn_radius(20.0, 45.0), 2)
    40.79
    """
    return speed_mps**2 / (gravity * math.tan(math.radians(max_bank_deg)))


def check_turns(report: CurveReport, min_turn_radius_m: float, *, cell_size_m: float
                ) -> TurnCheck:
    """Where ``report``'s curve turns tighter than ``min_turn_radius_m``: the curve's smallest
    radius is its curvature summary's (exact); the stretches come from its check samples."""
    samples = check_samples(report.curve, cell_size_m)
    tight = np.abs(samples.kappa) * min_turn_radius_m > 1.0
    stretches = []
    for start, stop in flagged_runs(tight):
        worst = float(np.nanmax(np.abs(samples.kappa[start:stop])))
        stretches.append((float(samples.s[start]), float(samples.s[stop - 1]), 1.0 / worst))
    return TurnCheck(min_turn_radius_m, report.summary.min_radius_m, tuple(stretches))


def flagged_runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """``[start, stop)`` of each run of True in ``flags``."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], flags.astype(np.int8), [0]))))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


def _nearest(tree: shapely.STRtree, geometry: shapely.Geometry, segments: np.ndarray,
             s: np.ndarray) -> tuple[float, float]:
    """The distance from the polyline (its ``segments``, starting at arc lengths ``s``) to
    ``geometry``, and the arc length where the polyline is nearest."""
    indices, distance = tree.query_nearest([geometry], return_distance=True, all_matches=False)
    index = int(indices[1][0])
    nearest = shapely.get_coordinates(shapely.shortest_line(segments[index], geometry))[0]
    start = shapely.get_coordinates(segments[index])[0]
    return float(distance[0]), float(s[index] + np.hypot(*(nearest - start)))
