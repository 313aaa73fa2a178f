"""The whole plan at scale: a million-node plan stage by stage, the curve stage per corner, and
the peak memory of the command line.

    python bench/bench_scale.py [--repeat N]

Targets (issue: the whole plan at scale), on a 2-core machine:

* 1000 x 1000 random weights, ``combined``, ``dp``, ``piecewise``, waypoints every 5 m: the sum
  of ``timings_ms`` <= 250 ms with the curve stage <= 100 ms; the Bézier kind likewise where
  its degree allows; ``curveplan plan`` of it at most 150 MB resident at its peak.
* The curve stage linear in the path's length: its time per corner at 200, 2,000 and 20,000
  corners, for a grid path (right-angle corners, a few shapes repeated) and for a path whose
  every corner differs (each analysed on its own: the worst case).

Every figure is measured here, in this run; for a before-and-after, run this file of one
checkout against another's code with ``PYTHONPATH=<other checkout> python bench/bench_scale.py``
interleaved with this one (a ratio holds on a noisy machine, an absolute time does not).
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from bench_api import dense_request

from planner.tiebreak import rank_by_curvature
from service.pipeline import make_plan
from service.schemas import PlanRequest, paper_example

ORIGIN = {"lat": 47.397742, "lon": 8.545594}


def big_request(side: int, kind: str) -> dict:
    """The issue's case: random weights on ``side x side``, combined, dp, waypoints every 5 m."""
    return {
        "grid": {"rows": side, "cols": side, "cell_size_m": 5},
        "weights": {"random": {"objectives": ["distance", "time"], "seed": 3}},
        "objective": "combined", "method": "dp",
        "curve": {"kind": kind}, "waypoints": {"spacing_m": 5}, "origin": ORIGIN,
    }


def stage_medians(body: dict, repeat: int) -> tuple[dict[str, float], float, float, dict]:
    """Median of every stage of ``timings_ms``, of their sum and of the wall time from the JSON
    body (validation included) over ``repeat`` plans after one to warm up; the last document."""
    make_plan(PlanRequest.model_validate(body))
    stages: dict[str, list[float]] = {}
    sums, walls = [], []
    for _ in range(repeat):
        started = time.perf_counter()
        document = make_plan(PlanRequest.model_validate(body))
        walls.append((time.perf_counter() - started) * 1000)
        sums.append(sum(document["timings_ms"].values()))
        for name, ms in document["timings_ms"].items():
            stages.setdefault(name, []).append(ms)
    medians = {name: statistics.median(values) for name, values in stages.items()}
    return medians, statistics.median(sums), statistics.median(walls), document


def show_plan(name: str, body: dict, repeat: int, target: str) -> None:
    stages, total, wall, document = stage_medians(body, repeat)
    parts = "  ".join(f"{k} {v:.1f}" for k, v in stages.items())
    print(f"{name:44} sum {total:7.1f} ms  wall {wall:7.1f} ms  [{parts}]  "
          f"ties {len(document['ties'])}, waypoints {len(document['waypoints'])}  {target}")


#: Run in a fresh process: ``curveplan plan`` of the file named by argv[1], then the process's
#: peak resident memory (Linux's VmHWM: ru_maxrss of a child counts its parent's before exec)
#: on stderr.
PEAK_OF_PLAN = """
import sys
from service.cli import main
if len(sys.argv) > 1:
    main(["plan", sys.argv[1]])
peak = next(line for line in open("/proc/self/status") if line.startswith("VmHWM"))
print(int(peak.split()[1]) / 1024, file=sys.stderr)
"""


def cli_peak(body: dict) -> tuple[float, float, dict]:
    """Peak resident MB of ``curveplan plan`` on ``body`` in a fresh process, of a process that
    only imports the command line, and the plan's ``timings_ms`` (a cold first plan)."""
    with tempfile.TemporaryDirectory() as folder:
        request = Path(folder) / "request.json"
        request.write_text(json.dumps(body))
        imports = subprocess.run([sys.executable, "-c", PEAK_OF_PLAN], check=True,
                                 capture_output=True, text=True)
        run = subprocess.run([sys.executable, "-c", PEAK_OF_PLAN, str(request)], check=True,
                             capture_output=True, text=True)
    return float(run.stderr), float(imports.stderr), json.loads(run.stdout)["timings_ms"]


def corner_path(corners: int, distinct: bool, seed: int = 7) -> np.ndarray:
    """A monotone path of about ``corners`` corners, 5 m cells: runs of 1 to 3 cells, so its
    right-angle corners repeat a few shapes; with ``distinct`` every vertex is moved a little
    (up to a tenth of a cell), so no two corners are alike."""
    rng = np.random.default_rng(seed)
    runs = rng.integers(1, 4, corners + 1)
    steps = [(0.0, 5.0 * n) if i % 2 == 0 else (-5.0 * n, 0.0) for i, n in enumerate(runs)]
    nodes = np.concatenate([[[0.0, 0.0]], np.cumsum(steps, axis=0)])
    if distinct:
        nodes[1:-1] += rng.uniform(-0.5, 0.5, size=(len(nodes) - 2, 2))
    return nodes


def curve_stage_ms(nodes: np.ndarray, repeat: int) -> float:
    """What the plan's curve stage does for one candidate: build the curve, rank it, report it
    (length, deviation, summary, profile) and its points; median ms."""
    times = []
    for _ in range(repeat + 1):
        started = time.perf_counter()
        tie_break = rank_by_curvature([nodes], kind="piecewise", cell_size_m=5.0)
        report = tie_break.reports[0]
        report.as_dict()
        report.curve.evaluate(np.linspace(0.0, 1.0, 200))
        times.append((time.perf_counter() - started) * 1000)
    return statistics.median(times[1:])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    repeat = args.repeat
    print("whole plans in-process (medians; sum = the sum of timings_ms, wall = from the JSON "
          "body, validation included):")
    show_plan("1000x1000 random, dp, piecewise", big_request(1000, "piecewise"), repeat,
              "target: sum <= 250 ms, curve <= 100 ms")
    show_plan("1000x1000 random, dp, bezier (degree 1998)", big_request(1000, "bezier"), repeat,
              "where the degree allows")
    for side in (100, 200, 300, 500):
        show_plan(f"{side}x{side} random, dp, bezier (degree {2 * side - 2})",
                  big_request(side, "bezier"), repeat, "")
    show_plan("300x300 dense arrays (JSON), auto, bezier", dense_request(300, 300), repeat, "")
    show_plan("300x300 dense arrays (JSON), auto, piecewise",
              dense_request(300, 300) | {"curve": {"kind": "piecewise"}}, repeat, "")
    show_plan("100x100 random, dp, piecewise (bench_pipeline)", {
        "grid": {"rows": 100, "cols": 100, "cell_size_m": 5},
        "weights": {"random": {"seed": 3}}, "curve": {"kind": "piecewise"}, "origin": ORIGIN,
    }, repeat * 4, "")
    show_plan("paper 4x4 (bench_pipeline)", paper_example(), repeat * 40, "")

    print("\nthe curve stage of one candidate, per corner (median ms):")
    for distinct in (False, True):
        label = "every corner its own" if distinct else "grid corners, shapes repeat"
        for corners in (200, 2_000, 20_000):
            nodes = corner_path(corners, distinct)
            ms = curve_stage_ms(nodes, max(3, repeat if corners > 2_000 else 3 * repeat))
            print(f"  {label:28} {corners:6} corners: {ms:8.2f} ms, "
                  f"{1000 * ms / corners:6.2f} us per corner")

    peak, imports, timings = cli_peak(big_request(1000, "piecewise"))
    print(f"\ncurveplan plan 1000x1000 piecewise in a fresh process: peak {peak:.0f} MB resident "
          f"(importing the command line alone: {imports:.0f} MB); its cold timings_ms sum "
          f"{sum(timings.values()):.0f} ms {timings}   target: <= 150 MB")


if __name__ == "__main__":
    main()
