"""``curveplan batch``: a file of requests planned on a real Dask cluster of local processes,
every good line's plan written, every bad line's error, and a summary that adds up."""

from __future__ import annotations

import contextlib
import io
import json
import logging
import os
from dataclasses import dataclass
from pathlib import Path

import pytest
from distributed import LocalCluster

from service.cli import main
from service.schemas import paper_example
from service.store import PlanStore

PAPER = paper_example()
#: Line -> what is on it; line 4 is blank (skipped, but counted).
LINES = {
    1: json.dumps(PAPER),
    2: '{"grid": {"rows": 4,',  # not JSON
    3: json.dumps(PAPER | {"grid": {"rows": 0, "cols": 4, "cell_size_m": 10}}),  # invalid field
    4: "",
    5: json.dumps(PAPER | {"blocked": [2, 5]}),  # valid, but the goal is unreachable
    6: json.dumps(PAPER | {"objective": "distance"}),
}
GOOD = {1, 6}
#: The scheduler's health routes on a free loopback port, not on 8787 (which may be taken).
LOOPBACK_HTTP = {"dashboard_address": "127.0.0.1:0"}


@dataclass
class Run:
    status: int
    stderr: str
    out: Path


def write_lines(path: Path, lines: dict[int, str]) -> Path:
    path.write_text("\n".join(lines[n] for n in sorted(lines)) + "\n")
    return path


def run_batch(capsys, *args: str) -> Run:
    status = main(["batch", *args])
    return Run(status, capsys.readouterr().err, Path(args[args.index("--out") + 1]))


def without_timings(document: dict) -> dict:
    return {key: value for key, value in document.items() if key != "timings_ms"}


@pytest.fixture(scope="module")
def mixed(tmp_path_factory) -> tuple[Run, Path]:
    """The mixed file planned once on a local cluster of one worker (``--workers 1``)."""
    folder = tmp_path_factory.mktemp("batch")
    requests = write_lines(folder / "requests.jsonl", LINES)
    stderr = io.StringIO()
    # Module-scoped, so before the suite's per-test cleaning of CURVEPLAN_* variables: cleaned
    # here too, lest the shell's limits change what is planned.
    with pytest.MonkeyPatch.context() as patch, contextlib.redirect_stderr(stderr):
        for name in [name for name in os.environ if name.startswith("CURVEPLAN_")]:
            patch.delenv(name)
        status = main(["batch", str(requests), "--out", str(folder / "out"), "--workers", "1"])
    return Run(status, stderr.getvalue(), folder / "out"), requests


def test_every_good_line_is_planned_and_every_bad_line_has_its_error(mixed):
    run, _ = mixed
    assert run.status == 1  # some lines failed
    assert sorted(p.name for p in run.out.iterdir()) == sorted(
        ["1.json", "2.error.json", "3.error.json", "5.error.json", "6.json"]
    )
    errors = {n: json.loads((run.out / f"{n}.error.json").read_text()) for n in (2, 3, 5)}
    assert errors[2]["line"] == 2
    assert errors[2]["field"] == "request"
    assert "malformed JSON" in errors[2]["reason"]
    assert errors[3] == {"line": 3, "field": "grid.rows",
                         "reason": "Input should be greater than or equal to 1"}
    assert errors[5]["field"] == "goal"
    assert "unreachable" in errors[5]["reason"]


def test_the_summary_counts_the_lines_and_names_the_failures(mixed):
    run, _ = mixed
    assert "2 planned, 3 failed" in run.stderr
    assert "plans/s" in run.stderr
    for line in ("line 2: request: malformed JSON", "line 3: grid.rows:", "line 5: goal:"):
        assert line in run.stderr
    # stderr is no terminal here: no progress bar, only the summary.
    assert "[" not in run.stderr.split("curveplan batch:")[0]
    assert "#" not in run.stderr


def test_each_plan_is_the_document_curveplan_plan_prints(mixed, tmp_path, capsys):
    run, _ = mixed
    for line in GOOD:
        request = tmp_path / f"{line}.json"
        request.write_text(LINES[line])
        assert main(["plan", str(request)]) == 0
        printed = json.loads(capsys.readouterr().out)
        written = json.loads((run.out / f"{line}.json").read_text())
        assert without_timings(written) == without_timings(printed)


def test_a_run_again_replaces_the_files_of_the_lines_that_changed(tmp_path, capsys):
    # Line 1 fails first, then is fixed: its error file goes, its plan comes.
    requests = write_lines(tmp_path / "r.jsonl", {1: LINES[5]})
    out = tmp_path / "out"
    with LocalCluster(processes=True, host="127.0.0.1", n_workers=1, threads_per_worker=1,
                      dashboard_address=None, silence_logs=logging.ERROR,
                      scheduler_kwargs=LOOPBACK_HTTP) as cluster:
        assert run_batch(capsys, str(requests), "--out", str(out), "--scheduler",
                         cluster.scheduler_address).status == 1
        write_lines(requests, {1: LINES[1]})
        again = run_batch(capsys, str(requests), "--out", str(out), "--scheduler",
                          cluster.scheduler_address)
    assert again.status == 0
    assert [p.name for p in out.iterdir()] == ["1.json"]


def test_a_batch_through_an_external_scheduler_is_stored_as_if_posted(tmp_path, capsys):
    lines = {n: LINES[1 if n % 2 else 6] for n in range(1, 9)}
    requests = write_lines(tmp_path / "r.jsonl", lines)
    database = tmp_path / "plans.sqlite3"
    with LocalCluster(processes=True, host="127.0.0.1", n_workers=1, threads_per_worker=1,
                      dashboard_address=None, silence_logs=logging.ERROR,
                      scheduler_kwargs=LOOPBACK_HTTP) as cluster:
        run = run_batch(capsys, str(requests), "--out", str(tmp_path / "out"),
                        "--scheduler", cluster.scheduler_address, "--store", str(database))
    assert run.status == 0, run.stderr
    assert "8 planned, 0 failed" in run.stderr
    with PlanStore(database) as store:
        assert store.count() == 8
        for line in lines:
            written = json.loads((run.out / f"{line}.json").read_text())
            assert store.get(written["id"]) == written
            assert store.get_request(written["id"])["objective"] == json.loads(
                lines[line])["objective"]


def exit_status(argv: list[str]) -> int:
    """``main(argv)``'s status, argparse's refusals (SystemExit) included."""
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


@pytest.mark.parametrize(
    ("arguments", "says"),
    [
        (["missing.jsonl", "--out", "out"], "missing.jsonl: no such file"),
        (["REQ", "--out", "out", "--workers", "0"], "--workers: must be a whole number >= 1"),
        (["REQ", "--out", "out", "--scheduler", "localhost:8786"],
         "--scheduler: must be a Dask scheduler address tcp://HOST:PORT"),
    ],
)
def test_bad_arguments_exit_2_naming_the_argument(arguments, says, tmp_path, capsys,
                                                  monkeypatch):
    monkeypatch.chdir(tmp_path)
    write_lines(tmp_path / "REQ", {1: LINES[1]})
    assert exit_status(["batch", *arguments]) == 2
    assert says in capsys.readouterr().err
