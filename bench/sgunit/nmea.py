"""NMEA 0183 output of the SG unit ($HEHDT, $PASHR): a few lines of formatting.

The bench reads a unit that talks only NMEA with :mod:`bench.unit_interface.nmea_sentences`.
"""

from __future__ import annotations

from functools import reduce
from operator import xor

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
