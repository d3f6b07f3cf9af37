"""``bench run PROCEDURE``: a campaign on a station, recorded; exit 0 passed, 1 failed, 2 unfinished."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import can

from bench.cli.arguments import fail, input_directory, input_file, output_directory
from bench.campaign.runner import EXIT_UNFINISHED, HISTORY, run_campaign
from bench.station.diagnose import can_open_failure
from bench.engine.events import Event, LogLine, Progress, StateChanged
from bench.cli.console import TimeLeft, header, summary_lines
from bench.records.record import SNAPSHOT
from bench.records.space import DiskFull, free_bytes, is_disk_full
from bench.records.text import shown, shown_lines
from bench.sgunit.errors import UnitError
from bench.station import DEFAULT_STATION, REPO_ROOT
from bench.turntable import TurntableFault


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("run", help="run a procedure (campaign) on a station, into a record",
                                   description="Run a procedure script from procedures/ on a station. Exit 0 when "
                                               "it finished and passed, 1 when it finished and failed, 2 when it "
                                               "could not finish (the record is kept; --resume DIR goes on).")
    parser.add_argument("procedure", help="procedure name (procedures/NAME.py) or a script path; "
                                          "`bench procedures` lists them with their parameters")
    parser.add_argument("--station", type=input_file("a station file (TOML)"),
                        help=f"station file (default {DEFAULT_STATION.relative_to(REPO_ROOT)};"
                        " on --resume the station the campaign started with)")
    parser.add_argument("--sim-unit", type=input_file("a simulated unit definition (TOML)"),
                        help="simulated unit definition (overrides a simulated station's)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE", help="a procedure parameter")
    parser.add_argument("--out", type=output_directory("a record directory"),
                        help="record directory (default reports/<serial>/<campaign id>)")
    parser.add_argument("--resume", type=input_directory("a campaign record directory"), metavar="DIR",
                        help="continue the interrupted campaign in DIR")
    parser.add_argument("--history", default=None, metavar="PATH|URL",
                        help="campaign history: an SQLite file or a database URL (sqlite:///…, "
                             "postgresql+psycopg://…); "
                             "default the station's [station] history, else its lab's [history] url, else "
                             f"{HISTORY.relative_to(REPO_ROOT)}")
    parser.add_argument("--operator", default="", metavar="NAME",
                        help="who runs the campaign, recorded in the record and shown in the report (without it the "
                             "report states the operator as not recorded and cannot be signed as it stands)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    printer = ProgressPrinter(sys.stderr)

    def opened(table, unit) -> None:  # noqa: ANN001 - the header, shown once the campaign's first event comes
        printer.header = header(args.procedure, table.station, unit.identity(), args.operator)

    try:
        outcome = run_campaign(args.procedure, args.station, sim_unit=args.sim_unit, assignments=args.param,
                               out=args.out, resume=args.resume, subscribers=[printer],
                               history=args.history, operator=args.operator, on_open=opened)
    except can.CanError as exc:  # one line, as `bench table status` says it: the interface and the likely cause
        return fail(can_open_failure(_station_for(args), exc))
    except (UnitError, TurntableFault, OSError, DiskFull) as exc:
        if is_disk_full(exc):
            return _disk_full(args, exc)
        if isinstance(exc, OSError):
            raise  # a path the system refuses: main's one line names it and its cause
        print(f"bench run: could not start: {exc}", file=sys.stderr)
        return EXIT_UNFINISHED
    if outcome.warning:
        print(f"\nbench run: warning: {shown_lines(outcome.warning)}", file=sys.stderr)
    if outcome.results is None:
        print(f"\nbench run: unfinished: {shown(outcome.detail)}\n  record kept in {outcome.directory}\n"
              f"  resume with: bench run {args.procedure} --resume {outcome.directory}", file=sys.stderr)
        return outcome.exit_code
    from bench.reports import render_report  # seconds of start-up that a refused or failed run need not pay

    html, pdf = render_report(outcome.directory)
    for line in summary_lines(outcome.results):
        print(line)
    print(f"{outcome.results['verdict']}  record {outcome.directory}\n      report {pdf} ({html.name})")
    return outcome.exit_code


def _disk_full(args: argparse.Namespace, exc: BaseException) -> int:
    """A full disk named as such, with the record and the command that resumes it once space is freed."""
    directory = getattr(exc, "directory", None) or args.resume or args.out
    where = Path(directory or REPO_ROOT / "reports")
    text = str(exc) if isinstance(exc, DiskFull) else str(DiskFull(where, free_bytes(where), exc.strerror or ""))
    if directory is not None and (Path(directory) / SNAPSHOT).is_file():
        text += (f"\n  record kept in {directory}\n  resume with: bench run {args.procedure} --resume {directory}"
                 " (once space is freed)")
    print(f"\nbench run: {text}", file=sys.stderr)
    return EXIT_UNFINISHED


def _station_for(args: argparse.Namespace):  # noqa: ANN202 - for the CAN failure's message only
    from bench.station import load_station

    return load_station(args.station or DEFAULT_STATION)


class ProgressPrinter:
    """The CLI's subscriber: a one-line progress bar on a terminal, plain lines otherwise."""

    def __init__(self, stream) -> None:  # noqa: ANN001
        self.stream = stream
        self.tty = stream.isatty()
        self._width = 0
        self._left = TimeLeft()
        self.header: str | None = None
        """Who measures what where: written before the campaign's first line (a refusal before it has none)."""

    def __call__(self, event: Event) -> None:
        if self.header is not None:
            self.stream.write(self.header + "\n")
            self.header = None
        if isinstance(event, Progress) and event.total:
            width = 30
            filled = round(width * event.done / event.total)
            estimate = self._left(event)
            left = "" if estimate is None else f"  {estimate[0] / 60:.0f} unit min / {estimate[1]:.0f} s wall left"
            phase = f"  {event.phase}" if event.phase else ""
            line = f"[{'#' * filled}{'.' * (width - filled)}] {event.done}/{event.total}{phase}{left}"
            if self.tty:
                line = line.ljust(self._width)  # a shorter line wipes the longer one before it
                self._width = len(line)
            self.stream.write(("\r" + line) if self.tty else line + "\n")
        elif isinstance(event, LogLine) and event.level in ("error", "warning"):
            self.stream.write(f"\n{'warning: ' if event.level == 'warning' else ''}{shown_lines(event.text)}\n")
        elif isinstance(event, StateChanged) and self.tty:
            self.stream.write(f"\n{event.state.value}{': ' + shown_lines(event.detail) if event.detail else ''}\n")
        self.stream.flush()
