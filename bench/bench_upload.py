"""Mission upload speed on loopback UDP: curveplan's client against MAVSDK, into one mock.

    python bench/bench_upload.py [--items 1000] [--repeats 5]

The mock autopilot runs in its own process (``serve_forever``), so no client shares an
interpreter with it. Figures (median of the repeats):

1. 1000 items, clean link: curveplan's client alone (no read-back; target <= 0.2 s), then it
   and MAVSDK's MissionRaw upload of the same items, each to its own mock process (same code,
   same settings), taking turns so that both meet the same load on the machine (target: within
   1.5x of MAVSDK).
2. 1000 items at 20 % loss each way (the mock drops received and sent frames, seeded): the
   upload (target <= 5 s), then the read-back that verifies it. Timeouts: the devguide's
   (1.5 s, 0.25 s per item) on both sides, adaptive (mavlink.protocol.timing), min_timeout 1 ms;
   each side gives up after 5 s of silence. Heavier loss: bench/bench_lossy.py.

Prints; asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from contextlib import contextmanager, nullcontext
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mavlink.gcs.client import MissionClient  # noqa: E402
from mavlink.gcs.transfer.upload import plan_differences  # noqa: E402
from mavlink.mission.items import Command, Frame, MissionItem  # noqa: E402
from mavlink.protocol.timing import Timing  # noqa: E402


def survey_mission(n: int) -> list[MissionItem]:
    """A takeoff then ``n - 1`` waypoints on a lawnmower pattern near Zurich."""
    items = [
        MissionItem(
            seq=0,
            frame=Frame.GLOBAL_RELATIVE_ALT_INT,
            command=Command.NAV_TAKEOFF,
            current=1,
            x=473977418,
            y=85455939,
            z=30.0,
        )
    ]
    for seq in range(1, n):
        row, col = divmod(seq, 25)
        east = col if row % 2 == 0 else 24 - col
        items.append(
            MissionItem(
                seq=seq,
                frame=Frame.GLOBAL_RELATIVE_ALT_INT,
                command=Command.NAV_WAYPOINT,
                param2=2.0,
                x=473977418 + 900 * row,
                y=85455939 + 1300 * east,
                z=30.0,
            )
        )
    return items


@contextmanager
def mock_process(
    *, loss: float = 0.0, seed: int = 0, capacity: int = 2000, store_path: Path | None = None
):
    """Start ``serve_forever`` in a child process (keeping its missions in ``store_path``, if
    given); yield the URL a ground station uses."""
    code = (
        "from mavlink.mock.autopilot import serve_forever; "
        f"serve_forever('udpin:127.0.0.1:0', loss={loss}, seed={seed}, capacity={capacity}, "
        f"store_path={None if store_path is None else str(store_path)!r})"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    child = subprocess.Popen(
        [sys.executable, "-c", code], stdout=subprocess.PIPE, text=True, env=env, cwd=ROOT
    )
    try:
        line = child.stdout.readline()
        match = re.search(r"connect to (\S+)", line)
        if match is None:
            raise RuntimeError(f"the mock autopilot did not start: {line!r}")
        yield match.group(1)
    finally:
        child.terminate()
        child.wait(timeout=5)


def mavsdk_uploader(url: str, items: list[MissionItem]):
    """A context manager yielding a function that uploads ``items`` with MAVSDK, or None."""
    try:
        from mavsdk import ComponentType, Configuration, Mavsdk
        from mavsdk.plugins.mission_raw import MissionItem as RawItem
        from mavsdk.plugins.mission_raw import MissionRaw
    except ImportError:
        return nullcontext(None)

    @contextmanager
    def session():
        sdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
        try:
            sdk.add_any_connection(url.replace("udpout:", "udpout://"))
            system = sdk.first_autopilot(10.0)
            if system is None:
                raise RuntimeError("MAVSDK found no autopilot")
            plugin = MissionRaw(system)
            raw = [
                RawItem(
                    i.seq,
                    i.frame,
                    i.command,
                    i.current,
                    i.autocontinue,
                    i.param1,
                    i.param2,
                    i.param3,
                    i.param4,
                    i.x,
                    i.y,
                    i.z,
                    i.mission_type,
                )
                for i in items
            ]
            yield lambda: plugin.upload_mission(raw)
        finally:
            sdk.destroy()

    return session()


def timed(run: Callable[[], object]) -> float:
    start = time.perf_counter()
    run()
    return time.perf_counter() - start


def clean_link(
    items: list[MissionItem], repeats: int
) -> tuple[list[float], list[float], list[float]]:
    """curveplan's client alone on a mock; then it and MAVSDK, each on its own mock process
    (the same code and settings), taking turns so that both meet the same load on the machine.
    On one shared udpin mock each client would also receive the other's traffic."""
    with mock_process() as ours_url, MissionClient.connect(ours_url) as client:
        client.wait_vehicle()
        ours_upload = lambda: client.upload(items, verify=False)  # noqa: E731
        ours_upload()  # warm-up: the round trip is measured
        alone = [timed(ours_upload) for _ in range(repeats)]
        ours, theirs = [], []
        with mock_process() as theirs_url, mavsdk_uploader(theirs_url, items) as mavsdk_upload:
            if mavsdk_upload is not None:
                mavsdk_upload()  # warm-up
                for _ in range(repeats):
                    ours.append(timed(ours_upload))
                    theirs.append(timed(mavsdk_upload))
    return alone, ours, theirs


def lossy_upload(items: list[MissionItem], seed: int) -> tuple[float, float, int]:
    """Upload (acknowledged), then read back and compare, at 20 % loss each way."""
    with (
        mock_process(loss=0.2, seed=seed) as url,
        MissionClient.connect(url, timing=Timing()) as client,
    ):
        client.wait_vehicle()
        start = time.perf_counter()
        report = client.upload(items, verify=False)
        uploaded = time.perf_counter()
        if plan_differences(items, client.download()):
            raise RuntimeError("the mission read back differs from the one uploaded")
        return uploaded - start, time.perf_counter() - uploaded, report.retries


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--items", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    items = survey_mission(args.items)

    alone, ours_times, theirs_times = clean_link(items, args.repeats)
    print(
        f"{args.items} items, clean loopback UDP, mock in its own process "
        f"(median of {args.repeats}):"
    )
    print(
        f"  curveplan MissionClient.upload   {statistics.median(alone):7.3f} s   "
        "(target <= 0.200 s)"
    )
    if not theirs_times:
        print("  MAVSDK MissionRaw.upload_mission  not installed")
    else:
        ours, theirs = statistics.median(ours_times), statistics.median(theirs_times)
        print("  the two clients taking turns, each on its own mock process:")
        print(f"    curveplan MissionClient.upload   {ours:7.3f} s")
        print(f"    MAVSDK MissionRaw.upload_mission {theirs:7.3f} s")
        print(f"    ratio curveplan / MAVSDK         {ours / theirs:7.2f}    (target <= 1.5)")

    print(
        f"{args.items} items at 20 % loss each way, verified by read-back "
        "(devguide timeouts 1.5 s / 0.25 s per item, adaptive, min 1 ms, patience 5 s):"
    )
    for seed in (1, 2, 3):
        upload_s, verify_s, retries = lossy_upload(items, seed)
        print(
            f"  seed {seed}: upload {upload_s:5.2f} s (target <= 5 s), read-back "
            f"{verify_s:5.2f} s, {retries} messages re-sent by the client"
        )


if __name__ == "__main__":
    main()
