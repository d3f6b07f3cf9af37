"""``bench gui``: the operator's window, on the embedded simulated station by default."""

from __future__ import annotations

import argparse

from bench.campaign.runner import load_procedure, station_history
from bench.cli.arguments import input_file, number
from bench.station import DEFAULT_STATION, load_station


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("gui", help="the operator's window (PyQt6)",
                                   description="The operator's GUI: station, live data, procedures, history. "
                                               "A simulated station is built in-process; a station served by "
                                               "`bench sim serve` or hardware is reached through its file.")
    parser.add_argument("--station", type=input_file("a station file (TOML)"), default=DEFAULT_STATION,
                        help="station file")
    parser.add_argument("--sim-unit", type=input_file("a simulated unit definition (TOML)"),
                        help="simulated unit definition (overrides a simulated station's)")
    parser.add_argument("--history", default=None, metavar="PATH|URL",
                        help="campaign history: an SQLite file or a database URL (sqlite:///…, postgresql+psycopg://…); "
                             "default: the station file's [station] history, else its lab's, else reports/history.sqlite")
    parser.add_argument("--procedure", default="run_to_run", help="procedure shown first")
    parser.add_argument("--no-connect", action="store_true",
                        help="do not open the station at start-up (Start waits for Connect on the Station tab)")
    parser.add_argument("--sim-speed", type=number(above=0.0, maximum=1000.0), default=1.0, metavar="X",
                        help="pace of a simulated station between campaigns, x real time")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    station = load_station(args.station)  # a bad station file is a ConfigError (exit 2) before any window opens
    load_procedure(args.procedure)  # and so is a procedure that does not exist
    history = args.history if args.history is not None else station_history(station)
    from bench.gui.app import run_gui  # Qt is loaded only for this command
    from bench.gui.window import GuiSettings

    return run_gui(GuiSettings(station=args.station, sim_unit=args.sim_unit, history=history,
                               connect=not args.no_connect, idle_speed=args.sim_speed, procedure=args.procedure))
