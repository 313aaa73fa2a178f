"""``curveplan``: the command line.

Every failure a user can cause ends in one line on stderr that names the field and the reason,
and a non-zero exit status; a traceback means a bug in curveplan.

Each command imports what only it needs when it runs: ``curveplan plan`` loads the planner and
no link, settings or cluster code (a sixth of its memory on a million-node grid).
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from contextlib import ExitStack, contextmanager
from pathlib import Path

from pydantic import ValidationError

from mavlink.errors import MissionTransferError
from mavlink.mission import diff_items
from mavlink.mission.files import (
    MissionFileWarning,
    PlanFile,
    read_mission_file,
    read_plan_file,
    write_atomically,
)
from service.pipeline import MISSION_FILES, make_plan, mission_file, stored_missions
from service.schemas import PAPER_EXAMPLE, PlanRequest
from service.validation_messages import validation_messages

EXIT_TRANSFER = 1  # the autopilot or the link failed; the message says which and why
EXIT_USAGE = 2  # bad input: the request, a file, an argument
EXIT_SOME_FAILED = 1  # batch: some lines were not planned; their files say why
#: How long ``curveplan batch --scheduler`` waits to reach the scheduler.
SCHEDULER_TIMEOUT_S = 10.0


class UsageError(Exception):
    """A failure the user can fix; its message is printed as it is."""


class CommandError(Exception):
    """A command failed for the reason its message gives, with exit status ``status``."""

    def __init__(self, message: str, status: int) -> None:
        super().__init__(message)
        self.status = status


@contextmanager
def upload_failures() -> Iterator[None]:
    """A failed upload as :class:`CommandError`: its message says which type failed, why, and
    what was uploaded before it; the status is its cause's."""
    from service.uploads import PlanUploadError

    try:
        yield
    except PlanUploadError as exc:
        status = EXIT_TRANSFER if isinstance(exc.cause, MissionTransferError) else EXIT_USAGE
        raise CommandError(str(exc), status) from exc


def read_request(path: str) -> PlanRequest:
    """Parse and validate a request file ("-" reads standard input)."""
    try:
        text = sys.stdin.read() if path == "-" else Path(path).read_text()
    except OSError as exc:
        raise UsageError(f"{path}: cannot read: {exc.strerror}") from exc
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise UsageError(f"{path}: malformed JSON at line {exc.lineno} column {exc.colno}: "
                         f"{exc.msg}") from exc
    try:
        return PlanRequest.model_validate(data)
    except ValidationError as exc:
        field, reason = validation_messages(exc)[0]
        raise UsageError(f"{field}: {reason}") from exc


def write_outputs(document: dict, request: PlanRequest, out_dir: Path) -> list[Path]:
    """``plan.json``, the mission files and the figures into ``out_dir``, each file replaced
    whole or not at all."""
    # Imported here: matplotlib costs a second to load, and plain `curveplan plan` needs none.
    from service.figures import write_figures

    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"--out: cannot create {out_dir}: {exc.strerror}") from exc
    texts = {"plan.json": json.dumps(document, indent=2)}
    for fmt in MISSION_FILES:
        text = mission_file(document, fmt)
        if text is not None:
            texts[f"mission.{fmt}"] = text
    written = []
    for name, text in texts.items():
        write_atomically(out_dir / name, text)
        written.append(out_dir / name)
    return written + write_figures(document, request, out_dir)


def cmd_plan(args: argparse.Namespace) -> None:
    request = read_request(args.request)
    document = make_plan(request)
    if args.out is None:
        print(json.dumps(document, indent=2 if args.pretty else None))
        return
    for path in write_outputs(document, request, Path(args.out)):
        print(path)


# Hand-written: 15 lines, where tqdm or rich would be a runtime dependency of every install.
class ProgressBar:
    """``[#####.....] 12/33 items`` on stderr, redrawn in place; silent when stderr is no
    terminal unless ``always`` (then one line at the end)."""

    WIDTH = 30

    def __init__(self, stream=sys.stderr, always: bool = False) -> None:
        self._stream = stream
        self._live = always or stream.isatty()

    def __call__(self, done: int, total: int) -> None:
        if not self._live:
            return
        filled = self.WIDTH * done // max(total, 1)
        bar = "#" * filled + "." * (self.WIDTH - filled)
        end = "\n" if done >= total else ""
        self._stream.write(f"\r[{bar}] {done}/{total} items{end}")
        self._stream.flush()


def timeout_seconds(text: str) -> float:
    """``--timeout``: seconds, within the bounds the REST API's ``timeout_s`` has."""
    from service.uploads import MAX_TIMEOUT_S, MIN_TIMEOUT_S

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of seconds, got {text!r}") from None
    if not MIN_TIMEOUT_S <= value <= MAX_TIMEOUT_S:  # NaN fails this too
        raise argparse.ArgumentTypeError(
            f"must be from {MIN_TIMEOUT_S:g} to {MAX_TIMEOUT_S:g} s, got {text}"
        )
    return value


def read_upload_file(path: str, flavour: str | None) -> PlanFile:
    """What ``curveplan upload`` sends of ``path``: a ``.plan``'s mission, fence and rally points
    (:func:`read_plan_file`); any other file's mission alone (:func:`read_mission_file`, which
    tells QGC WPL 110 from a plan by content: ArduPilot's missions are ``.txt``). What the
    reader renumbered or left out is said on stderr before anything flies, one line each."""

    def say(warning: MissionFileWarning) -> None:
        print(f"curveplan upload: warning: {warning}", file=sys.stderr)

    if Path(path).suffix.lower() == ".plan":
        return read_plan_file(path, flavour=flavour, on_warning=say)
    return PlanFile(read_mission_file(path, flavour=flavour, on_warning=say))


def cmd_upload(args: argparse.Namespace) -> None:
    from mavlink.gcs.vehicles import VehicleLinks, vehicle_at
    from service.uploads import reports_document, upload_plan

    plan = read_upload_file(args.file, args.flavour)
    with VehicleLinks() as links, upload_failures():
        reports = upload_plan(
            plan,
            vehicle_at(args.target),
            links,
            verify=args.verify,
            timeout_s=args.timeout,
            progress=ProgressBar(),
        )
    print(json.dumps(reports_document(reports), indent=2))


def cmd_mock_autopilot(args: argparse.Namespace) -> None:
    from mavlink.mock.autopilot import serve_forever

    serve_forever(
        args.listen,
        loss=args.loss,
        seed=args.seed,
        capacity=args.capacity,
        flavour=args.flavour,
        store_path=args.store,
    )


def cmd_serve(args: argparse.Namespace) -> None:
    from service.app import serve

    serve(host=args.host, port=args.port)


def cluster_workers(text: str) -> int:
    """``--workers``: a count of Dask worker processes, at least 1."""
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}")
    return int(text)


def scheduler_option(text: str) -> str:
    """``--scheduler``: a Dask scheduler's address."""
    from service.batch import scheduler_address

    try:
        return scheduler_address(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def batch_client(
    args: argparse.Namespace, workers: int, stack: ExitStack
):  # -> distributed.Client
    """A client of the scheduler ``--scheduler`` names, or of a new ``LocalCluster`` of
    ``workers`` processes on loopback (no dashboard), closed with ``stack``."""
    from distributed import Client

    from service.batch import local_cluster

    if args.scheduler is not None:
        try:
            return stack.enter_context(Client(args.scheduler, timeout=SCHEDULER_TIMEOUT_S))
        except (OSError, TimeoutError) as exc:
            raise UsageError(f"--scheduler: cannot reach {args.scheduler}: {exc}") from exc
    return stack.enter_context(Client(stack.enter_context(local_cluster(workers))))


def cmd_batch(args: argparse.Namespace) -> int:
    from service.batch import BatchFolder, run_batch, warm_up
    from service.settings import Settings, available_cpus
    from service.store import PlanStore, StoreError

    path, out_dir = Path(args.requests), Path(args.out)
    if not path.is_file():
        raise UsageError(f"{path}: no such file")
    limits = Settings().limits()  # the service's limits: CURVEPLAN_MAX_* as the API reads them
    workers = available_cpus() if args.workers is None else args.workers
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"--out: cannot create {out_dir}: {exc.strerror}") from exc
    with ExitStack() as stack:
        store = None
        if args.store is not None:
            try:
                store = stack.enter_context(PlanStore(args.store))
            except (StoreError, ValueError) as exc:  # the message names the file or database
                raise UsageError(f"--store: {exc}") from exc
        started = time.perf_counter()
        client = batch_client(args, workers, stack)
        client.run(warm_up)
        ready_s = time.perf_counter() - started
        try:
            tally = run_batch(client, path, BatchFolder(out_dir, store), limits,
                              ProgressBar(sys.stderr))
        except OSError as exc:
            raise UsageError(f"{path}: cannot read: {exc.strerror}") from exc
    where = (args.scheduler if args.scheduler
             else f"{workers} local worker{'s' if workers > 1 else ''}")
    lines = [
        f"curveplan batch: {tally.planned} planned, {tally.failed} failed in "
        f"{tally.seconds:.2f} s: {tally.plans_per_second:.1f} plans/s on {where} "
        f"(ready in {ready_s:.1f} s); files in {out_dir}",
        *(f"curveplan batch: {error.message}" for error in tally.first_errors or ()),
    ]
    if tally.failed > len(tally.first_errors or ()):
        lines.append(f"curveplan batch: ... and {tally.failed - len(tally.first_errors or ())} "
                     f"more failures: {out_dir}/<line>.error.json")
    print("\n".join(lines), file=sys.stderr)
    return EXIT_SOME_FAILED if tally.failed else 0


def cmd_openapi(args: argparse.Namespace) -> None:
    from service.app import write_openapi

    print(write_openapi())


def cmd_demo(args: argparse.Namespace) -> None:
    """The paper's 4x4 example end to end: plan, files, upload to a mock autopilot, read back."""
    from mavlink.gcs.vehicles import VehicleLinks, vehicle_at
    from mavlink.mock.autopilot import MockAutopilot
    from service.uploads import upload_plan

    request = PlanRequest.model_validate(json.loads(PAPER_EXAMPLE.read_text()))
    document = make_plan(request)
    out_dir = Path(args.out or tempfile.mkdtemp(prefix="curveplan-demo-"))
    write_outputs(document, request, out_dir)
    missions = stored_missions(document)
    mission = missions.mission
    with (
        MockAutopilot("udpin:127.0.0.1:0", flavour=request.mission.flavour) as autopilot,
        VehicleLinks() as links,
        upload_failures(),
    ):
        vehicle = vehicle_at(autopilot.gcs_url)
        report = upload_plan(
            missions, vehicle, links, verify=True, timeout_s=30, progress=ProgressBar()
        )["mission"]
        with links.session(vehicle, timeout_s=30) as client:
            held = client.download()
    differences = diff_items(mission.items, held)
    path, ties = document["path"], document["ties"]
    lines = [
        f"grid {request.grid.rows} x {request.grid.cols}, objective {document['objective']}, "
        f"method {document['method']}: {document['paths_examined']} paths examined",
        *(
            f"  tie {i}: nodes {t['nodes']} costs {t['costs']} "
            f"sign changes {t['curvature']['sign_changes']}"
            for i, t in enumerate(ties)
        ),
        f"chosen by curvature ({document['tie_break']['decided_by']}): nodes {path['nodes']}",
        f"curve {document['curve']['kind']}: {document['curve']['length_m']:.1f} m, "
        f"{len(document['waypoints'])} waypoints every {document['waypoint_spacing_m']:.2f} m",
        f"mission: {len(mission.items)} items uploaded to the mock autopilot in "
        f"{report.duration_s * 1000:.0f} ms, verified {report.verified}",
        "read back: " + ("identical" if not differences else "; ".join(differences)),
        f"files and figures in {out_dir}",
    ]
    print("\n".join(lines))
    if differences or not report.verified:
        raise MissionTransferError("the mission read back differs from the one uploaded")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="curveplan", description="Plan drone missions on weighted grids and fly them."
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    plan = commands.add_parser("plan", help="plan a request and print the plan document")
    plan.add_argument(
        "request",
        nargs="?",
        default=str(PAPER_EXAMPLE),
        help="request JSON file, or - for stdin (default: the paper's 4x4 example)",
    )
    plan.add_argument("--pretty", action="store_true", help="indent the JSON")
    plan.add_argument(
        "--out",
        metavar="DIR",
        help="write plan.json, mission.waypoints/.plan/.geojson and the figures into DIR",
    )
    plan.set_defaults(run=cmd_plan)

    demo = commands.add_parser(
        "demo", help="the paper's 4x4 example end to end, flown to a built-in mock autopilot"
    )
    demo.add_argument("--out", metavar="DIR", help="keep the files here (default: a temp dir)")
    demo.set_defaults(run=cmd_demo)

    serve = commands.add_parser("serve", help="run the REST API (with an embedded autopilot)")
    serve.add_argument("--host", default="127.0.0.1")
    serve.add_argument("--port", type=int, default=8000)
    serve.set_defaults(run=cmd_serve)

    upload = commands.add_parser(
        "upload", help="upload a mission file (a .plan: its mission, fence and rally points)"
    )
    upload.add_argument(
        "file",
        help="mission file: QGC WPL 110 (.waypoints, ArduPilot's .txt) or .plan (its mission, "
        "then its fence and rally points, each replaced whole or not at all)",
    )
    upload.add_argument(
        "--target", required=True, help="MAVLink URL, e.g. udpout:127.0.0.1:14550"
    )
    upload.add_argument("--verify", action="store_true", help="read back and compare")
    upload.add_argument("--timeout", type=timeout_seconds, default=30.0, metavar="S")
    upload.add_argument("--flavour", choices=("ardupilot", "px4"), default=None)
    upload.set_defaults(run=cmd_upload)

    mock = commands.add_parser("mock-autopilot", help="run curveplan's mock autopilot")
    mock.add_argument("--listen", default="udpin:127.0.0.1:14550", help="udpin:/tcpin: URL")
    mock.add_argument("--loss", type=float, default=0.0, help="drop fraction, each direction")
    mock.add_argument("--seed", type=int, default=0)
    mock.add_argument("--capacity", type=int, default=724)
    mock.add_argument("--flavour", choices=("ardupilot", "px4"), default="ardupilot")
    mock.add_argument("--store", metavar="FILE", help="keep the missions in this JSON file")
    mock.set_defaults(run=cmd_mock_autopilot)

    batch = commands.add_parser(
        "batch", help="plan a file of requests, one per line, on a Dask cluster"
    )
    batch.add_argument("requests", metavar="REQUESTS.jsonl",
                       help="plan requests, one JSON object per line (blank lines skipped)")
    batch.add_argument("--out", metavar="DIR", required=True,
                       help="write DIR/<line>.json for each plan, DIR/<line>.error.json for "
                       "each line that failed")
    batch.add_argument("--scheduler", metavar="tcp://HOST:PORT", type=scheduler_option,
                       help="plan on this Dask scheduler's cluster (default: a local one)")
    batch.add_argument("--store", metavar="DATABASE",
                       help="also store every plan, as POST /plan does (a SQLite file, or a "
                       "postgresql:// URL)")
    batch.add_argument("--workers", type=cluster_workers, metavar="N",
                       help="processes of the local cluster (default: the CPUs)")
    batch.set_defaults(run=cmd_batch)

    openapi = commands.add_parser("openapi", help="regenerate openapi/openapi.json")
    openapi.set_defaults(run=cmd_openapi)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    # What the imports made lives as long as the process: the collector need not walk it again
    # (a full collection of it costs ~70 ms, and a million-node plan triggers one).
    gc.freeze()
    args = build_parser().parse_args(argv)
    status = None
    try:
        status = args.run(args)
    except (UsageError, ValueError) as exc:
        # planner/ and mavlink/ raise ValueError subclasses for bad input, whose messages name
        # the field: mavlink's InvalidInput branch (a mission file, a link URL) is one.
        print(f"curveplan {args.command}: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except MissionTransferError as exc:
        print(f"curveplan {args.command}: {exc}", file=sys.stderr)
        return EXIT_TRANSFER
    except CommandError as exc:
        print(f"curveplan {args.command}: {exc}", file=sys.stderr)
        return exc.status
    except BrokenPipeError:
        # The reader went away (`curveplan plan | head`): nothing is wrong with the plan. Point
        # stdout at /dev/null so that the interpreter's final flush does not fail again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    # A command answers its own status when it has one to tell (batch: some lines failed).
    return status or 0


if __name__ == "__main__":
    sys.exit(main())
