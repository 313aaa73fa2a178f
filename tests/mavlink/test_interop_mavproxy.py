"""MAVProxy, the ground station many ArduPilot users script, against the mock autopilot.

MAVProxy is driven through its standard input, as a person would type: wait for "Detected
vehicle", then ``wp load``, ``wp list``, ``wp save``. (``--cmd`` would run before the vehicle is
detected and lose the upload.) docs/mavproxy.md describes the same check by hand.
"""

from __future__ import annotations

import os
import queue
import shutil
import signal
import subprocess
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from mavlink.mission.items import MissionItem
from mavlink.mock.autopilot import MockAutopilot

pytestmark = pytest.mark.interop

MAVPROXY = shutil.which("mavproxy.py")

# INDEX CURRENT FRAME COMMAND P1 P2 P3 P4 LAT LON ALT AUTOCONTINUE (QGC WPL 110)
WAYPOINTS = [
    (0, 1, 0, 16, 0, 0, 0, 0, 47.3977418, 8.5455939, 488.0, 1),  # home, as ArduPilot keeps it
    (1, 0, 3, 22, 0, 0, 0, 0, 47.3977418, 8.5455939, 30.0, 1),  # takeoff
    (2, 0, 3, 16, 0, 2, 0, 0, 47.3987418, 8.5465939, 30.0, 1),
    (3, 0, 3, 16, 0, 2, 0, 0, 47.3997418, 8.5475939, 35.5, 1),
    (4, 0, 3, 20, 0, 0, 0, 0, 0, 0, 0, 1),  # return to launch
]


def wpl_text(rows) -> str:
    return "QGC WPL 110\n" + "".join("\t".join(str(v) for v in row) + "\n" for row in rows)


def as_item(row) -> MissionItem:
    seq, current, frame, command, p1, p2, p3, p4, lat, lon, alt, auto = row
    return MissionItem(
        seq=seq,
        frame=frame,
        command=command,
        current=current,
        autocontinue=auto,
        param1=p1,
        param2=p2,
        param3=p3,
        param4=p4,
        x=round(lat * 1e7),
        y=round(lon * 1e7),
        z=alt,
    )


class Console:
    """MAVProxy's terminal: type a line, wait for a line containing some text."""

    def __init__(self, process: subprocess.Popen) -> None:
        self.process = process
        self.lines: queue.Queue[str] = queue.Queue()
        self.transcript: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.process.stdout:
            self.lines.put(line)

    def type(self, command: str) -> None:
        self.process.stdin.write(command + "\n")
        self.process.stdin.flush()

    def expect(self, text: str, timeout: float = 10.0) -> str:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                line = self.lines.get(timeout=0.1)
            except queue.Empty:
                continue
            self.transcript.append(line)
            if text in line:
                return line
        pytest.fail(f"MAVProxy never printed {text!r}; it printed:\n{''.join(self.transcript)}")


@contextmanager
def mavproxy(mock: MockAutopilot, cwd: Path) -> Iterator[Console]:
    """MAVProxy in ``cwd`` as the ground station of ``mock``, once it has detected it."""
    process = subprocess.Popen(
        [MAVPROXY, f"--master={mock.gcs_url}", "--default-modules=link,wp", "--nowait"],
        cwd=cwd,
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    try:
        console = Console(process)
        console.expect("Detected vehicle")
        yield console
    finally:
        # Neither its "exit" command nor SIGTERM ends MAVProxy within seconds (and it
        # exits 1 anyway): end its process group, which this test started.
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()


@pytest.mark.skipif(
    MAVPROXY is None,
    reason="MAVProxy is not installed "
    "(pip install pymavlink pyserial && pip install --no-deps MAVProxy)",
)
def test_mavproxy_loads_lists_and_saves_a_mission_through_the_mock(tmp_path):
    (tmp_path / "mission.txt").write_text(wpl_text(WAYPOINTS))
    with MockAutopilot("udpin:127.0.0.1:0") as mock, mavproxy(mock, tmp_path) as console:
        console.type("wp load mission.txt")
        console.expect("Got MISSION_ACK: TYPE_MISSION: ACCEPTED")
        # Exact: what MAVProxy read from the file goes as the wire's int32 lat/lon and
        # float32 params and z, which the mock stores unchanged.
        assert mock.mission() == [as_item(row) for row in WAYPOINTS]
        console.type("wp list")
        console.expect(f"Saved {len(WAYPOINTS)} waypoints to way.txt")
        console.type("wp save saved.txt")
        console.expect(f"Saved {len(WAYPOINTS)} waypoints to saved.txt")
    saved = (tmp_path / "saved.txt").read_text().splitlines()
    assert saved[0] == "QGC WPL 110"
    for line, row in zip(saved[1:], WAYPOINTS, strict=True):
        fields = line.split("\t")
        assert [int(float(v)) for v in fields[:4]] == list(row[:4])
        # MAVProxy writes six decimals (about 10 cm of latitude)
        assert [float(v) for v in fields[4:11]] == pytest.approx(row[4:11], abs=1e-6)
