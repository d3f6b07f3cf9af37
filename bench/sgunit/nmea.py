"""NMEA 0183 output of the SG unit ($HEHDT, $PASHR) and reading a unit that talks only NMEA.

Writing is a few lines of formatting; reading goes through pynmea2 so that a third-party
gyrocompass is read by a parser that is not ours.
"""

from __future__ import annotations

import datetime
from dataclasses import dataclass
from functools import reduce
from operator import xor

import pynmea2

from bench.sgunit.messages import Attitude


def sentence(body: str) -> bytes:
    """'$' + body + '*' + checksum + CR LF; the checksum is the XOR of the body's bytes."""
    data = body.encode("ascii")
    return b"$%s*%02X\r\n" % (data, reduce(xor, data, 0))


def _time_of_day(time_us: int) -> str:
    """Unit time (no UTC in a gyrocompass) as hhmmss.sss, wrapping at 24 h."""
    ms = (time_us // 1000) % 86_400_000
    seconds, millis = divmod(ms, 1000)
    hours, rest = divmod(seconds, 3600)
    return f"{hours:02d}{rest // 60:02d}{rest % 60:02d}.{millis:03d}"


def heading_field(heading_deg: float) -> str:
    """Three decimals in [0, 360): 359.9996 must read 0.000, not 360.000."""
    return f"{round(heading_deg % 360.0, 3) % 360.0:.3f}"


def hdt(heading_deg: float) -> bytes:
    return sentence(f"HEHDT,{heading_field(heading_deg)},T")


def pashr(att: Attitude) -> bytes:
    """Attitude sentence: heave 0 (not measured), accuracies empty, no aiding, stage as IMU status."""
    return sentence(f"PASHR,{_time_of_day(att.time_us)},{heading_field(att.heading_deg)},T,"
                    f"{att.roll_deg:.3f},{att.pitch_deg:.3f},0.00,,,,0,{att.stage}")


def encode_attitude(att: Attitude) -> bytes:
    """The pair of sentences the unit sends for one attitude solution."""
    return hdt(att.heading_deg) + pashr(att)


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
