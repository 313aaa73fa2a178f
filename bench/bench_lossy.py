"""Uploads over a lossy link: patience as a deadline of silence, so loss slows a transfer down.

    python bench/bench_lossy.py [--items 1000] [--seeds 10]

The mock autopilot runs in its own process (``serve_forever``) on loopback UDP and drops that
fraction of the frames it receives and of those it sends (seeded per run), so the loss is the
same in each direction. It starts holding a previous mission, kept in a store file. For each
loss and seed, curveplan's client (default ``Timing``: devguide timeouts, adaptive, 5 s of
silence before giving up, as the mock) uploads ``--items`` items and verifies them by
read-back. Then the mock is stopped and its store file read, which tells what the vehicle
holds without the link:

* ``verified``: the client reported the upload verified; the vehicle holds the new mission
  (else the run counts as a *false success*);
* ``failed cleanly``: the client raised, and the vehicle holds its previous mission;
* ``failed, vehicle changed``: the client raised, and the vehicle holds something else.

Targets: at 30 % loss each way every run verified in <= 10 s, at 50 % in <= 60 s; every run
verified or failed cleanly; zero false successes. Prints per-seed times and outcomes and their
medians; asserts nothing.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench_upload import mock_process, survey_mission  # noqa: E402

from mavlink.errors import MissionTransferError  # noqa: E402
from mavlink.gcs.client import MissionClient  # noqa: E402
from mavlink.gcs.transfer.upload import plan_differences  # noqa: E402
from mavlink.mission.items import MissionItem, MissionType  # noqa: E402
from mavlink.mock.store import MissionStore  # noqa: E402

#: Loss each way, and the time within which every run should be verified.
TARGETS_S = {0.3: 10.0, 0.5: 60.0}
OUTCOMES = ("verified", "failed cleanly", "failed, vehicle changed", "FALSE SUCCESS")


@dataclasses.dataclass(frozen=True)
class Run:
    seed: int
    seconds: float
    outcome: str  # one of OUTCOMES
    detail: str  # retries, or the error


def previous_mission(n: int) -> list[MissionItem]:
    """What the vehicle holds before the upload: another survey, 10 m higher."""
    return [dataclasses.replace(item, z=item.z + 10.0) for item in survey_mission(n)]


def one_run(items: list[MissionItem], loss: float, seed: int, workdir: Path) -> Run:
    store_path = workdir / f"vehicle-{loss}-{seed}.json"
    previous = previous_mission(50)
    MissionStore(store_path).replace(MissionType.MISSION, previous)
    with (
        mock_process(loss=loss, seed=seed, store_path=store_path) as url,
        MissionClient.connect(url) as client,
    ):
        client.wait_vehicle()
        start = time.perf_counter()
        try:
            report = client.upload(items)
        except MissionTransferError as exc:
            seconds, error, verified = time.perf_counter() - start, exc, False
        else:
            seconds, error, verified = time.perf_counter() - start, None, report.verified
    held = MissionStore(store_path).items(MissionType.MISSION)  # the mock has stopped
    holds_new = not plan_differences(items, held)
    if verified:
        outcome = "verified" if holds_new else "FALSE SUCCESS"
        return Run(seed, seconds, outcome, f"{report.retries} messages re-sent by the client")
    outcome = "failed cleanly" if held == previous else "failed, vehicle changed"
    return Run(seed, seconds, outcome, f"{type(error).__name__}: {error}"[:160])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--items", type=int, default=1000)
    parser.add_argument("--seeds", type=int, default=10)
    args = parser.parse_args()
    items = survey_mission(args.items)
    with tempfile.TemporaryDirectory() as tmp:
        for loss, target in TARGETS_S.items():
            print(
                f"{args.items} items at {loss:.0%} loss each way, upload + verifying read-back "
                f"(target: every run verified in <= {target:g} s):",
                flush=True,
            )
            runs = []
            for seed in range(1, args.seeds + 1):
                run = one_run(items, loss, seed, Path(tmp))
                runs.append(run)
                print(f"  seed {seed:2}: {run.seconds:6.2f} s  {run.outcome:14}  {run.detail}")
            verified = [r.seconds for r in runs if r.outcome == "verified"]
            counts = {o: sum(r.outcome == o for r in runs) for o in OUTCOMES}
            print(
                f"  median {statistics.median(r.seconds for r in runs):6.2f} s (all runs), "
                + (
                    f"{statistics.median(verified):6.2f} s (verified), max {max(verified):.2f} s"
                    if verified
                    else "none verified"
                )
            )
            print("  outcomes: " + ", ".join(f"{n} {o}" for o, n in counts.items()), flush=True)


if __name__ == "__main__":
    main()
