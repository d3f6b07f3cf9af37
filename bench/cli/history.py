"""``bench history``: the campaigns in the history database, queried, exported, rebuilt from the records,
and the control charts of a station's check-standard unit. Reading creates nothing; exit 2 on a bad database."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bench.campaign.runner import station_history
from bench.cli.arguments import input_directory, input_file, integer, output_file
from bench.history import History
from bench.history.chart_plot import plot
from bench.history.control_chart import METHODS, SHEWHART, check_standard_charts, station_chart
from bench.history.display import figures_text, local_time
from bench.history.entry import VERDICTS
from bench.history.export import to_csv, to_json
from bench.history.location import require_existing
from bench.history.store import DEFAULT_HISTORY
from bench.checked_toml import ConfigError
from bench.records.text import shown
from bench.outcome import ExitCode
from bench.station import load_station

EXIT_OK, EXIT_ALARM, EXIT_BAD_INPUT = ExitCode.OK, ExitCode.FAILED, ExitCode.UNFINISHED


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "history", help="query the campaign history; --rebuild it from records; --chart a check standard",
        description="List the campaigns of the history (default reports/history.sqlite), filtered; export them; "
                    "rebuild rows from record directories; draw the control chart of a check-standard unit, or "
                    "list the state of a station's check standards (exit 1 when the latest campaign is out of "
                    "control).")
    parser.add_argument("--history", default=None, metavar="PATH|URL",
                        help="an SQLite file or a database URL (sqlite:///…, postgresql+psycopg://…)")
    parser.add_argument("--station-file", type=input_file("a station file (TOML)"), metavar="FILE",
                        help="the history this station file's campaigns go to ([station] history, else its lab's)")
    parser.add_argument("--unit", help="a unit's serial number")
    parser.add_argument("--station", help="a station's name ([station] name of its file)")
    parser.add_argument("--procedure", help="a procedure name")
    parser.add_argument("--verdict", choices=VERDICTS)
    parser.add_argument("--since", metavar="DATE", help="campaigns started on or after (YYYY-MM-DD or a campaign id)")
    parser.add_argument("--until", metavar="DATE", help="campaigns started on or before")
    output = parser.add_mutually_exclusive_group()
    output.add_argument("--json", action="store_true", help="one JSON list")
    output.add_argument("--csv", action="store_true", help="CSV, one column per key figure")
    action = parser.add_mutually_exclusive_group()
    action.add_argument("--rebuild", nargs="+", type=input_directory("a directory of records"), metavar="DIR",
                        help="write the rows of every record under DIR… from the records alone")
    action.add_argument("--flush", action="store_true", help="write the rows queued while the database was down")
    action.add_argument("--chart", metavar="FIGURE", help="control chart of a key figure of --unit on --station")
    action.add_argument("--alarms", action="store_true",
                        help="the state of the --station-file's check standards ([control_chart]); exit 1 if any "
                             "is out of control at its latest campaign")
    parser.add_argument("--method", choices=METHODS, default=SHEWHART, help="chart: Shewhart individuals or EWMA")
    parser.add_argument("--baseline", type=integer(2, 10_000), default=10,
                        help="chart: campaigns that set the limits (10)")
    parser.add_argument("--plot", type=output_file("a chart file", (".png", ".svg")), metavar="FILE",
                        help="chart: write it as FILE (.png or .svg)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    _check_options(args)
    if args.history is None and args.station_file is not None:
        args.history = station_history(load_station(args.station_file))
    target = args.history if args.history is not None else DEFAULT_HISTORY
    history = History(target)
    if args.rebuild:
        rebuilt = history.rebuild(args.rebuild)
        if not rebuilt.entries and not rebuilt.problems:
            raise ConfigError("command line", "--rebuild", "directories holding campaign records (none found under "
                              "them)", " ".join(map(str, args.rebuild)))
        for problem in rebuilt.problems:
            print(f"skipped: {problem}", file=sys.stderr)
        print(f"{len(rebuilt.entries)} record(s) written to {history.name}")
        return EXIT_BAD_INPUT if rebuilt.problems else EXIT_OK
    if args.flush:
        print(f"{history.flush()} queued row(s) written to {history.name}")
        return EXIT_OK
    if str(target) == str(DEFAULT_HISTORY) and not Path(DEFAULT_HISTORY).exists():
        print(f"no campaigns yet ({DEFAULT_HISTORY} does not exist)")
        return EXIT_OK
    require_existing(history.url)
    if args.chart:
        return _chart(history, args)
    if args.alarms:
        return _alarms(history, args)
    entries = history.entries(unit=args.unit, station=args.station, procedure=args.procedure, verdict=args.verdict,
                              since=args.since, until=args.until)
    if args.json:
        print(to_json(entries))
    elif args.csv:
        sys.stdout.write(to_csv(entries))
    else:
        for e in entries:
            print(f"{local_time(e.started)}  {shown(e.station):<12} {shown(e.unit_serial):<20} "
                  f"{shown(e.procedure):<22} {e.verdict:<10} {figures_text(e.key_figures):<48}  {shown(e.record_path)}")
        if not entries:
            print("no campaigns match" if _filtered(args) else "no campaigns yet")
    return EXIT_OK


def _chart(history: History, args: argparse.Namespace) -> int:
    if not args.unit or not args.station:
        raise ConfigError("command line", "--chart", "the check-standard --unit and the --station with it")
    entries = history.entries(unit=args.unit, station=args.station, procedure=args.procedure)
    if not entries:
        raise ConfigError("command line", "--unit/--station",
                          f"a unit with campaigns on that station in {history.name}",
                          f"{args.unit} on {args.station}")
    figures = sorted({k for e in entries for k in e.key_figures})
    if args.chart not in figures:
        raise ConfigError("command line", "--chart", f"a key figure of {args.unit} on {args.station} "
                          f"({', '.join(figures) or 'none recorded'})", args.chart)
    drawn = station_chart(history, station=args.station, unit=args.unit, figure=args.chart,
                          procedure=args.procedure, method=args.method, baseline=args.baseline)
    for i, p in enumerate(drawn.points, 1):
        flag = "OUT " + p.reason if p.out else ("baseline" if i <= drawn.baseline else "")
        print(f"{i:3d}  {p.started}  {p.value:12.6g}  {p.statistic:12.6g}  [{p.lower:.6g}, {p.upper:.6g}]  {flag}")
    if args.plot:
        print(f"chart {plot(drawn, args.plot)}")
    print(drawn.summary())
    return EXIT_ALARM if drawn.points and drawn.points[-1].out else EXIT_OK


def _alarms(history: History, args: argparse.Namespace) -> int:
    if args.station_file is None:
        raise ConfigError("command line", "--alarms", "the --station-file whose [control_chart] names its check "
                          "standards")
    station = load_station(args.station_file)
    config = station.control_chart
    if not config.check_standards:
        raise ConfigError(args.station_file, "control_chart.check_standards", "the serial numbers of the station's "
                          "check standards (it names none)")
    alarm = False
    for serial, charts in check_standard_charts(history, station=station.name, config=config):
        if not charts:
            print(f"{serial} on {station.name}: fewer than two finished campaigns, nothing to chart yet")
        for drawn in charts:
            alarm |= drawn.points[-1].out
            print(drawn.summary())
    return EXIT_ALARM if alarm else EXIT_OK


def _check_options(args: argparse.Namespace) -> None:
    """Options that belong to another action are refused, not ignored."""
    chart_only = [o for o, given in (("--plot", args.plot is not None), ("--method", args.method != SHEWHART),
                                     ("--baseline", args.baseline != 10)) if given]
    if chart_only and not args.chart:
        raise ConfigError("command line", chart_only[0], "--chart FIGURE with it (it only shapes a control chart)")


def _filtered(args: argparse.Namespace) -> bool:
    return any(getattr(args, k) is not None for k in ("unit", "station", "procedure", "verdict", "since", "until"))
