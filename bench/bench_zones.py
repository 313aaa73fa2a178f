"""Zones at scale: 100 polygons of 50 vertices on a 1000 x 1000 grid, and a 10,000-point curve.

Prints, in one run:
- nodes and edges classified by planner.zones (moves NW and 8, margin 0 and 2 m), against a
  pure-Python point-in-polygon loop that classifies the nodes alone (bounding boxes first, then
  a ray cast per vertex: what a hand-written planner would do);
- the clearance of a 10,000-point curve against the same polygons;
- the paper's 4 x 4 plan with two zones against the same plan without zones (target <= 2x).

    python bench/bench_zones.py
"""

from __future__ import annotations

import itertools
import math
import statistics
import time

import numpy as np
import shapely

from planner.clearance import curve_clearance
from planner.moves import DIRECTIONS, MOVE_SETS
from planner.zones import Zone, zone_effect
from service.pipeline import make_plan
from service.schemas import PlanRequest, paper_example

ROWS = COLS = 1000


def star_polygons(count: int, vertices: int, seed: int = 0) -> list[Zone]:
    """``count`` valid star-shaped polygons with radii 10-40 m, spread over the grid."""
    rng = np.random.default_rng(seed)
    zones: list[Zone] = []
    while len(zones) < count:
        cx, cy = -rng.uniform(0, COLS), rng.uniform(0, ROWS)
        angles = np.sort(rng.uniform(0, 2 * math.pi, vertices))
        radii = rng.uniform(10, 40, vertices)
        shape = shapely.Polygon(np.column_stack((cx + radii * np.cos(angles),
                                                 cy + radii * np.sin(angles))))
        if shape.is_valid:
            zones.append(Zone(f"zones[{len(zones)}]", "exclusion", shape))
    return zones


def python_point_in_polygon(zones: list[Zone]) -> int:
    """Nodes inside any polygon, by a ray cast per polygon edge in plain Python."""
    inside_any = set()
    for zone in zones:
        ring = list(zone.shape.exterior.coords)
        minx, miny, maxx, maxy = zone.shape.bounds
        for r in range(max(0, math.floor(miny)), min(ROWS, math.ceil(maxy) + 1)):
            for c in range(max(0, math.floor(-maxx)), min(COLS, math.ceil(-minx) + 1)):
                x, y = -c, r
                inside = False
                for (x1, y1), (x2, y2) in itertools.pairwise(ring):
                    if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
                        inside = not inside
                if inside:
                    inside_any.add((r, c))
    return len(inside_any)


def timed(function, *args, repeat: int = 3) -> tuple[float, object]:
    best, result = math.inf, None
    for _ in range(repeat):
        started = time.perf_counter()
        result = function(*args)
        best = min(best, time.perf_counter() - started)
    return best, result


def main() -> None:
    zones = star_polygons(100, 50)
    print(f"{len(zones)} polygons of 50 vertices on a {ROWS} x {COLS} grid (best of 3)")
    baseline, inside = timed(python_point_in_polygon, zones, repeat=1)
    print(f"  pure-Python point-in-polygon, nodes only: {baseline * 1000:8.0f} ms "
          f"({inside} nodes inside)")
    for moves in ("NW", "8"):
        directions = {d: DIRECTIONS[d] for d in MOVE_SETS[moves]}
        for margin in (0.0, 2.0):
            seconds, effect = timed(zone_effect, ROWS, COLS, 1.0, directions, zones, margin)
            print(f"  planner.zones, moves {moves:2}, margin {margin:.0f} m, nodes and edges: "
                  f"{seconds * 1000:6.0f} ms ({baseline / seconds:5.0f}x the loop; "
                  f"{int(effect.closed_nodes.sum())} nodes closed)")
    t = np.linspace(0.0, 1.0, 10_000)
    points = np.column_stack((-ROWS * t, COLS * t + 30 * np.sin(20 * t)))
    s = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))))
    seconds, clearance = timed(curve_clearance, points, s, 0.0, zones)
    print(f"  clearance of a 10,000-point curve: {seconds * 1000:6.1f} ms "
          f"({len(clearance.violations)} zones violated)")
    paper_with_and_without_zones()


def paper_with_and_without_zones(repeat: int = 300) -> None:
    """The paper's 4 x 4 plan, whole, with two zones (an exclusion circle on its chosen path,
    a cost zone over another cell) against the same plan without them."""
    plain = paper_example()
    zoned = plain | {"zones": [
        {"kind": "exclusion", "circle_m": {"center": [-10.0, 10.0], "radius_m": 2.0}},
        {"kind": "cost", "polygon_m": [[-15, 15], [-25, 15], [-25, 25], [-15, 25]],
         "factor": {"time": 3}},
    ]}
    times = {}
    for name, body in (("without zones", plain), ("with two zones", zoned)):
        request = PlanRequest.model_validate(body)
        make_plan(request)
        samples = []
        for _ in range(repeat):
            started = time.perf_counter()
            make_plan(request)
            samples.append(time.perf_counter() - started)
        times[name] = statistics.median(samples)
    ratio = times["with two zones"] / times["without zones"]
    print(f"the paper's 4 x 4 plan, p50 of {repeat}: without zones "
          f"{times['without zones'] * 1000:.2f} ms, with two zones "
          f"{times['with two zones'] * 1000:.2f} ms: {ratio:.2f}x (target <= 2x)")


if __name__ == "__main__":
    main()
