"""Mission export: geo-referencing, building and mission files, against named baselines.

    python bench/bench_files.py

Each line prints curveplan's time beside its baseline measured in the same run, and the ratio
(baseline / curveplan: above 1 means curveplan is faster):

- geo-referencing n waypoints: ``mavlink.mission.geo.enu_to_geodetic`` (one vectorised pymap3d call)
  against the same pymap3d transform called once per point;
- ``build_mission`` of a Pixhawk-sized mission (724 items) against that per-point baseline plus
  nothing else: the floor any builder pays for geo-referencing point by point;
- WPL 110 write + read against pymavlink's ``MAVWPLoader.save`` + ``load`` of the same items
  (which keep only 6 decimals; ours are exact);
- ``.plan`` write + read against bare ``json.dumps`` + ``json.loads`` of the same document, the
  floor for any JSON reader (ours validates every field on the way in);
- the same with a fence (an ArduPilot Pixhawk's 84 fence items: polygons and circles) and 50
  rally points beside the mission, read with ``loads_plan_file``.
"""

from __future__ import annotations

import os

os.environ.setdefault("MAVLINK20", "1")

import json
import tempfile
import timeit
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pymap3d
from pymavlink import mavwp

from mavlink.mission import FenceCircle, FencePolygon, build_fence, build_mission, build_rally
from mavlink.mission.files import (
    dumps_plan,
    dumps_waypoints,
    loads_plan,
    loads_plan_file,
    loads_waypoints,
    plan_document,
)
from mavlink.mission.geo import Origin, enu_to_geodetic

ORIGIN = Origin(47.3977507, 8.5456074, 488.0)
PIXHAWK_ITEMS = 724  # home + takeoff + 721 waypoints + RTL
PIXHAWK_FENCE_ITEMS, PIXHAWK_RALLY_POINTS = 84, 50  # ArduPilot's StorageManager on a Pixhawk


def best_of(function: Callable[[], object], repeat: int = 5) -> float:
    """The fastest of ``repeat`` runs, in seconds (the least disturbed by the shared machine)."""
    number = max(1, int(0.05 / max(timeit.timeit(function, number=1), 1e-6)))
    return min(timeit.repeat(function, number=number, repeat=repeat)) / number


def row(name: str, ours: float, baseline_name: str, baseline: float) -> None:
    print(
        f"{name:<34} curveplan {ours * 1e3:9.3f} ms   {baseline_name:<26} "
        f"{baseline * 1e3:9.3f} ms   ratio {baseline / ours:6.1f}x"
    )


def per_point_geodetic(points: np.ndarray) -> list[tuple[float, float]]:
    return [
        pymap3d.enu2geodetic(e, n, 0.0, ORIGIN.lat, ORIGIN.lon, ORIGIN.alt_m)[:2] for e, n in points
    ]


def main() -> None:
    rng = np.random.default_rng(7)
    for n in (100, 1_000, 10_000):
        points = rng.uniform(-20_000, 20_000, (n, 2))
        row(
            f"geo-reference {n} points",
            best_of(lambda p=points: enu_to_geodetic(p, ORIGIN)),
            "pymap3d point by point",
            best_of(lambda p=points: per_point_geodetic(p), repeat=3),
        )

    waypoints = np.column_stack(
        (np.linspace(0, -5_000, PIXHAWK_ITEMS - 3), np.zeros(PIXHAWK_ITEMS - 3))
    )
    row(
        f"build_mission, {PIXHAWK_ITEMS} items",
        best_of(lambda: build_mission(waypoints, ORIGIN, altitude_m=40.0)),
        "pymap3d point by point",
        best_of(lambda: per_point_geodetic(waypoints), repeat=3),
    )

    mission = build_mission(waypoints, ORIGIN, altitude_m=40.0, speed_mps=8.0)
    with tempfile.TemporaryDirectory() as folder:
        path = str(Path(folder) / "mavwp.waypoints")
        Path(path).write_text(dumps_waypoints(mission))
        loader = mavwp.MAVWPLoader()
        loader.load(path)  # the same items, held as MAVWPLoader holds them (float MISSION_ITEM)
        assert loader.count() == len(mission.items)

        def mavwp_round_trip() -> None:
            loader.save(path)
            mavwp.MAVWPLoader().load(path)

        row(
            f"WPL 110 write + read, {len(mission.items)}",
            best_of(lambda: loads_waypoints(dumps_waypoints(mission))),
            "pymavlink MAVWPLoader",
            best_of(mavwp_round_trip),
        )

    document = plan_document(mission)
    row(
        f".plan write + read, {len(mission.items)}",
        best_of(lambda: loads_plan(dumps_plan(mission))),
        "bare json.dumps + loads",
        best_of(lambda: json.loads(json.dumps(document, indent=4, sort_keys=True))),
    )

    fence, rally = pixhawk_fence_and_rally()
    document = plan_document(mission, fence=fence, rally=rally)
    row(
        f".plan + fence {len(fence.items)} + rally {len(rally.items)}",
        best_of(lambda: loads_plan_file(dumps_plan(mission, fence=fence, rally=rally))),
        "bare json.dumps + loads",
        best_of(lambda: json.loads(json.dumps(document, indent=4, sort_keys=True))),
    )


def pixhawk_fence_and_rally():
    """A fence of as many items as an ArduPilot Pixhawk holds (8 polygons of 8 vertices, 20
    circles) and as many rally points, within about 5 km of :data:`ORIGIN`."""
    rng = np.random.default_rng(11)
    origin = np.array([ORIGIN.lat, ORIGIN.lon])
    centres = origin + rng.uniform(-0.05, 0.05, (28, 2))
    angles = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    polygons = [
        FencePolygon(
            [(lat + 0.002 * np.sin(a), lon + 0.003 * np.cos(a)) for a in angles],
            inclusion=index == 0,
        )
        for index, (lat, lon) in enumerate(centres[:8].tolist())
    ]
    circles = [FenceCircle(lat, lon, 50.0, inclusion=False) for lat, lon in centres[8:].tolist()]
    fence = build_fence(polygons, circles)
    assert len(fence.items) == PIXHAWK_FENCE_ITEMS
    points = origin + rng.uniform(-0.05, 0.05, (PIXHAWK_RALLY_POINTS, 2))
    return fence, build_rally([(lat, lon, 40.0) for lat, lon in points.tolist()])


if __name__ == "__main__":
    main()
