"""The drive's units, read at connect and honoured, or refused naming the object and its value.

The master works in encoder counts (``counts_per_rev`` of the station); a CiA 402 drive takes and
reports positions, velocities and accelerations in its own user units, stated (by drives of different
ages) in one of several places, read in this order for each quantity:

1. the SI unit objects 0x60A8 (position), 0x60A9 (velocity), 0x60AA (acceleration), UNSIGNED32: bits
   24-31 a power-of-ten prefix (INTEGER8), bits 16-23 the unit (0xB5 increments, 0xB4 revolutions,
   0x41 degrees, 0x10 radians), bits 8-15 the time base (0x03 second, 0x47 minute). Acceleration is
   read as its velocity unit per second (0x60AA's unit and time base, as drives document it);
2. the older notation and dimension indices 0x6089/0x608A (position), 0x608B/0x608C (velocity),
   0x608D/0x608E (acceleration): a power of ten (INTEGER8) and a unit code, read with the unit codes of
   0x60A8 (a velocity per second, an acceleration per second squared);
3. the older factor objects 0x6093 position factor, 0x6094 velocity encoder factor, 0x6097 acceleration
   factor (numerator : divisor; internal increments = user value x numerator / divisor);
4. the factor group 0x608F position encoder resolution x 0x6091 gear ratio (must give the station's counts
   per revolution) and 0x6092 feed constant (the position unit per revolution);
5. the station file's ``position_unit``, ``velocity_unit``, ``acceleration_unit`` (text such as "rpm",
   "0.1 rpm", "increments/s", "1e-3 deg/s", "rpm/s"), for a drive that states a unit nowhere: a stated unit
   the drive contradicts is refused, naming both.

A position nobody states is in increments (CiA 402's unscaled drive, checked against 0x608F where the drive
has it). A velocity nobody states is refused, naming the key that would state it: the bench never guesses it
(an rpm drive sent counts/s turns hundreds of times too fast). An acceleration nobody states is the velocity
unit per second, as CiA 402 defines it. A sub-index holding 0 is a factor the drive leaves unset.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from bench.station.unit_text import DEGREES, INCREMENTS, RADIANS, REVOLUTIONS, per_rev, unit_text
from bench.turntable import cia402 as c

SECOND, MINUTE = 0x03, 0x47
TIME_BASES = {SECOND: 1.0, MINUTE: 60.0}
FACTOR_GROUP = (c.ENCODER_RESOLUTION, c.GEAR_RATIO, c.FEED_CONSTANT)
NAMES = {INCREMENTS: "increments", REVOLUTIONS: "rev", DEGREES: "deg", RADIANS: "rad"}
NOTATION = {"position": (0x6089, 0x608A), "velocity": (0x608B, 0x608C), "acceleration": (0x608D, 0x608E)}
FACTOR = {"position": 0x6093, "velocity": 0x6094, "acceleration": 0x6097}
SI = {"position": c.SI_UNIT_POSITION, "velocity": c.SI_UNIT_VELOCITY, "acceleration": c.SI_UNIT_ACCELERATION}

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
    sources: tuple[str, str, str] = ("default", "default", "default")
    """Where each unit was read: the object(s) or the station key."""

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

    def velocity_error(self, counts_per_s: float) -> float:
        """Relative error of the nearest velocity the drive's unit can command (0 for a zero rate)."""
        if counts_per_s == 0:
            return 0.0
        return abs(self.velocity_value(counts_per_s) / self.velocity - counts_per_s) / abs(counts_per_s)

    def acceleration_error(self, counts_per_s2: float) -> float:
        return abs(self.acceleration_value(counts_per_s2) / self.acceleration - counts_per_s2) / abs(counts_per_s2)


def _per_count(value: int, counts_per_rev: int, index: int, per_second: bool) -> tuple[float, str]:
    """Drive units per count (per count/s with a time base) of an SI unit object, and its name."""
    unit, base, scale = (value >> 16) & 0xFF, (value >> 8) & 0xFF, 10.0 ** _prefix(value)
    seconds = TIME_BASES.get(base) if per_second else 1.0
    if unit not in NAMES or seconds is None or (not per_second and base != 0):
        wanted = ("increments, revolutions, degrees or radians" + (" per second or per minute" if per_second else "")
                  + ", with any prefix")
        raise ValueError(f"{_name(index)} 0x{index:04X} = 0x{value:08X}: the bench honours {wanted}")
    name = f"1e{_prefix(value)} {NAMES[unit]}" + ({SECOND: "/s", MINUTE: "/min"}[base] if per_second else "")
    return per_rev(unit, counts_per_rev) / counts_per_rev / scale * seconds, name


def _name(index: int) -> str:
    return {c.SI_UNIT_POSITION: "position unit", c.SI_UNIT_VELOCITY: "velocity unit",
            c.SI_UNIT_ACCELERATION: "acceleration unit"}.get(index, "unit")


def _ratio(probe: Probe, index: int) -> tuple[int, int] | None:
    """A two-sub-index factor object (numerator, denominator), None when absent or left unset (a 0)."""
    numerator = probe(index, 1)
    denominator = probe(index, 2) if numerator is not None else None
    if not numerator or not denominator:
        return None
    return numerator, denominator


@dataclass(frozen=True)
class StatedUnits:
    """The station file's unit keys of an axis (None: not stated)."""

    position: str | None = None
    velocity: str | None = None
    acceleration: str | None = None


def _from_drive(probe: Probe, counts_per_rev: int, quantity: str) -> tuple[float, str, str] | None:
    """A unit as the drive states it (per count, count/s, count/s^2), its name and the object; None if it
    states it nowhere (the factor group is read apart, for position only)."""
    index = SI[quantity]
    value = probe(index, None)
    if value is not None:
        factor, name = _per_count(value, counts_per_rev, index, quantity != "position")
        return factor, name + ("/s" if quantity == "acceleration" else ""), f"0x{index:04X} = 0x{value:08X}"
    notation_index, dimension_index = NOTATION[quantity]
    dimension = probe(dimension_index, None)
    if dimension is not None:
        notation = probe(notation_index, None) or 0
        notation = notation - 256 if notation >= 128 else notation
        if dimension not in NAMES:
            raise ValueError(f"{quantity} dimension index 0x{dimension_index:04X} = 0x{dimension:02X}: the bench "
                             "honours the unit codes of 0x60A8 (0xB5 increments, 0xB4 rev, 0x41 deg, 0x10 rad); set "
                             f"{quantity}_unit in the station file to state it")
        suffix = {"position": "", "velocity": "/s", "acceleration": "/s^2"}[quantity]
        return (per_rev(dimension, counts_per_rev) / counts_per_rev / 10.0 ** notation,
                f"1e{notation} {NAMES[dimension]}{suffix}", f"0x{notation_index:04X}/0x{dimension_index:04X}")
    factor = _ratio(probe, FACTOR[quantity])
    if factor is not None:
        suffix = {"position": "", "velocity": "/s", "acceleration": "/s^2"}[quantity]
        return (factor[1] / factor[0], f"{factor[1]}/{factor[0]} increments{suffix}",
                f"0x{FACTOR[quantity]:04X} = {factor[0]}:{factor[1]}")
    return None


def _agree(quantity: str, drive: tuple[float, str, str] | None, key: str | None, counts_per_rev: int
           ) -> tuple[float, str, str] | None:
    """The drive's statement, the station key's, or both when they agree; ValueError naming both if not."""
    stated = None if key is None else (*unit_text(key, counts_per_rev, quantity), f"{quantity}_unit")
    if drive is not None and stated is not None and not math.isclose(drive[0], stated[0], rel_tol=1e-9):
        raise ValueError(f"the station's {quantity}_unit = \"{key}\" disagrees with the drive's {drive[2]} "
                         f"({drive[1]})")
    return drive or stated


def drive_units(probe: Probe, counts_per_rev: int, stated: StatedUnits = StatedUnits()) -> DriveUnits:
    """The units a drive states (or the station states for it), as factors from counts; ValueError naming the
    object and value the master cannot honour, or the key that would state a unit the drive does not."""
    resolution, gear, feed = (_ratio(probe, index) for index in FACTOR_GROUP)
    if resolution is not None:
        motor, shaft = gear or (1, 1)
        if resolution[0] * motor != counts_per_rev * resolution[1] * shaft:
            raise ValueError(
                f"encoder resolution 0x608F = {resolution[0]}:{resolution[1]} x gear ratio 0x6091 = "
                f"{motor}:{shaft} gives {resolution[0] * motor / (resolution[1] * shaft):g} increments per "
                f"revolution; the station's counts_per_rev is {counts_per_rev}")
    position = _agree("position", _from_drive(probe, counts_per_rev, "position"), stated.position, counts_per_rev)
    if position is not None and feed is not None and position[2].startswith("0x60A8") \
            and not math.isclose(feed[0] / feed[1], position[0] * counts_per_rev, rel_tol=1e-9):
        raise ValueError(f"feed constant 0x6092 = {feed[0]}:{feed[1]} per revolution disagrees with the "
                         f"position unit {position[2]} ({position[1]}: {position[0] * counts_per_rev:g} per revolution)")
    if position is None:
        position = ((feed[0] / feed[1] / counts_per_rev, f"1/{feed[0] / feed[1]:g} rev", f"0x6092 = {feed[0]}:{feed[1]}")
                    if feed is not None else (1.0, "increments", "default (CiA 402: increments)"))
    velocity = _agree("velocity", _from_drive(probe, counts_per_rev, "velocity"), stated.velocity, counts_per_rev)
    if velocity is None:
        raise ValueError("the drive states its velocity unit nowhere (no 0x60A9, 0x608B/0x608C or 0x6094): set "
                         'velocity_unit in its [turntable.<axis>] table (e.g. "increments/s", "rpm", "0.1 rpm"), '
                         "from its manual or DCF: the bench does not guess it")
    acceleration = _agree("acceleration", _from_drive(probe, counts_per_rev, "acceleration"), stated.acceleration,
                          counts_per_rev)
    if acceleration is None:
        acceleration = (velocity[0], f"{velocity[1]}/s", "velocity unit per second (CiA 402)")
    return DriveUnits(position[0], velocity[0], acceleration[0], f"{position[1]}, {velocity[1]}, {acceleration[1]}",
                      (position[2], velocity[2], acceleration[2]))
