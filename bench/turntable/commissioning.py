"""What a drive has, and what the bench's jobs need of it, known before any write.

An axis's station table may name the drive's EDS or DCF (``eds``; canopen's ``import_od`` reads both): the
description then says which objects the drive has, their access types, PDO mappability and defaults, and the
bench plans from it (no SDO is sent for an object the file lacks; a read-only object is read, never written).
Without a file each object is probed by an SDO upload (an abort: the drive lacks it).

The jobs the bench runs on every axis (moves, rates, homing, the drive's own supervision of the bench) each
need some objects; a drive lacking one is refused before any write, naming the job, the object, and the
station key or drive object that would make it run (:func:`missing`).
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import canopen
from canopen.objectdictionary import ODArray, ODRecord

from bench.station import AxisConfig, TurntableConfig
from bench.turntable import cia402 as c
from bench.turntable.units import StatedUnits, drive_units

Probe = Callable[[int, "int | None"], "int | None"]

SUPPORTED_MODES = 0x6502
"""CiA 402 supported drive modes: bit 0 profile position, bit 2 profile velocity, bit 5 homing, bit 6 ip."""
MAX_PROFILE_VELOCITY = 0x607F
IDENTITY = 0x1018
READABLE = ("ro", "rw", "rwr", "rww", "const")
WRITABLE = ("rw", "wo", "rwr", "rww")


@dataclass
class Description:
    """The drive's objects, from its EDS/DCF (``od``) or probed over SDO (``od`` None)."""

    probe: Probe
    od: canopen.ObjectDictionary | None = None
    source: str = "SDO upload (no EDS/DCF named)"
    digest: str | None = None
    """SHA-256 of the EDS/DCF the description was read from (None: probed)."""
    _values: dict = field(default_factory=dict)

    @classmethod
    def of(cls, cfg: AxisConfig, probe: Probe) -> "Description":
        if cfg.eds is None:
            return cls(probe)
        path = Path(cfg.eds)
        return cls(probe, canopen.import_od(str(path), cfg.node_id), f"EDS/DCF {path.name}",
                   hashlib.sha256(path.read_bytes()).hexdigest())

    def entry(self, index: int, sub: int | None = None):
        """The file's variable for (index, sub), None if the file lacks it (only with a file)."""
        if self.od is None or index not in self.od:
            return None
        obj = self.od[index]
        if isinstance(obj, (ODRecord, ODArray)):
            try:
                return obj[0 if sub is None else sub]
            except KeyError:
                return None
        return obj if sub in (None, 0) else None

    def has(self, index: int, sub: int | None = None) -> bool:
        if self.od is not None:
            return self.entry(index, sub) is not None
        return self.value(index, sub) is not None

    def writable(self, index: int, sub: int | None = None) -> bool:
        entry = self.entry(index, sub)
        return self.od is None or (entry is not None and entry.access_type.lower() in WRITABLE)

    def readable(self, index: int, sub: int | None = None) -> bool:
        entry = self.entry(index, sub)
        return self.od is None or (entry is not None and entry.access_type.lower() in READABLE)

    def mappable(self, index: int, sub: int | None = None) -> bool:
        entry = self.entry(index, sub)
        return self.od is None or (entry is not None and bool(entry.pdo_mappable))

    def value(self, index: int, sub: int | None = None) -> int | None:
        """The drive's value over SDO (cached), None where it lacks the object or cannot be read."""
        key = (index, sub)
        if key not in self._values:
            known = self.od is None or (self.entry(index, sub) is not None and self.readable(index, sub))
            self._values[key] = self.probe(index, sub) if known else None
        return self._values[key]

    def forget(self, index: int, sub: int | None = None) -> None:
        """A value the bench just wrote: read it again next time."""
        self._values.pop((index, sub), None)


@dataclass(frozen=True)
class Need:
    """Objects one job needs: (index, sub, name) each."""

    job: str
    objects: tuple[tuple[int, int | None, str], ...]
    remedy: str = ""
    """What would make the job run on a drive without them (a station key), if anything does."""
    mode_bit: int | None = None
    """The bit of 0x6502 the job's mode of operation needs."""


def needs(cfg: AxisConfig, tt: TurntableConfig) -> list[Need]:
    """What the bench's jobs on this axis need of its drive."""
    method = cfg.homing_method
    homing = [(c.HOMING_METHOD, None, "homing method")]
    if cfg.home_offset is not None:  # else a drive without 0x607C homes to 0 (CiA 402: the home offset's default)
        homing.append((c.HOME_OFFSET, None, "home offset (home_offset_counts)"))
    if method not in (35, 37):  # a search: it moves at the homing speeds and acceleration
        homing += [(c.HOMING_SPEEDS, 1, "homing speed (switch)"), (c.HOMING_SPEEDS, 2, "homing speed (zero)"),
                   (c.HOMING_ACCELERATION, None, "homing acceleration")]
    result = [
        Need("every command (state machine, sampling, heartbeat)",
             ((c.CONTROLWORD, None, "controlword"), (c.STATUSWORD, None, "statusword"),
              (c.MODE, None, "modes of operation"), (c.MODE_DISPLAY, None, "modes of operation display"),
              (c.POSITION_ACTUAL, None, "position actual value"), (c.HEARTBEAT_TIME, None, "producer heartbeat time"))),
        Need("moves (profile position, mode 1)",
             ((c.TARGET_POSITION, None, "target position"), (c.PROFILE_VELOCITY, None, "profile velocity"),
              (c.PROFILE_ACCELERATION, None, "profile acceleration")), mode_bit=0),
        Need("rates (profile velocity, mode 3)",
             ((c.TARGET_VELOCITY, None, "target velocity"), (c.VELOCITY_ACTUAL, None, "velocity actual value")),
             mode_bit=2),
        Need(f"homing method {method} (mode 6)", tuple(homing),
             "" if method in (35, 37) else "homing_method = 35 (current position) needs only 0x6098",
             mode_bit=5),
    ]
    if tt.drive_supervision > 0 and tt.supervision_required:
        result.append(Need("the drive's own supervision of the bench (drive_supervision_mode = \"required\")",
                           ((c.CONSUMER_HEARTBEAT, 1, "consumer heartbeat time"),
                            (c.ABORT_CONNECTION, None, "abort connection option code")),
                           '[turntable] drive_supervision_mode = "if_supported" runs it unsupervised'))
    return result


def missing(description: Description, cfg: AxisConfig, tt: TurntableConfig) -> list[str]:
    """Why this drive cannot run the bench's jobs, one line each (empty: it can), before any write."""
    problems = []
    modes = description.value(SUPPORTED_MODES)
    for need in needs(cfg, tt):
        lacking = [f"{name} 0x{index:04X}" + (f":{sub}" if sub is not None else "")
                   for index, sub, name in need.objects if not description.has(index, sub)]
        if lacking:
            problems.append(f"{need.job} need(s) {', '.join(lacking)}: the drive lacks "
                            f"{'them' if len(lacking) > 1 else 'it'} ({description.source})"
                            + (f"; {need.remedy}" if need.remedy else ""))
        elif need.mode_bit is not None and modes is not None and not modes >> need.mode_bit & 1:
            problems.append(f"{need.job}: supported drive modes 0x6502 = 0x{modes:08X} lacks bit {need.mode_bit}")
    if cfg.pdo_mapping == "write":
        problems += _unmappable(description)
    return problems


WRITTEN_MAPPING = {"TPDO": (c.STATUSWORD, c.POSITION_ACTUAL, c.MODE_DISPLAY, c.VELOCITY_ACTUAL),
                   "RPDO": (c.CONTROLWORD, c.TARGET_POSITION, c.TARGET_VELOCITY)}


def _unmappable(description: Description) -> list[str]:
    """With ``pdo_mapping = "write"``: the objects the bench maps must be mappable, in two PDOs each way."""
    problems = []
    for kind, indices in WRITTEN_MAPPING.items():
        bad = [f"0x{i:04X}" for i in indices if description.has(i) and not description.mappable(i)]
        if bad:
            problems.append(f"the bench maps {', '.join(bad)} into a {kind} but the {description.source} says "
                            f"{'they are' if len(bad) > 1 else 'it is'} not PDO-mappable: set pdo_mapping = "
                            "\"static\" if the drive's own mapping carries what the bench needs")
        base = 0x1800 if kind == "TPDO" else 0x1400
        if description.od is not None and not all(description.has(base + n, 1) for n in (0, 1)):
            problems.append(f"the bench uses two {kind}s; the {description.source} has fewer "
                            f"(0x{base:04X}/0x{base + 1:04X})")
    return problems


def identity(description: Description) -> dict[str, int | None]:
    """0x1018 as the drive reports it (vendor id, product code, revision, serial; None where it lacks one)."""
    return {name: description.value(IDENTITY, sub)
            for sub, name in ((1, "vendor_id"), (2, "product_code"), (3, "revision"), (4, "serial"))}


RATE_TOLERANCE = 1e-3
"""Relative deviation of a rate from its command accepted as reached: also the resolution a velocity unit must
give a commanded rate (a rate the unit cannot command within it is refused before any frame)."""
ACCEL_RESOLUTION = 1e-2
"""Relative error an acceleration may have in the drive's unit (it shapes ramps and their waits, not results)."""


def velocity_problem(units, cfg: AxisConfig, rate: float, what: str, index: int) -> str | None:
    """Why ``rate`` (rad/s) cannot be commanded within :data:`RATE_TOLERANCE` in the drive's velocity unit
    through object ``index``, or None."""
    counts = rate / cfg.rad_per_count
    error = units.velocity_error(counts)
    if error <= RATE_TOLERANCE:
        return None
    value = units.velocity_value(counts)
    back = math.degrees(value / units.velocity * cfg.rad_per_count)
    return (f"{what} {math.degrees(rate):g} deg/s is {value} in the drive's velocity unit "
            f"({units.description.split(', ')[1]}), {back:.6g} deg/s: {error:.2%} off, more than "
            f"{RATE_TOLERANCE:.1%}: 0x{index:04X} = {value} cannot command it (a finer velocity unit on the drive, or "
            "a rate it can command)")


def resolution_problems(units, cfg: AxisConfig) -> list[str]:
    """The station's rates and acceleration the drive's units cannot command closely enough."""
    problems = [velocity_problem(units, cfg, rate, key, index) for key, rate, index in (
        ("max_rate_deg_s", cfg.max_rate, c.PROFILE_VELOCITY),
        ("homing_rate_deg_s", cfg.homing_rate, c.HOMING_SPEEDS))]
    accel = cfg.max_accel / cfg.rad_per_count
    error = units.acceleration_error(accel)
    if error > ACCEL_RESOLUTION:
        value = units.acceleration_value(accel)
        problems.append(f"max_accel_deg_s2 {math.degrees(cfg.max_accel):g} deg/s^2 is {value} in the drive's "
                        f"acceleration unit ({units.description.split(', ')[2]}): {error:.2%} off, more than "
                        f"{ACCEL_RESOLUTION:.0%}: 0x{c.PROFILE_ACCELERATION:04X} = {value} cannot command it")
    return [p for p in problems if p]


def slowest_rate(units, cfg: AxisConfig) -> float:
    """The slowest rate (rad/s) the drive's velocity unit commands within :data:`RATE_TOLERANCE` everywhere
    above it: one unit step / tolerance."""
    return 0.5 / units.velocity / RATE_TOLERANCE * cfg.rad_per_count


OPTIONAL_SETTINGS = (
    (c.QUICK_STOP_OPTION, None, "quick stop option code (2: ramp, then disabled)"),
    (c.FOLLOWING_ERROR_WINDOW, None, "following error window"),
    (c.FOLLOWING_ERROR_TIMEOUT, None, "following error time out (else the master times bit 13)"),
    (c.POSITION_WINDOW, None, "position window"), (c.POSITION_WINDOW_TIME, None, "position window time (0)"),
    (c.PROFILE_DECELERATION, None, "profile deceleration (else the drive decelerates with 0x6083)"),
    (c.QUICK_STOP_DECELERATION, None, "quick stop deceleration"),
    (MAX_PROFILE_VELOCITY, None, "max profile velocity (from max_rate_deg_s: the drive caps any command)"),
    (c.HOMING_SPEEDS, 1, "homing speed (switch)"), (c.HOMING_SPEEDS, 2, "homing speed (zero)"),
    (c.HOMING_ACCELERATION, None, "homing acceleration"), (c.PROFILE_JERK, 1, "profile jerk"),
    (c.POSITION_RANGE_LIMIT, 1, "position range limit (modulo, or 0/0)"),
    (c.POSITIONING_OPTION, None, "positioning option code (rotary bits)"),
    (c.CONSUMER_HEARTBEAT, 1, "consumer heartbeat time (the bench's heartbeat)"),
    (c.ABORT_CONNECTION, None, "abort connection option code"),
    (c.IP_BUFFER, 1, "interpolation buffer size (read)"),
)
REQUIRED_WRITES = (c.HEARTBEAT_TIME, c.PROFILE_VELOCITY, c.PROFILE_ACCELERATION, c.HOMING_METHOD)


def report(description: Description, cfg: AxisConfig, tt: TurntableConfig) -> dict:
    """What ``bench table commission`` shows for one axis: what the drive has, what the bench uses and writes,
    the units and their resolution against what the station asks, what is missing and what would make it run.
    Reads only (SDO uploads, or nothing where the EDS says the drive lacks an object)."""
    optional = {"write": [], "read-only": [], "absent": []}
    for index, sub, name in OPTIONAL_SETTINGS:
        label = f"0x{index:04X}" + (f":{sub}" if sub is not None else "") + f" {name}"
        kind = ("absent" if not description.has(index, sub) else
                "write" if description.writable(index, sub) else "read-only")
        optional[kind].append(label + (f" = {description.value(index, sub)}" if kind == "read-only" else ""))
    result = {"description": description.source, "digest": description.digest, "identity": identity(description),
              "device_type": _hex(description.value(0x1000)), "supported_modes": _hex(description.value(SUPPORTED_MODES)),
              "required_writes": [f"0x{i:04X}" for i in REQUIRED_WRITES], "optional": optional,
              "missing": missing(description, cfg, tt)}
    try:
        units = drive_units(description.value, cfg.counts_per_rev,
                            StatedUnits(cfg.position_unit, cfg.velocity_unit, cfg.acceleration_unit))
    except ValueError as exc:
        result["units"] = None
        result["missing"].append(f"units: {exc}")
        return result
    step = 1.0 / units.position
    result["units"] = {"position": units.description.split(", ")[0], "velocity": units.description.split(", ")[1],
                       "acceleration": units.description.split(", ")[2], "from": list(units.sources)}
    arcsec = math.degrees(cfg.rad_per_count) * 3600.0
    result["resolution"] = {
        "position_step_arcsec": step * arcsec, "position_window_arcsec": math.degrees(cfg.position_window) * 3600.0,
        "velocity_step_deg_s": math.degrees(cfg.rad_per_count / units.velocity),
        "slowest_rate_within_0.1%_deg_s": math.degrees(slowest_rate(units, cfg)),
        "max_rate_deg_s": math.degrees(cfg.max_rate), "max_rate_error": units.velocity_error(cfg.max_rate / cfg.rad_per_count),
        "homing_rate_error": units.velocity_error(cfg.homing_rate / cfg.rad_per_count),
        "max_accel_deg_s2": math.degrees(cfg.max_accel),
        "max_accel_error": units.acceleration_error(cfg.max_accel / cfg.rad_per_count)}
    if step / 2.0 > cfg.position_window / cfg.rad_per_count:
        result["missing"].append(f"the position unit ({result['units']['position']}) is coarser than twice the "
                                 "position window")
    result["missing"] += resolution_problems(units, cfg)
    return result


def _hex(value: int | None) -> str | None:
    return None if value is None else f"0x{value:08X}"
