"""IEC 61162-1 (NMEA 0183) sentences of heading devices, decoded into numbers.

The checksum is required (a sentence without one, or with a wrong one, is refused and counted by
the caller); any talker ID is accepted. HDT and ROT are parsed by pynmea2; THS (which pynmea2 does
not know) and the vendors' heading-roll-pitch sentences by field position, from
:data:`ATTITUDE_SENTENCES` — a new vendor sentence is a table entry, not new code.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import reduce
from operator import xor

import pynmea2

MAX_SENTENCE = 82
"""Characters of one sentence at most, '$' and CR LF included (IEC 61162-1). Receivers' proprietary
sentences are often longer: such a sentence with a good checksum is counted as overlong and not used,
never as a checksum error (which would send a lab looking for a bad cable)."""
MAX_LINE = 1024
"""Bytes of one line kept to check its checksum; a longer line is counted as overlong unchecked."""

_LINE = re.compile(r"[$!](?P<body>(?P<address>[A-Z0-9]{2,10}),?[\x20-\x7e]*?)\*(?P<sum>[0-9A-Fa-f]{2})")


@dataclass(frozen=True)
class AttitudeLayout:
    """Where a vendor's heading-roll-pitch sentence keeps its fields (0 = first field after the address)."""

    heading: int | None
    roll: int
    pitch: int
    worst: str
    """The longest sentence it can be (for the line-capacity check), checksum and CR LF included."""
    roll_sign: float = 1.0
    """+1 when the sentence's roll is right side down positive (FRD), -1 when port down positive."""


ATTITUDE_SENTENCES: dict[str, AttitudeLayout] = {
    # Ashtech/Trimble/NovAtel/SBG: $PASHR,hhmmss.sss,heading,T,roll,pitch,heave,roll acc,pitch acc,heading acc,
    # aiding status,IMU status
    "PASHR": AttitudeLayout(1, 3, 4, "$PASHR,235959.999,359.999,T,-179.999,-89.999,-99.99,9.999,9.999,9.999,2,4*FF\r\n"),
    # RDI/Teledyne: $PRDID,pitch,roll,heading
    "PRDID": AttitudeLayout(2, 1, 0, "$PRDID,-89.99,-179.99,359.99*FF\r\n"),
    # Teleflex/Honeywell TCM: $PTNTHPR,heading,status,pitch,status,roll,status
    "PTNTHPR": AttitudeLayout(0, 4, 2, "$PTNTHPR,359.9,N,-89.9,N,-179.9,N*FF\r\n"),
}
"""Proprietary sentences with heading, roll and pitch: their address field without '$', and layout."""

HEADING_SENTENCES = {"HDT": "$HEHDT,359.999,T*FF\r\n", "THS": "$HETHS,359.999,A*FF\r\n"}
"""Heading sentences (any talker), each with its longest form at 0.001 deg."""
ROT_WORST = "$HEROT,-9999.999,A*FF\r\n"


def line_load(rate_hz: float, heading: str, attitude: str, rate_of_turn: bool) -> float:
    """Bytes per second the configured sentences need at most."""
    size = len(HEADING_SENTENCES[heading])
    if attitude != "none":
        size += len(ATTITUDE_SENTENCES[attitude].worst)
    if rate_of_turn:
        size += len(ROT_WORST)
    return rate_hz * size


@dataclass(frozen=True)
class Heading:
    heading_deg: float | None
    """None: the field is empty (no heading)."""
    valid: bool
    """THS: mode A only; HDT: a heading is present."""
    mode: str
    """THS mode indicator (A, E, M, S, V), 'A' for HDT with a heading, 'V' without."""


@dataclass(frozen=True)
class PitchRoll:
    heading_deg: float | None
    pitch_deg: float
    roll_deg: float


@dataclass(frozen=True)
class RateOfTurn:
    rate_deg_min: float
    valid: bool


def checksum_ok(line: str) -> bool:
    """``line`` (no CR LF) is a sentence with a checksum, and the checksum matches (whatever its length)."""
    match = _LINE.fullmatch(line)
    if match is None:
        return False
    return reduce(xor, match["body"].encode("ascii"), 0) == int(match["sum"], 16)


def address(line: str) -> str:
    """The address field of a checksum-valid sentence (``GPGGA``, ``PASHR``, ``PTNL``), what a device is named by."""
    match = _LINE.fullmatch(line)
    return match["address"] if match else ""


def sentence_kind(line: str) -> str:
    """'HDT', 'THS', 'ROT' (any talker), a proprietary address ('PASHR'), or '' when not ours."""
    match = _LINE.fullmatch(line)
    if match is None:
        return ""
    address = match["address"]
    if address in ATTITUDE_SENTENCES:
        return address
    if address.startswith("P"):
        return ""
    return address[2:] if address[2:] in ("HDT", "THS", "ROT") else ""


def _fields(line: str) -> list[str]:
    return line[:line.rindex("*")].split(",")[1:]


def _number(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"not a finite number: {text!r}")
    return value


def decode(line: str) -> Heading | PitchRoll | RateOfTurn | None:
    """The content of a checksum-valid sentence of ``sentence_kind`` != ''; ValueError when a field is
    malformed (counted by the caller as undecodable, never used)."""
    kind = sentence_kind(line)
    if kind == "HDT":
        message = pynmea2.parse(line, check=True)
        if not message.heading:
            return Heading(None, False, "V")
        return Heading(_number(message.heading) % 360.0, True, "A")
    if kind == "THS":
        fields = _fields(line)
        if len(fields) != 2:
            raise ValueError(f"THS has 2 fields, got {len(fields)}")
        mode = fields[1] or "V"
        heading = _number(fields[0]) % 360.0 if fields[0] else None
        return Heading(heading, mode == "A" and heading is not None, mode)
    if kind == "ROT":
        message = pynmea2.parse(line, check=True)
        return RateOfTurn(_number(message.rate_of_turn), message.status == "A")
    layout = ATTITUDE_SENTENCES[kind]
    fields = _fields(line)
    if len(fields) <= max(layout.roll, layout.pitch, layout.heading or 0):
        raise ValueError(f"{kind} has too few fields ({len(fields)})")
    heading = _number(fields[layout.heading]) % 360.0 if layout.heading is not None and fields[layout.heading] else None
    return PitchRoll(heading, _number(fields[layout.pitch]), layout.roll_sign * _number(fields[layout.roll]))
