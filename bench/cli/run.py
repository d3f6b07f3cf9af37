"""``bench run PROCEDURE``: a campaign on a station, recorded; exit 0 passed, 1 failed, 2 unfinished."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import can

from bench.campaign.runner import EXIT_UNFINISHED, HISTORY, run_campaign
from bench.engine.events import Event, LogLine, Progress, StateChanged
from bench.reports import render_report
from bench.sgunit.errors import UnitError
from bench.station import DEFAULT_STATION, REPO_ROOT
from bench.turntable import TurntableFault


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("run", help="run a procedure (campaign) on a station, into a record",
                                   description="Run a procedure script from procedures/ on a station. Exit 0 when "
                                               "it finished and passed, 1 when it finished and failed, 2 when it "
                                               "could not finish (the record is kept; --resume DIR goes on).")
    parser.add_argument("procedure", help="procedure name (procedures/NAME.py) or a script path")
    parser.add_argument("--station", type=Path, help=f"station file (default {DEFAULT_STATION.relative_to(REPO_ROOT)};"
                        " on --resume the station the campaign started with)")
    parser.add_argument("--sim-unit", type=Path, help="simulated unit definition (overrides a simulated station's)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE", help="a procedure parameter")
    parser.add_argument("--out", type=Path, help="record directory (default reports/<serial>/<campaign id>)")
    parser.add_argument("--resume", type=Path, metavar="DIR", help="continue the interrupted campaign in DIR")
    parser.add_argument("--history", default=HISTORY, metavar="PATH|URL",
                        help="campaign history: an SQLite file or a database URL (sqlite:///…, postgresql+psycopg://…)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    try:
        outcome = run_campaign(args.procedure, args.station, sim_unit=args.sim_unit, assignments=args.param,
                               out=args.out, resume=args.resume, subscribers=[ProgressPrinter(sys.stderr)],
                               history=args.history)
    except (UnitError, TurntableFault, can.CanError, OSError) as exc:
        print(f"\nbench run: could not start: {exc}", file=sys.stderr)
        return EXIT_UNFINISHED
    if outcome.warning:
        print(f"\nbench run: warning: {outcome.warning}", file=sys.stderr)
    if outcome.results is None:
        print(f"\nbench run: unfinished: {outcome.detail}\n  record kept in {outcome.directory}\n"
              f"  resume with: bench run {args.procedure} --resume {outcome.directory}", file=sys.stderr)
        return outcome.exit_code
    html, pdf = render_report(outcome.directory)
    print(f"{outcome.results['verdict']}  record {outcome.directory}\n      report {pdf} ({html.name})")
    return outcome.exit_code


class ProgressPrinter:
    """The CLI's subscriber: a one-line progress bar on a terminal, plain lines otherwise."""

    def __init__(self, stream) -> None:  # noqa: ANN001
        self.stream = stream
        self.tty = stream.isatty()

    def __call__(self, event: Event) -> None:
        if isinstance(event, Progress) and event.total:
            width = 30
            filled = round(width * event.done / event.total)
            left = "" if event.wall_seconds_left is None else (
                f"  {event.unit_seconds_left / 60:.0f} unit min / {event.wall_seconds_left:.0f} s wall left")
            line = f"[{'#' * filled}{'.' * (width - filled)}] {event.done}/{event.total}{left}"
            self.stream.write(("\r" + line) if self.tty else line + "\n")
        elif isinstance(event, LogLine) and event.level == "error":
            self.stream.write(f"\n{event.text}\n")
        elif isinstance(event, StateChanged) and self.tty:
            self.stream.write(f"\n{event.state.value}{': ' + event.detail if event.detail else ''}\n")
        self.stream.flush()
