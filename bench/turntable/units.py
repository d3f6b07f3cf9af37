"""The drive's units, read at connect and honoured, or refused naming the object and its value.

The master works in encoder counts (``counts_per_rev`` of the station); a CiA 402 drive takes and
reports positions, velocities and accelerations in its own user units:

- the SI unit objects 0x60A8 (position), 0x60A9 (velocity), 0x60AA (acceleration), UNSIGNED32: bits
  24-31 a power-of-ten prefix (INTEGER8), bits 16-23 the unit (0xB5 increments, 0xB4 revolutions,
  0x41 degrees, 0x10 radians), bits 8-15 the time base (0x03 second, 0x47 minute). Acceleration is
  read as its velocity unit per second (0x60AA's unit and time base, as drives document it);
- the factor group: 0x608F position encoder resolution (increments : motor revolutions), 0x6091 gear
  ratio (motor : shaft revolutions), 0x6092 feed constant (feed : shaft revolutions). Encoder
  resolution x gear ratio must give the station's counts per revolution (else the station or the
  drive is wrong, and the master says which values disagree); the feed is the position unit per
  revolution. A sub-index holding 0 is a factor the drive leaves unset and is ignored.

A unit the master cannot relate to counts is refused, naming the object and its value. Without a
velocity (acceleration) unit object the velocity is the position unit per second (the velocity unit
per second), as CiA 402 defines it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from bench.turntable import cia402 as c

INCREMENTS, REVOLUTIONS, DEGREES, RADIANS = 0xB5, 0xB4, 0x41, 0x10
SECOND, MINUTE = 0x03, 0x47
TIME_BASES = {SECOND: 1.0, MINUTE: 60.0}
FACTOR_GROUP = (c.ENCODER_RESOLUTION, c.GEAR_RATIO, c.FEED_CONSTANT)

Probe = Callable[[int, "int | None"], "int | None"]
"""An optional object's value over SDO, None when the drive lacks it (``Axis.probe``)."""


def _prefix(value: int) -> int:
    byte = (value >> 24) & 0xFF
    return byte - 256 if byte >= 128 else byte


@dataclass(frozen=True)
class DriveUnits:
    """Drive value = counts x ``position`` (counts/s x ``velocity``, counts/s^2 x ``acceleration``)."""

    position: float = 1.0
    velocity: float = 1.0
    acceleration: float = 1.0
    description: str = "increments, increments/s, increments/s^2"

    @property
    def identity(self) -> bool:
        return self.position == 1.0

    def position_value(self, counts: float) -> int:
        return round(counts * self.position)

    def position_counts(self, value: int) -> int:
        return value if self.identity else round(value / self.position)

    def velocity_value(self, counts_per_s: float) -> int:
        return round(counts_per_s * self.velocity)

    def acceleration_value(self, counts_per_s2: float) -> int:
        return max(1, round(counts_per_s2 * self.acceleration))

    def velocity_counts(self, value: int) -> float:
        return value / self.velocity


def _per_count(value: int, counts_per_rev: int, index: int, per_second: bool) -> tuple[float, str]:
    """Drive units per count (per count/s with a time base) of an SI unit object, and its name."""
    unit, base, scale = (value >> 16) & 0xFF, (value >> 8) & 0xFF, 10.0 ** _prefix(value)
    per_rev = {INCREMENTS: counts_per_rev, REVOLUTIONS: 1.0, DEGREES: 360.0, RADIANS: 2.0 * math.pi}
    names = {INCREMENTS: "increments", REVOLUTIONS: "rev", DEGREES: "deg", RADIANS: "rad"}
    seconds = TIME_BASES.get(base) if per_second else 1.0
    if unit not in per_rev or seconds is None or (not per_second and base != 0):
        wanted = ("increments, revolutions, degrees or radians" + (" per second or per minute" if per_second else "")
                  + ", with any prefix")
        raise ValueError(f"{_name(index)} 0x{index:04X} = 0x{value:08X}: the bench honours {wanted}")
    name = f"1e{_prefix(value)} {names[unit]}" + ({SECOND: "/s", MINUTE: "/min"}[base] if per_second else "")
    return per_rev[unit] / counts_per_rev / scale * seconds, name


def _name(index: int) -> str:
    return {c.SI_UNIT_POSITION: "position unit", c.SI_UNIT_VELOCITY: "velocity unit",
            c.SI_UNIT_ACCELERATION: "acceleration unit"}.get(index, "unit")


def _ratio(probe: Probe, index: int) -> tuple[int, int] | None:
    """A factor-group object (numerator, denominator), None when absent or left unset (a 0)."""
    numerator = probe(index, 1)
    denominator = probe(index, 2) if numerator is not None else None
    if not numerator or not denominator:
        return None
    return numerator, denominator


def drive_units(probe: Probe, counts_per_rev: int) -> DriveUnits:
    """The units a drive states, as factors from counts; ValueError naming the object and value the
    master cannot honour."""
    resolution, gear, feed = (_ratio(probe, index) for index in FACTOR_GROUP)
    if resolution is not None:
        motor, shaft = gear or (1, 1)
        if resolution[0] * motor != counts_per_rev * resolution[1] * shaft:
            raise ValueError(
                f"encoder resolution 0x608F = {resolution[0]}:{resolution[1]} x gear ratio 0x6091 = "
                f"{motor}:{shaft} gives {resolution[0] * motor / (resolution[1] * shaft):g} increments per "
                f"revolution; the station's counts_per_rev is {counts_per_rev}")
    position_unit = probe(c.SI_UNIT_POSITION, None)
    if position_unit is not None:
        position, name = _per_count(position_unit, counts_per_rev, c.SI_UNIT_POSITION, False)
        if feed is not None and not math.isclose(feed[0] / feed[1], position * counts_per_rev, rel_tol=1e-9):
            raise ValueError(f"feed constant 0x6092 = {feed[0]}:{feed[1]} per revolution disagrees with the "
                             f"position unit 0x60A8 = 0x{position_unit:08X} ({name}: "
                             f"{position * counts_per_rev:g} per revolution)")
    elif feed is not None:
        position, name = feed[0] / feed[1] / counts_per_rev, f"1/{feed[0] / feed[1]:g} rev (feed constant)"
    else:
        position, name = 1.0, "increments"
    velocity_unit = probe(c.SI_UNIT_VELOCITY, None)
    velocity, vname = ((position, f"{name}/s") if velocity_unit is None else
                       _per_count(velocity_unit, counts_per_rev, c.SI_UNIT_VELOCITY, True))
    acceleration_unit = probe(c.SI_UNIT_ACCELERATION, None)
    acceleration, aname = ((velocity, f"{vname}/s") if acceleration_unit is None else
                           _per_count(acceleration_unit, counts_per_rev, c.SI_UNIT_ACCELERATION, True))
    if acceleration_unit is not None:
        aname += "/s"
    return DriveUnits(position, velocity, acceleration, f"{name}, {vname}, {aname}")
