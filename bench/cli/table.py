"""``bench table status|move|rate|stop|home``: the turntable from the command line (degrees).

``status`` only reads (SDO): it changes no drive's NMT or CiA 402 state. With a simulated station
each command starts a fresh simulated table at home.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import can

from bench.station import AXIS_NAMES, DEFAULT_STATION, load_station
from bench.station.open import open_table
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
        move.add_argument(f"--{name}", type=float, metavar="DEG", help=f"{name} axis target, deg")
    rate = actions.add_parser("rate", parents=[common], help="run one axis at a rate, then stop")
    rate.add_argument("--axis", choices=AXIS_NAMES, required=True)
    rate.add_argument("--rate", type=float, required=True, metavar="DEG_S", help="rate, deg/s")
    rate.add_argument("--duration", type=float, default=5.0, metavar="S",
                      help="station seconds to hold the rate (default 5)")
    actions.add_parser("stop", parents=[common], help="decelerate every axis and hold")
    actions.add_parser("home", parents=[common], help="run every axis's homing method")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    station = load_station(args.station)
    try:
        table = open_table(station, args.can_log, start=args.action != "status")
    except (can.CanError, OSError) as exc:
        print(f"bench: error: cannot open CAN {station.can.interface} channel {station.can.channel!r} "
              f"({args.station}): {exc}", file=sys.stderr)
        return 2
    except TurntableFault as exc:
        print(f"bench: table fault: {exc}", file=sys.stderr)
        return 1
    try:
        result = _ACTIONS[args.action](table, args)
    except TurntableFault as exc:
        print(f"bench: table fault: {exc}", file=sys.stderr)
        return 1
    finally:
        table.close()
    _print(result, args.json)
    return 0


def _status(table: Turntable, args: argparse.Namespace) -> dict:
    reading = table.status() if args.action == "status" else table.read()
    return {"time_s": reading.time, "fault": reading.fault,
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
