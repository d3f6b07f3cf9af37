"""``bench table status|commission|move|rate|stop|home``: the turntable from the command line (degrees).

``status`` and ``commission`` only read (SDO): they change no drive's NMT or CiA 402 state. ``commission`` says,
per axis, what the drive has (from its EDS/DCF or probed), what the bench will use and write, its units and
their resolution against what the station asks, and what is missing with the key or object that would make it
run; it exits 1 when an axis could not run. With a simulated station
file each command starts a fresh simulated table at home, so a move is not there at the next status:
to keep a simulated table between commands, serve it with ``bench sim serve`` and pass the client
station file it writes (``--station reports/served-station.toml``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import can

from bench.cli.arguments import fail, input_file, number, output_file
from bench.station.diagnose import can_open_failure
from bench.checked_toml import ConfigError
from bench.station import AXIS_NAMES, DEFAULT_STATION, load_station
from bench.backends import open_table
from bench.turntable import Turntable, TurntableFault
from bench.turntable.commissioning import Description, report


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser("table", help="drive the 3-axis turntable",
                                   description="Drive the 3-axis turntable of a station (angles in degrees).")
    actions = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--station", type=input_file("a station file (TOML)"), default=DEFAULT_STATION,
                        help="station file (default: the ideal simulated station)")
    common.add_argument("--json", action="store_true", help="print one JSON object")
    common.add_argument("--can-log", type=output_file("a CAN log file", (".asc", ".blf")), default=None,
                        help="CAN log file, .asc or .blf (default: reports/can/<station>-<time>.asc)")
    actions.add_parser("status", parents=[common], help="actual angles, rates and drive states")
    actions.add_parser("commission", parents=[common],
                       help="what each drive has and what the bench would use, write and lacks (reads only)")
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
        table = open_table(station, args.can_log, start=args.action not in ("status", "commission"))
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
    if args.action == "commission":
        print(json.dumps(result) if args.json else commission_text(result))
        return 1 if any(axis["missing"] for axis in result["axes"].values()) else 0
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


def _commission(table: Turntable, args: argparse.Namespace) -> dict:
    turntable = table.master.station.turntable
    return {"station": str(args.station), "axes": {
        name: {"node_id": axis.config.node_id,
               **report(Description.of(axis.config, axis.probe), axis.config, turntable)}
        for name, axis in table.axes.items()}}


def commission_text(result: dict) -> str:
    """The commissioning report for a terminal: one block per axis."""
    lines = []
    for name, axis in result["axes"].items():
        digest = f" (sha256 {axis['digest'][:16]})" if axis["digest"] else ""
        ident = axis["identity"]
        lines += [f"{name} (node {axis['node_id']}): {axis['description']}{digest}",
                  f"  identity     vendor {_hex(ident['vendor_id'])}, product {_hex(ident['product_code'])}, "
                  f"revision {_hex(ident['revision'])}, serial {_hex(ident['serial'])}",
                  f"  device type  {axis['device_type']}; supported drive modes 0x6502 {axis['supported_modes']}",
                  f"  writes       {', '.join(axis['required_writes'])} (required)"]
        lines += [f"               {entry}" for entry in axis["optional"]["write"]]
        lines += [f"  read-only    {entry}" for entry in axis["optional"]["read-only"]]
        lines += [f"  absent       {entry}" for entry in axis["optional"]["absent"]]
        if axis["units"]:
            units = axis["units"]
            lines.append(f"  units        position {units['position']} ({units['from'][0]}), velocity "
                         f"{units['velocity']} ({units['from'][1]}), acceleration {units['acceleration']} "
                         f"({units['from'][2]})")
            res = axis["resolution"]
            lines += [f"  resolution   position {res['position_step_arcsec']:.4g} arcsec per unit (window "
                      f"{res['position_window_arcsec']:g} arcsec); velocity {res['velocity_step_deg_s']:.4g} deg/s per "
                      f"unit, within 0.1 % from {res['slowest_rate_within_0.1%_deg_s']:.4g} deg/s",
                      f"               max rate {res['max_rate_deg_s']:g} deg/s {res['max_rate_error']:.4%} off, "
                      f"homing rate {res['homing_rate_error']:.4%} off, max acceleration "
                      f"{res['max_accel_deg_s2']:g} deg/s^2 {res['max_accel_error']:.4%} off"]
        lines += [f"  MISSING      {problem}" for problem in axis["missing"]] or ["  missing      none: it can run"]
    return "\n".join(lines)


def _hex(value: int | None) -> str:
    return "-" if value is None else f"0x{value:08X}"


_ACTIONS = {"status": _status, "commission": _commission, "move": _move, "rate": _rate, "stop": _stop,
            "home": _home}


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
