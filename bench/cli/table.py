"""``bench table status|move|rate|stop|home``: the turntable from the command line (degrees).

``status`` only reads (SDO): it changes no drive's NMT or CiA 402 state. With a simulated station
file each command starts a fresh simulated table at home, so a move is not there at the next status:
to keep a simulated table between commands, serve it with ``bench sim serve`` and pass the client
station file it writes (``--station reports/served-station.toml``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import can

from bench.cli.arguments import fail, number
from bench.station.diagnose import can_open_failure
from bench.config import ConfigError
from bench.station import AXIS_NAMES, DEFAULT_STATION, load_station
from bench.backends import open_table
from bench.turntable import Turntable, TurntableFault


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser("table", help="drive the 3-axis turntable",
                                   description="Drive the 3-axis turntable of a station (angles in degrees).")
    actions = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--station", type=Path, default=DEFAULT_STATION,
                        help="station file (default: the ideal simulated station)")
    common.add_argument("--json", action="store_true", help="print one JSON object")
    common.add_argument("--can-log", type=Path, default=None,
                        help="CAN log file, .asc or .blf (default: reports/can/<station>-<time>.asc)")
    actions.add_parser("status", parents=[common], help="actual angles, rates and drive states")
    move = actions.add_parser("move", parents=[common], help="move to angles and wait until settled")
    for name in AXIS_NAMES:
        move.add_argument(f"--{name}", type=number(-3600.0, 3600.0, unit="deg"), metavar="DEG",
                          help=f"{name} axis target, deg (checked against the station's soft limits)")
    rate = actions.add_parser("rate", parents=[common], help="run one axis at a rate, then stop")
    rate.add_argument("--axis", choices=AXIS_NAMES, required=True)
    rate.add_argument("--rate", type=number(-1000.0, 1000.0, unit="deg/s"), required=True, metavar="DEG_S",
                      help="rate, deg/s (checked against the axis's rate limit)")
    rate.add_argument("--duration", type=number(above=0.0, maximum=86400.0, unit="s"), default=5.0, metavar="S",
                      help="station seconds to hold the rate")
    actions.add_parser("stop", parents=[common], help="decelerate every axis and hold")
    actions.add_parser("home", parents=[common], help="run every axis's homing method")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    station = load_station(args.station)
    if args.action == "move" and all(getattr(args, name) is None for name in AXIS_NAMES):
        raise ConfigError("command line", "move", "at least one of " + ", ".join(f"--{n}" for n in AXIS_NAMES))
    simulated = station.simulation is not None
    try:
        table = open_table(station, args.can_log, start=args.action != "status")
    except (can.CanError, OSError) as exc:
        return fail(can_open_failure(station, exc))
    except TurntableFault as exc:
        return fail(f"table fault: {exc}")
    try:
        result = _ACTIONS[args.action](table, args)
    except TurntableFault as exc:
        return fail(f"table fault: {exc}")
    finally:
        table.close()
    _print(result, args.json)
    if simulated and not args.json:
        print(f"note: {args.station} is simulated in this process: the table starts at home for each command; "
              f"keep one running with `bench sim serve --station {args.station}` and use the station file it "
              f"writes (reports/served-station.toml)", file=sys.stderr)
    return 0


def _status(table: Turntable, args: argparse.Namespace) -> dict:
    reading = table.status() if args.action == "status" else table.read()
    return {"time_s": reading.time, "fault": reading.fault or "none",
            "axes": {name: {"angle_deg": math.degrees(a.angle), "rate_deg_s": math.degrees(a.rate),
                            "state": a.state, "statusword": f"0x{a.statusword:04X}"}
                     for name, a in reading.axes.items()}}


def _move(table: Turntable, args: argparse.Namespace) -> dict:
    targets = {name: math.radians(getattr(args, name)) for name in AXIS_NAMES if getattr(args, name) is not None}
    result = table.move_to(**targets)
    angles = dict(zip((f"{name}_deg" for name in AXIS_NAMES), map(math.degrees, result.angles)))
    return {**angles, "settled": result.settled, "sim_seconds": result.time}


def _rate(table: Turntable, args: argparse.Namespace) -> dict:
    reached = table.run_rate(args.axis, math.radians(args.rate))
    held = table.measure_rate(args.axis, args.duration)
    table.stop(args.axis)
    result = {"axis": args.axis, "commanded_deg_s": args.rate,
              "reached_deg_s": math.degrees(reached.measured), "mean_rate_deg_s": math.degrees(held.measured),
              "u_rate_deg_s": math.degrees(held.uncertainty), "over_s": held.window, "sim_seconds": table.time}
    check = table.master.sync_period_check()
    if check is not None:
        result["sync_period_mean_ms"], result["sync_gap_max_ms"] = check[0] * 1e3, check[1] * 1e3
    return result


def _stop(table: Turntable, args: argparse.Namespace) -> dict:
    table.stop()
    return _status(table, args)


def _home(table: Turntable, args: argparse.Namespace) -> dict:
    table.home()
    return _status(table, args)


_ACTIONS = {"status": _status, "move": _move, "rate": _rate, "stop": _stop, "home": _home}


def _print(result: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(result))
        return
    for key, value in result.items():
        if key == "axes":
            for name, axis in value.items():
                print(f"{name:<7} {axis['angle_deg']:12.6f} deg  {axis['rate_deg_s']:10.6f} deg/s  "
                      f"{axis['state']} ({axis['statusword']})")
        elif isinstance(value, float):
            print(f"{key:<16} {value:.6f}")
        else:
            print(f"{key:<16} {value}")
