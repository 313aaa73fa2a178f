"""``curveplan``: the command line.

Every failure a user can cause ends in one line on stderr that names the field and the reason,
and a non-zero exit status; a traceback means a bug in curveplan.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from pydantic import ValidationError

from mavlink.files import write_atomically
from service.pipeline import MISSION_FILES, make_plan, mission_file
from service.problems import validation_messages
from service.schemas import PAPER_EXAMPLE, PlanRequest

EXIT_USAGE = 2  # bad input: the request, a file, an argument


class UsageError(Exception):
    """A failure the user can fix; its message is printed as it is."""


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
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        args.run(args)
    except (UsageError, ValueError) as exc:
        # planner/ and mavlink/ raise ValueError subclasses whose messages name the field.
        print(f"curveplan {args.command}: {exc}", file=sys.stderr)
        return EXIT_USAGE
    return 0


if __name__ == "__main__":
    sys.exit(main())
