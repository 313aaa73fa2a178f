"""``curveplan plan``: the paper's example end to end, and one clear line for every bad input."""

from __future__ import annotations

import copy
import json
import subprocess
import sys

import pytest

from service.cli import main
from service.schemas import paper_example


def run_plan(tmp_path, capsys, request: dict | str) -> tuple[int, str, str]:
    path = tmp_path / "request.json"
    path.write_text(request if isinstance(request, str) else json.dumps(request))
    status = main(["plan", str(path)])
    out, err = capsys.readouterr()
    return status, out, err


def test_plan_prints_the_papers_combined_optimum_with_both_ties(tmp_path, capsys):
    status, out, err = run_plan(tmp_path, capsys, paper_example())
    assert status == 0, err
    document = json.loads(out)
    tied = sorted(tuple(p["nodes"]) for p in document["ties"])
    # Section 4.2: two paths with equal combined totals, one preferring distance, one time.
    assert tied == [(1, 2, 6, 10, 11, 15, 16), (1, 5, 6, 10, 11, 15, 16)]
    assert document["tie_count"] == 2
    # Exact: sums of the paper's integer weights are exact in floating point, in any order.
    assert {p["costs"]["distance"] + p["costs"]["time"] for p in document["ties"]} == {61}
    assert document["method"] == "permutation"
    assert document["paths_examined"] == 20


@pytest.mark.parametrize(
    ("objective", "nodes", "total"),
    [
        ("distance", [1, 5, 6, 7, 11, 12, 16], 20),  # the paper's Figure 3
        ("time", [1, 2, 3, 4, 8, 12, 16], 34),  # the paper's Figure 4
    ],
)
def test_plan_finds_the_papers_single_objective_paths(tmp_path, capsys, objective, nodes, total):
    request = paper_example() | {"objective": objective}
    status, out, err = run_plan(tmp_path, capsys, request)
    assert status == 0, err
    document = json.loads(out)
    assert document["path"]["nodes"] == nodes
    assert document["path"]["costs"][objective] == total  # integer weights: an exact sum


def test_plan_agrees_across_methods(tmp_path, capsys):
    answers = set()
    for method in ("permutation", "dp", "dijkstra", "auto"):
        status, out, err = run_plan(tmp_path, capsys, paper_example() | {"method": method})
        assert status == 0, err
        answers.add(tuple(tuple(p["nodes"]) for p in json.loads(out)["ties"]))
    assert len(answers) == 1


def _edit(edit) -> dict:
    request = copy.deepcopy(paper_example())
    edit(request)
    return request


def _set_edge(index: int, **fields):
    def edit(request):
        request["weights"]["edges"][index].update(fields)

    return edit


BAD_REQUESTS = {
    "unknown node": (_set_edge(0, to=17), "weights.edges[0].to"),
    "edge between non-neighbours": (_set_edge(0, to=3), "weights.edges[0]"),
    "negative weight": (_set_edge(2, cost={"distance": -1, "time": 5}), "weights.edges[2].cost"),
    "missing objective": (_set_edge(4, cost={"distance": 5}), "weights.edges[4].cost"),
    "start equal to goal": (lambda r: r.update(start=16, goal=16), "start"),
    "unknown start": (lambda r: r.update(start=99), "start"),
    "goal behind start": (lambda r: r.update(start=16, goal=1), "goal"),
    "unreachable goal": (lambda r: r.update(blocked=[12, 15]), "goal"),
    "unknown objective": (lambda r: r.update(objective="fuel"), "objective"),
    "misspelt field": (lambda r: r.update(objectve="time"), "objectve"),
    "zero rows": (lambda r: r["grid"].update(rows=0), "grid.rows"),
    "permutations over the limit": (
        lambda r: r.update(
            grid={"rows": 16, "cols": 16},
            weights={"random": {"seed": 1}},
            goal=256,
            method="permutation",
        ),
        "method",
    ),
}


@pytest.mark.parametrize("case", BAD_REQUESTS, ids=list(BAD_REQUESTS))
def test_plan_rejects_bad_input_with_one_line_naming_the_field(tmp_path, capsys, case):
    edit, field = BAD_REQUESTS[case]
    status, out, err = run_plan(tmp_path, capsys, _edit(edit))
    assert status == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert field in lines[0], lines[0]
    assert "Traceback" not in err


def test_plan_names_the_count_and_suggests_dp_when_permutations_exceed_the_limit(
    tmp_path, capsys
):
    edit, _ = BAD_REQUESTS["permutations over the limit"]
    _, _, err = run_plan(tmp_path, capsys, _edit(edit))
    assert "155117520" in err.replace(",", "")  # C(30, 15) paths on 16 x 16
    assert 'method="dp"' in err or "method 'dp'" in err or "dp" in err


def test_plan_rejects_a_nan_weight(tmp_path, capsys):
    text = json.dumps(paper_example()).replace(
        '"distance": 5, "time": 5', '"distance": NaN, "time": 5', 1
    )
    status, _, err = run_plan(tmp_path, capsys, text)
    assert status == 2
    assert "weights.edges[2].cost" in err


def test_plan_rejects_malformed_json_naming_the_line(tmp_path, capsys):
    status, _, err = run_plan(tmp_path, capsys, '{"grid": {"rows": 4,\n "cols": }')
    assert status == 2
    assert "malformed JSON at line 2" in err


def test_plan_reports_an_unreadable_file(capsys, tmp_path):
    assert main(["plan", str(tmp_path / "missing.json")]) == 2
    assert "cannot read" in capsys.readouterr().err


def test_console_script_runs_the_bundled_example():
    done = subprocess.run(
        [sys.executable, "-m", "service.cli", "plan"], capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["tie_count"] == 2


FIGURES = ("curvature", "curve", "grid")  # pareto applies only to objective "pareto"


def test_plan_out_writes_the_plan_and_mission_files_that_read_back_equal(tmp_path, capsys):
    from mavlink.mission import mission_from_dict
    from mavlink.mission.files import read_plan, read_waypoints

    request = tmp_path / "request.json"
    request.write_text(json.dumps(paper_example()))
    out = tmp_path / "out"
    assert main(["plan", str(request), "--out", str(out)]) == 0
    written = sorted(p.name for p in out.iterdir())
    figures = [f"{name}.{ext}" for name in FIGURES for ext in ("png", "svg")]
    missions = ["mission.geojson", "mission.plan", "mission.waypoints"]
    assert written == [*figures, *missions, "plan.json"]
    document = json.loads((out / "plan.json").read_text())
    planned = mission_from_dict(document["mission"]).items
    # Exact: the files and the document must each give the wire's int32s and float32s back.
    assert read_waypoints(out / "mission.waypoints").items == planned
    assert read_plan(out / "mission.plan").items == planned
    geojson = json.loads((out / "mission.geojson").read_text())
    kinds = [f["geometry"]["type"] for f in geojson["features"]]
    assert kinds.count("LineString") == 1
    # Every waypoint, and ArduPilot's home item at seq 0.
    assert kinds.count("Point") == len(document["waypoints"]) + 1


def test_plan_piped_into_a_reader_that_stops_early_ends_quietly():
    reader = subprocess.Popen(
        ["head", "-c", "10"], stdin=subprocess.PIPE, stdout=subprocess.DEVNULL
    )
    done = subprocess.run(
        [sys.executable, "-m", "service.cli", "plan", "-"],
        input=json.dumps(paper_example() | {"waypoints": {"count": 20000}}),
        stdout=reader.stdin,
        stderr=subprocess.PIPE,
        text=True,
        check=False,
    )
    reader.stdin.close()
    reader.wait()
    assert done.returncode == 0
    assert "Traceback" not in done.stderr
