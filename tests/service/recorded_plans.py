"""The recorded plans: a fixed set of requests and what ``make_plan`` answered for each, so that
work which only makes the pipeline faster can show it answers the same.

``python -m tests.service.recorded_plans`` writes ``tests/data/recorded/plans.jsonl`` afresh. Do it
only when a change of the answers is intended, and say which in the commit: the test reads the
file, and a file rewritten to match a mistake proves nothing.

Each request's answer is kept whole for a small plan, and as its exact parts (paths, costs, tie
counts, mission items) plus a few figures of its curve and waypoints for a large one, whose
whole document would be megabytes.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from service.pipeline import make_plan
from service.schemas import EXAMPLES_DIR, PlanRequest, paper_example

RECORDED = Path(__file__).resolve().parents[1] / "data" / "recorded" / "plans.jsonl"
#: A document of more waypoints than this is kept as its summary.
WHOLE_UP_TO = 400


def _random(rows: int, cols: int, **changes: Any) -> dict:
    return paper_example() | {
        "grid": {"rows": rows, "cols": cols, "cell_size_m": 5.0},
        "weights": {"random": {"objectives": ["distance", "time"], "seed": 11}},
        "method": "auto", "goal": None,
    } | changes


def requests() -> dict[str, dict]:
    """The recorded requests by name: small and large, both curve kinds, many ties, heights."""
    heights = [[(r * 7 + c * 3) % 11 * 1.5 for c in range(6)] for r in range(6)]
    return {
        "paper-bezier": paper_example(),
        "paper-piecewise": paper_example() | {"curve": {"kind": "piecewise"}},
        "uniform-ties-8x8": _random(8, 8, weights={"random": {"low": 1, "high": 1}}, tie_cap=32),
        "eight-moves-12x12": _random(12, 12, moves="8", method="dijkstra"),
        "heights-6x6": _random(6, 6) | {"grid": {"rows": 6, "cols": 6, "cell_size_m": 5.0,
                                                 "up_m": heights}},
        "ridge-3d": json.loads((EXAMPLES_DIR / "ridge-3d.json").read_text()),
        "large-300x300-piecewise": _random(300, 300, curve={"kind": "piecewise"},
                                           waypoints={"spacing_m": 5.0}),
        "large-120x120-bezier": _random(120, 120, waypoints={"spacing_m": 5.0}),
    }


def answer(request: dict) -> dict[str, Any]:
    """What is recorded of ``make_plan``'s document for ``request`` (its timings left out)."""
    document = make_plan(PlanRequest.model_validate(request))
    document.pop("timings_ms")
    if len(document["waypoints"]) <= WHOLE_UP_TO:
        return {"whole": document}
    curve, waypoints = document["curve"], document["waypoints"]
    return {"summary": {
        "exact": {key: document[key] for key in
                  ("path", "ties", "tie_break", "tie_count", "ties_capped", "objective",
                   "method", "paths_examined", "edges_relaxed", "mission")},
        "close": {"length_m": curve["length_m"], "max_deviation_m": curve["max_deviation_m"],
                  "curvature": curve["curvature"], "waypoints": len(waypoints),
                  "waypoint_spacing_m": document["waypoint_spacing_m"],
                  "first_waypoint": waypoints[1], "last_waypoint": waypoints[-1]},
    }}


def main() -> None:
    # One request a line: a change of the answers shows as the lines it changes.
    lines = [json.dumps({"name": name, "request": request, "answer": answer(request)},
                        separators=(",", ":")) for name, request in requests().items()]
    RECORDED.write_text("\n".join(lines) + "\n")
    print(f"wrote {RECORDED}")


def recorded() -> list[dict[str, Any]]:
    """The recorded requests and answers, in the order they were written."""
    return [json.loads(line) for line in RECORDED.read_text().splitlines()]


if __name__ == "__main__":
    main()
