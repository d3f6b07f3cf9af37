"""``bench unit info|stream|calibration``: talk to the SG unit named by a station file or a port URL."""

from __future__ import annotations

import argparse
import csv
import json
import sys
from contextlib import ExitStack
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from bench.config import ConfigError
from bench.sgunit import calfile
from bench.sgunit.driver import UnitDriver
from bench.sgunit.errors import UnitError
from bench.sgunit.messages import Attitude, NmeaSentence, RawData, Stage

if TYPE_CHECKING:
    from bench.sim.station import SimulatedStation
    from bench.station import Station

CSV_COLUMNS = ("kind", "time_s", "heading_deg", "pitch_deg", "roll_deg", "q0", "q1", "q2", "q3", "stage", "flags",
               "latitude_deg", "period_us", "dtheta_x_rad", "dtheta_y_rad", "dtheta_z_rad", "dv_x_mps", "dv_y_mps",
               "dv_z_mps", "temperature_c", "text")


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("unit", help="identity, data stream and calibration of the SG unit")
    actions = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--station", type=Path, help="station file: the unit's port and baud rate ([unit])")
    common.add_argument("--port", help="pyserial URL or device path (overrides the station's)")
    common.add_argument("--baudrate", type=int, help="baud rate (overrides the station's; default 921600)")
    common.add_argument("--record", type=Path, help="record every byte received to this file (.sgraw)")
    common.add_argument("--sim-unit", type=Path, help="simulated unit definition (overrides a simulated station's)")
    common.add_argument("--json", action="store_true", help="machine-readable output")
    actions.add_parser("info", parents=[common], help="identity and stored coefficients")
    stream = actions.add_parser("stream", parents=[common], help="stream for --seconds of unit time")
    stream.add_argument("--seconds", type=float, required=True, help="unit seconds to stream")
    stream.add_argument("--csv", type=Path, help="write every message to this CSV file")
    stream.add_argument("--attitude-rate", type=int, help="set the attitude output rate first, Hz")
    stream.add_argument("--raw-rate", type=int, help="set the raw-data output rate first, Hz")
    stream.add_argument("--nmea-rate", type=int, help="set the NMEA output rate first, Hz")
    cal = actions.add_parser("calibration", parents=[common], help="read, write and store coefficients")
    cal.add_argument("--write", type=Path, help="coefficient file (.json or .toml) to write to the unit")
    cal.add_argument("--store", action="store_true", help="store the coefficients in the unit's memory")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    if getattr(args, "seconds", 1.0) <= 0:
        raise ConfigError("command line", "--seconds", "a positive number of unit seconds", args.seconds)
    with ExitStack() as stack:
        port, baudrate = link(args, stack)
        try:
            with UnitDriver(port, baudrate, record_to=args.record) as driver:
                return {"info": _info, "stream": _stream, "calibration": _calibration}[args.action](driver, args)
        except UnitError as exc:
            print(f"bench unit: error: {exc}", file=sys.stderr)
            return 1


def link(args: argparse.Namespace, stack: ExitStack) -> tuple[str, int]:
    """Port and baud rate from the options, else from the station file; a simulated station with no
    port is started here, its unit remembering its coefficients in reports/sim-nvm/."""
    port, baudrate = args.port, args.baudrate
    if args.station is not None:
        from bench.station.loader import load_station

        station = load_station(args.station)
        if getattr(station.unit, "protocol", "sg-binary") != "sg-binary":  # docs/units.md
            raise ConfigError(args.station, "unit.protocol", "'sg-binary': bench unit speaks the binary protocol "
                              "(an NMEA unit is read by bench run through its own driver)", station.unit.protocol)
        baudrate = baudrate or station.unit.baudrate
        port = port or station.unit.port
        if port is None and station.simulation is not None:
            port = stack.enter_context(_simulated(station, args.sim_unit)).unit_url
        if port is None:
            raise ConfigError(args.station, "unit.port", "the unit's port (pyserial URL or device path)")
    if port is None:
        raise ConfigError("command line", "--port", "a unit port (--port URL or --station FILE)")
    return port, baudrate or 921_600


def _simulated(station: Station, sim_unit: Path | None) -> SimulatedStation:
    """The station's simulated table and unit, in this process (simulation code only when asked for)."""
    from bench.sim.station import SimulatedStation, default_memory
    from bench.sim.unit.definition import load_unit

    definition = load_unit(sim_unit or station.simulation.unit)
    return SimulatedStation(station, definition, memory=default_memory(definition))


def _info(driver: UnitDriver, args: argparse.Namespace) -> int:
    identity = driver.identity()
    calibration = driver.read_calibration()
    if args.json:
        print(json.dumps({"port": driver.url, "identity": asdict(identity),
                          "calibration": calfile.to_dict(calibration)}, indent=2))
    else:
        print(f"unit       {identity.model}  serial {identity.serial_number}  firmware {identity.firmware}")
        print(f"port       {driver.url} at {driver.baudrate} Bd, protocol {identity.protocol_version}, "
              f"sample rate {identity.sample_rate_hz:g} Hz")
        _print_calibration(calfile.to_dict(calibration))
    return 0


def _print_calibration(cal: dict[str, Any]) -> None:
    print(f"calibration version {cal['version']}")
    for name, bias_key in (("gyro", "bias_deg_h"), ("accel", "bias_ug")):
        t = cal[name]
        print(f"  {name:5s} {bias_key:18s} " + " ".join(f"{v:12.6g}" for v in t[bias_key]))
        print(f"  {name:5s} {'scale_ppm':18s} " + " ".join(f"{v:12.6g}" for v in t["scale_ppm"]))
        for i, row in enumerate(t["misalignment_mrad"]):
            label = "misalignment_mrad" if i == 0 else ""
            print(f"  {name:5s} {label:18s} " + " ".join(f"{v:12.6g}" for v in row))


def _calibration(driver: UnitDriver, args: argparse.Namespace) -> int:
    if args.write is not None:
        driver.write_calibration(calfile.load(args.write))
    if args.store:
        driver.store_calibration()
    cal = calfile.to_dict(driver.read_calibration())
    if args.json:
        print(json.dumps(cal, indent=2))
    else:
        _print_calibration(cal)
    return 0


def _stream(driver: UnitDriver, args: argparse.Namespace) -> int:
    rates = (args.attitude_rate, args.raw_rate, args.nmea_rate)
    with ExitStack() as stack:
        sub = stack.enter_context(driver.subscribe([Attitude, RawData, NmeaSentence]))
        if any(r is not None for r in rates):
            driver.set_output(*(r or 0 for r in rates))
        else:
            driver.ensure_streaming()  # a unit silent by default is asked for its default output
        writer = None
        if args.csv is not None:
            handle: TextIO = stack.enter_context(args.csv.open("w", newline=""))
            writer = csv.DictWriter(handle, CSV_COLUMNS, extrasaction="raise")
            writer.writeheader()
        start = driver.clock.sleep(0.0)
        end, next_print, counts = start + args.seconds, start, {"attitude": 0, "raw": 0, "nmea": 0}
        last_t = -1.0  # a sentence has the unit time of the frame before it (sent for the same sample)
        while True:
            message = sub.get(timeout=driver.clock.watchdog_s)
            if isinstance(message, NmeaSentence):
                if last_t < start:
                    continue  # sent before the stream's window
                counts["nmea"] += 1
                if writer:
                    writer.writerow({"kind": "nmea", "text": message.text})
                continue
            t = last_t = message.time_s
            if t < start:
                continue  # sent before the stream began
            if t > end:
                break
            if isinstance(message, Attitude):
                counts["attitude"] += 1
                if writer:
                    writer.writerow(_attitude_row(message))
                elif not args.json and t >= next_print:
                    print(f"{t:12.3f} s  heading {message.heading_deg:11.6f}  pitch {message.pitch_deg:10.6f}  "
                          f"roll {message.roll_deg:11.6f}  {_stage(message.stage)}")
                    next_print = t + 1.0
            else:
                counts["raw"] += 1
                if writer:
                    writer.writerow(_raw_row(message))
    summary = {"unit_seconds": args.seconds, "messages": counts, "link": asdict(driver.stats),
               "dropped_by_subscriber": sub.dropped}
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        s = driver.stats
        print(f"{sum(counts.values())} messages ({counts['attitude']} attitude, {counts['raw']} raw, "
              f"{counts['nmea']} NMEA) in {args.seconds:g} unit s; frames {s.frames}, CRC errors {s.crc_errors}, "
              f"resyncs {s.resyncs}, sequence gaps {s.sequence_gaps} ({s.frames_lost} frames lost)")
    return 0


def _stage(stage: int) -> str:
    return Stage(stage).name if stage in Stage._value2member_map_ else f"stage {stage}"


def _attitude_row(m: Attitude) -> dict[str, Any]:
    q0, q1, q2, q3 = m.quaternion
    return {"kind": "attitude", "time_s": f"{m.time_s:.6f}", "heading_deg": f"{m.heading_deg:.7f}",
            "pitch_deg": f"{m.pitch_deg:.7f}", "roll_deg": f"{m.roll_deg:.7f}", "q0": q0, "q1": q1, "q2": q2,
            "q3": q3, "stage": m.stage, "flags": int(m.flags), "latitude_deg": f"{m.latitude_deg:.7f}"}


def _raw_row(m: RawData) -> dict[str, Any]:
    (ax, ay, az), (vx, vy, vz) = m.delta_angle_rad, m.delta_velocity_mps
    return {"kind": "raw", "time_s": f"{m.time_s:.6f}", "period_us": m.period_us, "dtheta_x_rad": repr(ax),
            "dtheta_y_rad": repr(ay), "dtheta_z_rad": repr(az), "dv_x_mps": repr(vx), "dv_y_mps": repr(vy),
            "dv_z_mps": repr(vz), "temperature_c": m.temperature_c}
