"""``bench unit info|stream|calibration``: talk to the SG unit named by a station file or a port URL.

A station whose ``[unit] protocol`` is ``"nmea"`` is read through its own driver (bench/unit_interface, bench/unit_drivers): ``info``
gives the identity from the station file and what the line carries, ``stream`` its heading, attitude and
rate-of-turn rows; ``calibration`` and output rates are refused naming the capability the unit lacks."""

from __future__ import annotations

import argparse
import csv
import json
import dataclasses
import math
from contextlib import ExitStack
from dataclasses import asdict
from typing import Any, TextIO

from bench.cli.arguments import input_file, integer, nonblank, number, output_file
from bench.checked_toml import ConfigError
from bench.sgunit import calfile
from bench.sgunit.driver import UnitDriver
from bench.sgunit.errors import UnitRefused
from bench.sgunit.messages import Attitude, NmeaSentence, RawData, Stage
from bench.backends import unit_port
from bench.unit_interface.config import PowerConfig
from bench.unit_drivers.nmea_driver import NmeaUnitDriver, RateOfTurnMessage
from bench.unit_drivers.registry import capabilities, open_unit

MAX_STREAM_S = 7 * 86400.0
"""The longest stream asked for, unit seconds: a week of 100 Hz rows is 60 million; beyond, a typo."""
RATE = integer(0, 65535)
"""An output rate, Hz: what SET_OUTPUT's u16 fields carry (docs/sg-protocol.md); the unit refuses more."""

CSV_COLUMNS = ("kind", "time_s", "heading_deg", "pitch_deg", "roll_deg", "q0", "q1", "q2", "q3", "stage", "flags",
               "latitude_deg", "period_us", "dtheta_x_rad", "dtheta_y_rad", "dtheta_z_rad", "dv_x_mps", "dv_y_mps",
               "dv_z_mps", "temperature_c", "text", "rate_of_turn_deg_min")


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("unit", help="identity, data stream and calibration of the SG unit")
    actions = parser.add_subparsers(dest="action", required=True, metavar="ACTION")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--station", type=input_file("a station file (TOML)"),
                        help="station file: the unit's port and baud rate ([unit])")
    common.add_argument("--port", type=nonblank("a pyserial URL or device path"),
                        help="pyserial URL or device path (overrides the station's)")
    common.add_argument("--baudrate", type=integer(50, 12_000_000),
                        help="baud rate (overrides the station's; default 921600)")
    common.add_argument("--record", type=output_file("a raw-byte record file"),
                        help="record every byte received to this file (.sgraw)")
    common.add_argument("--sim-unit", type=input_file("a simulated unit definition (TOML)"),
                        help="simulated unit definition (overrides a simulated station's)")
    common.add_argument("--json", action="store_true", help="machine-readable output")
    actions.add_parser("info", parents=[common], help="identity and stored coefficients")
    stream = actions.add_parser("stream", parents=[common], help="stream for --seconds of unit time")
    stream.add_argument("--seconds", type=number(above=0.0, maximum=MAX_STREAM_S, unit="s"), required=True,
                        help="unit seconds to stream")
    stream.add_argument("--csv", type=output_file("a CSV file"),
                        help="write every message to this CSV file (NMEA rows carry the unit "
                                                 "time of the last binary frame before them)")
    stream.add_argument("--print-every", type=number(minimum=0.0, maximum=MAX_STREAM_S, unit="s"), default=1.0,
                        metavar="S",
                        help="text mode: print the latest attitude and raw rates every S unit seconds (0: every "
                             "message)")
    stream.add_argument("--attitude-rate", type=RATE, help="set the attitude output rate first, Hz "
                        "(outputs not named keep the rate the unit sends them at now)")
    stream.add_argument("--raw-rate", type=RATE, help="set the raw-data output rate first, Hz")
    stream.add_argument("--nmea-rate", type=RATE, help="set the NMEA output rate first, Hz")
    cal = actions.add_parser("calibration", parents=[common], help="read, write and store coefficients")
    cal.add_argument("--write", type=input_file("a coefficient file (.json or .toml)"),
                     help="coefficient file (.json or .toml) to write to the unit")
    cal.add_argument("--store", action="store_true", help="store the coefficients in the unit's memory")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """A port that cannot be opened or a unit that fails is a UnitError: ``bench: error:``, exit 2 (main)."""
    with ExitStack() as stack:
        port, baudrate, station = link(args, stack)
        if station is not None and station.unit.protocol == "nmea":
            return _nmea(args, station, port, baudrate)
        with UnitDriver(port, baudrate, record_to=args.record) as driver:
            return {"info": _info, "stream": _stream, "calibration": _calibration}[args.action](driver, args)


def _nmea(args: argparse.Namespace, station: Any, port: str, baudrate: int) -> int:
    """A talk-only unit: its driver opened without its power source (nothing here switches power)."""
    if args.action == "calibration":
        from bench.unit_interface.capabilities import Capability, require

        require(capabilities(station.unit), {Capability.CALIBRATION}, "bench unit calibration", "nmea")
    config = dataclasses.replace(station.unit, baudrate=baudrate, power=PowerConfig())
    driver = open_unit(config, url=port, record_to=args.record, source=args.station)
    try:
        return {"info": _nmea_info, "stream": _stream}[args.action](driver, args)
    finally:
        driver.shutdown()


def link(args: argparse.Namespace, stack: ExitStack) -> tuple[str, int, Any]:
    """Port and baud rate from the options, else from the station file (and the station, if one is named);
    a simulated station with no port is started here, its unit remembering its coefficients in
    reports/sim-nvm/."""
    port, baudrate, station = args.port, args.baudrate, None
    if args.station is not None:
        from bench.station.loader import load_station

        station = load_station(args.station)
        baudrate = baudrate or station.unit.baudrate
        port = port or station.unit.port
        port = port or unit_port(station, stack, sim_unit=args.sim_unit)
    if port is None:
        raise ConfigError("command line", "--port", "a unit port (--port URL or --station FILE)")
    return port, baudrate or 921_600, station


LISTEN_S = 1.0
"""Unit seconds ``bench unit info`` listens to an NMEA unit to say what its line carries."""


def _nmea_info(driver: NmeaUnitDriver, args: argparse.Namespace) -> int:
    identity, c = driver.identity(), driver.config
    driver.clock.sleep(LISTEN_S)
    line = asdict(driver.stats)
    if args.json:
        print(json.dumps({"port": driver.url, "protocol": driver.protocol, "identity": asdict(identity),
                          "identity_from": "station file", "capabilities": sorted(driver.capabilities),
                          "nmea": asdict(c), "line": line, "calibration": None}, indent=2))
    else:
        print(f"unit       {identity.model}  serial {identity.serial_number}  firmware {identity.firmware or '-'}"
              f"  (from the station file: an NMEA unit cannot say)")
        print(f"port       {driver.url} at {driver.baudrate} Bd, protocol nmea (IEC 61162-1), {c.rate_hz:g} Hz: "
              f"{c.heading_sentence}{'' if c.attitude_sentence == 'none' else ' + ' + c.attitude_sentence}"
              f"{' + ROT' if c.rate_of_turn else ''}")
        print(f"line       {line['sentences']} sentences in {LISTEN_S:g} s ({line['cycles']} cycles), "
              f"{line['checksum_errors']} checksum errors, {line['overlong']} overlong (not used), "
              f"{line['undecodable']} undecodable, {line['not_valid']} not valid")
        print(f"sends      {', '.join(f'{name} x{n}' for name, n in sorted(line['seen'].items())) or 'nothing'}")
        print(f"can        {', '.join(sorted(driver.capabilities)) or 'heading only'}; no calibration (no raw data)")
    return 0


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
    with ExitStack() as stack:
        sub = stack.enter_context(driver.subscribe([Attitude, RawData, NmeaSentence, RateOfTurnMessage]))
        if isinstance(driver, NmeaUnitDriver):
            _check_nmea_rates(driver, args)
        elif not _set_rates(driver, sub, args):
            driver.ensure_streaming()  # a unit silent by default is asked for its default output
        writer = None
        if args.csv is not None:
            handle: TextIO = stack.enter_context(args.csv.open("w", newline=""))
            writer = csv.DictWriter(handle, CSV_COLUMNS, extrasaction="raise")
            writer.writeheader()
        start = driver.clock.sleep(0.0)
        output = _StreamOutput(writer, args, start)
        end, last_time, in_window = start + args.seconds, start, False  # a sentence: the time of the frame before
        while True:
            message = sub.get(timeout=driver.clock.watchdog_s)
            if isinstance(message, NmeaSentence):
                if in_window:  # else sent before the stream's window
                    output.sentence(message, last_time)
                continue
            if message.time_s < start:
                continue  # sent before the stream began
            in_window = True
            if message.time_s > end:
                break
            last_time = message.time_s
            output.timed(message)
    _print_summary(driver, args, output.counts, sub.dropped)
    return 0


class _StreamOutput:
    """Each message of ``bench unit stream`` counted, and written to the CSV file or printed (every
    ``--print-every`` unit seconds, or all of them for 0)."""

    def __init__(self, writer: csv.DictWriter | None, args: argparse.Namespace, start: float) -> None:
        self.writer, self.args, self.next_print = writer, args, start
        self.counts = {"attitude": 0, "raw": 0, "nmea": 0}
        self.quiet = args.json

    def sentence(self, message: NmeaSentence, time_s: float) -> None:
        self.counts["nmea"] += 1
        if self.writer:
            self.writer.writerow({"kind": "nmea", "time_s": f"{time_s:.6f}", "text": message.text})
        elif not self.quiet and self.args.print_every == 0:
            print(f"{time_s:12.3f} s  {message.text}")

    def timed(self, message: Attitude | RawData | RateOfTurnMessage) -> None:
        t, every = message.time_s, self.args.print_every
        if isinstance(message, RateOfTurnMessage):
            self.counts["rot"] = self.counts.get("rot", 0) + 1
            if self.writer:
                self.writer.writerow({"kind": "rot", "time_s": f"{t:.6f}",
                                      "rate_of_turn_deg_min": f"{message.rate_deg_min:.3f}"})
        elif isinstance(message, Attitude):
            self.counts["attitude"] += 1
            if self.writer:
                self.writer.writerow(_attitude_row(message))
            elif not self.quiet and t >= self.next_print:
                print(f"{t:12.3f} s  heading {message.heading_deg:11.6f}  pitch {message.pitch_deg:10.6f}  "
                      f"roll {message.roll_deg:11.6f}  {_stage(message.stage)}")
                self.next_print = t + every
        else:
            self.counts["raw"] += 1
            if self.writer:
                self.writer.writerow(_raw_row(message))
            elif not self.quiet and (t >= self.next_print or every == 0):
                print(_raw_line(message))
                if self.counts["attitude"] == 0 or every == 0:
                    self.next_print = t + every  # raw data alone paces the text


def _print_summary(driver: UnitDriver, args: argparse.Namespace, counts: dict[str, int], dropped: int) -> None:
    summary = {"unit_seconds": args.seconds, "messages": counts, "link": asdict(driver.stats),
               "dropped_by_subscriber": dropped}
    if args.json:
        print(json.dumps(summary, indent=2))
    elif isinstance(driver, NmeaUnitDriver):
        s = driver.stats
        print(f"{sum(counts.values())} messages ({counts['attitude']} attitude, {counts.get('rot', 0)} rate of turn, "
              f"{counts['nmea']} NMEA) in {args.seconds:g} unit s; sentences {s.sentences}, checksum errors "
              f"{s.checksum_errors}, overlong {s.overlong}, undecodable {s.undecodable}, not valid {s.not_valid}")
    else:
        s = driver.stats
        print(f"{sum(counts.values())} messages ({counts['attitude']} attitude, {counts['raw']} raw, "
              f"{counts['nmea']} NMEA) in {args.seconds:g} unit s; frames {s.frames}, CRC errors {s.crc_errors}, "
              f"resyncs {s.resyncs}, sequence gaps {s.sequence_gaps} ({s.frames_lost} frames lost)")


def _check_nmea_rates(driver: NmeaUnitDriver, args: argparse.Namespace) -> None:
    """A talk-only unit's output is set in the unit itself: a rate option is refused unless it is the rate
    the station says the unit sends."""
    rate = driver.config.rate_hz
    accepted = {"--raw-rate": 0, "--nmea-rate": rate, "--attitude-rate": rate}
    for option, value in (("--raw-rate", args.raw_rate), ("--nmea-rate", args.nmea_rate),
                          ("--attitude-rate", args.attitude_rate)):
        if value is not None and value != accepted[option]:
            raise ConfigError("command line", option, f"{accepted[option]:g} or none: an NMEA unit takes no commands "
                              f"(it sends {rate:g} Hz, station key unit.rate_hz, and no raw data)", value)


def _set_rates(driver: UnitDriver, sub: Any, args: argparse.Namespace) -> bool:
    """SET_OUTPUT with the rates given; an output not named keeps the rate it has now (observed from the
    stream, the protocol having no query), and a refused set names what the unit accepts."""
    given = {"attitude": args.attitude_rate, "raw": args.raw_rate, "nmea": args.nmea_rate}
    if all(r is None for r in given.values()):
        return False
    sample_rate = driver.identity().sample_rate_hz
    current = _current_rates(driver, sub, sample_rate) if None in given.values() else {}
    rates = {kind: current.get(kind, 0) if rate is None else rate for kind, rate in given.items()}
    try:
        driver.set_output(rates["attitude"], rates["raw"], rates["nmea"])
    except UnitRefused as exc:
        divisors = [d for d in range(1, int(sample_rate) + 1) if sample_rate % d == 0]
        raise ConfigError("command line", "--attitude-rate/--raw-rate/--nmea-rate",
                          f"rates in Hz the unit accepts ({exc}): 0 (off) or a divisor of its sample rate "
                          f"{sample_rate:g} Hz ({', '.join(map(str, divisors))}); attitude and NMEA at most, and dividing, "
                          f"the unit's attitude solution rate; attitude*54 + raw*74 + nmea*82 B/s within 90 % of "
                          f"{driver.baudrate} Bd / 10",
                          f"attitude {rates['attitude']}, raw {rates['raw']}, nmea {rates['nmea']}") from None
    return True


def _current_rates(driver: UnitDriver, sub: Any, sample_rate: float) -> dict[str, int]:
    """The output rates now, from the time stamps of about one unit second of messages (NMEA: counted)."""
    stamps: dict[type, list[float]] = {Attitude: [], RawData: []}
    nmea = 0
    start = driver.clock.sleep(0.0)
    while (driver.clock.now() or start) <= start + 1.05:
        message = sub.get(timeout=driver.clock.watchdog_s)
        if isinstance(message, NmeaSentence):
            nmea += 1
        elif type(message) in stamps and message.time_s >= start:
            stamps[type(message)].append(message.time_s)
    divisors = [d for d in range(1, int(sample_rate) + 1) if sample_rate % d == 0]

    def nearest(estimate: float) -> int:
        return min(divisors, key=lambda d: abs(d - estimate))

    rates = {name: nearest((len(t) - 1) / (t[-1] - t[0])) if len(t) > 1 and t[-1] > t[0] else len(t)
             for name, t in (("attitude", stamps[Attitude]), ("raw", stamps[RawData]))}
    rates["nmea"] = nearest(nmea / 2 / 1.05) if nmea else 0  # two sentences per NMEA solution
    return rates


def _raw_line(m: RawData) -> str:
    period = m.period_us * 1e-6
    w = [math.degrees(a) / period for a in m.delta_angle_rad]
    f = [v / period for v in m.delta_velocity_mps]
    return (f"{m.time_s:12.3f} s  gyro {w[0]:10.5f} {w[1]:10.5f} {w[2]:10.5f} deg/s  "
            f"accel {f[0]:9.5f} {f[1]:9.5f} {f[2]:9.5f} m/s^2  {m.temperature_c:.1f} C")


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
