"""``curveplan demo``, ``upload`` and ``mock-autopilot``: missions flown to a mock autopilot."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys

import pytest

from mavlink.mission.files import read_waypoints
from mavlink.mock.autopilot import MockAutopilot
from service.cli import main


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    """The paper's example planned with --out: its mission files."""
    out = tmp_path_factory.mktemp("plan")
    assert main(["plan", "--out", str(out)]) == 0
    return out


def test_demo_flies_the_paper_example_and_reads_it_back_identical(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "nodes [1, 5, 6, 10, 11, 15, 16]" in out.splitlines()[3]  # the smoother tie won
    assert "verified True" in out
    assert "read back: identical" in out
    assert (tmp_path / "mission.waypoints").exists()


def test_upload_puts_the_file_on_the_autopilot_and_verifies_it(planned, capsys):
    with MockAutopilot("udpin:127.0.0.1:0") as autopilot:
        status = main(
            ["upload", str(planned / "mission.waypoints"), "--target", autopilot.gcs_url,
             "--verify"]
        )
        held = autopilot.mission()
    out, err = capsys.readouterr()
    assert status == 0, err
    report = json.loads(out)
    assert report["verified"] is True
    sent = read_waypoints(planned / "mission.waypoints").items
    assert report["items"] == len(sent)
    assert held == list(sent)  # int32 and float32 items through the wire: bit-exact by protocol


def test_upload_of_a_plan_file_gives_the_same_mission(planned, capsys):
    with MockAutopilot("udpin:127.0.0.1:0") as autopilot:
        assert main(["upload", str(planned / "mission.plan"), "--target", autopilot.gcs_url]) == 0
        held = autopilot.mission()
    # Exact: two lossless files of one mission, and a wire that carries items bit for bit.
    assert held == list(read_waypoints(planned / "mission.waypoints").items)
    capsys.readouterr()


def test_upload_to_a_silent_target_times_out_with_exit_status_1(planned, capsys):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as quiet:
        quiet.bind(("127.0.0.1", 0))  # a port that receives but never answers
        port = quiet.getsockname()[1]
        status = main(
            ["upload", str(planned / "mission.waypoints"), "--target",
             f"udpout:127.0.0.1:{port}", "--timeout", "1"]
        )
    err = capsys.readouterr().err
    assert status == 1
    assert "did not finish within" in err or "timed out" in err or "no answer" in err, err


@pytest.mark.parametrize("timeout", ["5e-324", "0.2", "601", "nan", "soon"])
def test_upload_refuses_a_timeout_outside_the_apis_bounds(planned, capsys, timeout):
    with pytest.raises(SystemExit) as exited:
        main(["upload", str(planned / "mission.waypoints"), "--target", "udpout:127.0.0.1:9",
              "--timeout", timeout])
    assert exited.value.code == 2
    err = capsys.readouterr().err
    assert "--timeout" in err, err
    assert "0.25" in err or "number of seconds" in err, err


def test_upload_of_a_malformed_file_names_the_line(tmp_path, capsys):
    bad = tmp_path / "bad.waypoints"
    bad.write_text("QGC WPL 110\n0\t1\t0\t16\t0\t0\n")
    status = main(["upload", str(bad), "--target", "udpout:127.0.0.1:9"])
    err = capsys.readouterr().err
    assert status == 2
    assert "line 2" in err


def test_upload_rejects_a_malformed_target(planned, capsys):
    status = main(["upload", str(planned / "mission.waypoints"), "--target", "carrier-pigeon"])
    assert status == 2
    assert "carrier-pigeon" in capsys.readouterr().err


def test_mock_autopilot_command_serves_uploads_until_interrupted(planned, capsys):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    process = subprocess.Popen(
        [sys.executable, "-m", "service.cli", "mock-autopilot", "--listen", "udpin:127.0.0.1:0"],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        banner = process.stdout.readline()
        gcs_url = banner.rsplit("connect to ", 1)[1].strip()
        status = main(
            ["upload", str(planned / "mission.waypoints"), "--target", gcs_url, "--verify"]
        )
        assert status == 0, capsys.readouterr().err
        assert json.loads(capsys.readouterr().out)["verified"] is True
    finally:
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=10) == 0
        process.stdout.close()
