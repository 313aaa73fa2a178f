"""The whole plan in-process: solve, curve, tie-break, waypoints and mission, stage by stage.

    python bench/bench_pipeline.py [--repeat N]

Target (issue: curves): the paper's 4x4 case planned whole in <= 5 ms. The baseline in the same
run is the solve alone (what the planner costs before any curve work), so the ratio says what
the curve, the tie-break, the sampling and the mission add.
"""

from __future__ import annotations

import argparse
import statistics
import time

from service.pipeline import make_plan
from service.schemas import PlanRequest, paper_example


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q * (len(ordered) - 1)))]


def measure(request: PlanRequest, repeat: int) -> tuple[list[float], dict[str, list[float]]]:
    for _ in range(10):  # warm caches (imports, basis tables)
        make_plan(request)
    totals, stages = [], {}
    for _ in range(repeat):
        started = time.perf_counter()
        document = make_plan(request)
        totals.append((time.perf_counter() - started) * 1000)
        for name, ms in document["timings_ms"].items():
            stages.setdefault(name, []).append(ms)
    return totals, stages


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=300)
    args = parser.parse_args()
    cases = {
        "paper 4x4, bezier": paper_example(),
        "paper 4x4, piecewise": paper_example() | {"curve": {"kind": "piecewise"}},
        "random 100x100, dp, piecewise": {
            "grid": {"rows": 100, "cols": 100, "cell_size_m": 5},
            "weights": {"random": {"seed": 3}},
            "curve": {"kind": "piecewise"},
            "origin": {"lat": 47.397742, "lon": 8.545594},
        },
    }
    header = ("case", "p50 ms", "p99 ms", "solve p50", "ratio")
    print(f"{header[0]:32} {header[1]:>8} {header[2]:>8} {header[3]:>10} {header[4]:>6}  stages")
    for name, body in cases.items():
        request = PlanRequest.model_validate(body)
        repeat = args.repeat if "4x4" in name else max(5, args.repeat // 30)
        totals, stages = measure(request, repeat)
        solve = statistics.median(stages["solve"])
        medians = {k: round(statistics.median(v), 3) for k, v in stages.items()}
        print(
            f"{name:32} {statistics.median(totals):8.2f} {percentile(totals, 0.99):8.2f} "
            f"{solve:10.3f} {statistics.median(totals) / solve:6.1f}  {medians}"
        )
    print("target: paper 4x4 whole plan p50 <= 5 ms")


if __name__ == "__main__":
    main()
