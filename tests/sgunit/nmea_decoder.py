"""An independent reading of the simulated unit's NMEA output, through pynmea2 (a parser that is not the bench's:
the bench reads NMEA with bench.unit_interface.nmea_sentences), for the tests of what the unit sends."""

from __future__ import annotations

import datetime
from dataclasses import dataclass

import pynmea2


@dataclass(slots=True)
class NmeaFix:
    """What one NMEA sentence says about the unit's attitude; absent fields are None."""

    heading_deg: float
    pitch_deg: float | None = None
    roll_deg: float | None = None
    time_of_day_s: float | None = None
    stage: int | None = None


def _seconds(t: datetime.time) -> float:
    return t.hour * 3600.0 + t.minute * 60.0 + t.second + t.microsecond * 1e-6


def parse(text: str) -> NmeaFix | None:
    """A heading fix from an HDT or PASHR sentence; None for any other or malformed sentence.

    The checksum is required: a sentence without one is refused, not trusted. pynmea2
    hands back the raw text of a field it cannot convert, so every value is converted here.
    """
    try:
        msg = pynmea2.parse(text, check=True)
        if isinstance(msg, pynmea2.types.talker.HDT):
            return NmeaFix(float(msg.heading)) if msg.heading is not None else None
        if isinstance(msg, pynmea2.types.proprietary.ash.ASHRATT):
            if msg.true_heading is None:
                return None
            pitch = float(msg.pitch) if msg.pitch is not None else None
            roll = float(msg.roll) if msg.roll is not None else None
            stage = int(msg.imu_status) if msg.imu_status is not None else None
            when = _seconds(msg.timestamp) if msg.timestamp is not None else None
            return NmeaFix(float(msg.true_heading), pitch, roll, when, stage)
    except (pynmea2.ParseError, ValueError, TypeError, AttributeError):
        return None
    return None
