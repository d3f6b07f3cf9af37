"""The drive's units (CiA 402 SI unit objects 0x60A8, 0x60A9): read at connect, honoured or refused.

The master works in encoder counts (counts/s, counts/s^2). A drive states its position and velocity
units as an UNSIGNED32: bits 24-31 a power-of-ten prefix (INTEGER8), bits 16-23 the unit (0xB5
increments, 0xB4 revolutions), bits 8-15 the time base (0x03 second, 0x47 minute). Position must be
in increments (the station's ``counts_per_rev`` counts them); velocity may be increments per second
or revolutions per minute, with any prefix; acceleration is taken as velocity unit per second.
Anything else is refused, naming the drive's value.
"""

from __future__ import annotations

from dataclasses import dataclass

INCREMENTS, REVOLUTIONS = 0xB5, 0xB4
SECOND, MINUTE = 0x03, 0x47
POSITION_INCREMENTS = INCREMENTS << 16
VELOCITY_INCREMENTS_PER_S = INCREMENTS << 16 | SECOND << 8


def _prefix(value: int) -> int:
    byte = (value >> 24) & 0xFF
    return byte - 256 if byte >= 128 else byte


@dataclass(frozen=True)
class DriveUnits:
    """Drive velocity value = counts/s x ``per_count_s`` (accelerations likewise, per second)."""

    per_count_s: float = 1.0
    description: str = "increments, increments/s"

    def velocity_value(self, counts_per_s: float) -> int:
        return round(counts_per_s * self.per_count_s)

    def acceleration_value(self, counts_per_s2: float) -> int:
        return max(1, round(counts_per_s2 * self.per_count_s))

    def velocity_counts(self, value: int) -> float:
        return value / self.per_count_s


def drive_units(position_unit: int | None, velocity_unit: int | None, counts_per_rev: int) -> DriveUnits:
    """The units a drive states (None: it has no such object, so it works in increments); ValueError
    with the reason for units the master cannot honour."""
    if position_unit is not None and position_unit & 0xFFFFFF00 != POSITION_INCREMENTS:
        raise ValueError(f"position unit 0x60A8 = 0x{position_unit:08X}: the bench needs increments "
                         f"(0x{POSITION_INCREMENTS:08X}) counted by counts_per_rev")
    if velocity_unit is None:
        return DriveUnits()
    unit, base, scale = (velocity_unit >> 16) & 0xFF, (velocity_unit >> 8) & 0xFF, 10.0 ** _prefix(velocity_unit)
    if unit == INCREMENTS and base == SECOND:
        return DriveUnits(1.0 / scale, f"increments, 1e{_prefix(velocity_unit)} increments/s")
    if unit == REVOLUTIONS and base == MINUTE:
        return DriveUnits(60.0 / counts_per_rev / scale, f"increments, 1e{_prefix(velocity_unit)} rev/min")
    raise ValueError(f"velocity unit 0x60A9 = 0x{velocity_unit:08X}: the bench honours increments/s "
                     f"(0x{VELOCITY_INCREMENTS_PER_S:08X}) or rev/min (0x00B44700), with any prefix")
