"""The station file's drive-unit keys (``position_unit``, ``velocity_unit``, ``acceleration_unit``): their
grammar, checked when the station is loaded, and their value in drive units per count. The drive's own unit
objects (CiA 402 0x60A8…0x60AA, the factor group) are read by :mod:`bench.turntable.units`, which compares both."""

from __future__ import annotations

import math
import re

INCREMENTS, REVOLUTIONS, DEGREES, RADIANS = 0xB5, 0xB4, 0x41, 0x10
"""CiA 303-2 unit codes of a position: increments, revolutions, degrees, radians."""
POWERS = {"position": 0, "velocity": 1, "acceleration": 2}

_TEXT = re.compile(r"^\s*(?:(?P<scale>[0-9.]+(?:e[-+]?\d+)?)\s+)?(?P<unit>increments|counts|rev|deg|rad|rpm)"
                   r"(?P<time>(?:/(?:s|min))*)(?P<square>\^2)?\s*$")
UNIT_TEXT_HELP = ('"[scale ]unit[/s|/min...]", unit one of increments, counts, rev, deg, rad, rpm (rev/min), '
                  'e.g. "rpm", "0.1 rpm", "increments/s", "1e-3 deg/s", "rpm/s"')


def per_rev(unit: int, counts_per_rev: int) -> float:
    return {INCREMENTS: counts_per_rev, REVOLUTIONS: 1.0, DEGREES: 360.0, RADIANS: 2.0 * math.pi}[unit]


def unit_text(text: str, counts_per_rev: int, quantity: str) -> tuple[float, str]:
    """Drive units per count (per count/s, per count/s^2) of a station file's unit text; ValueError if it is
    not one (:data:`UNIT_TEXT_HELP`) or not a ``quantity`` ("position", "velocity", "acceleration")."""
    match = _TEXT.match(text.lower())
    if match is None:
        raise ValueError(f"a unit {UNIT_TEXT_HELP}")
    unit = match["unit"]
    times = [part for part in match["time"].split("/") if part] + (["s"] if match["square"] else [])
    if unit == "rpm":
        unit, times = "rev", ["min", *times]
    if len(times) != POWERS[quantity]:
        raise ValueError(f"a {quantity} unit (with {POWERS[quantity]} time division(s)), e.g. "
                         + {"position": '"deg"', "velocity": '"rpm"', "acceleration": '"rpm/s"'}[quantity])
    code = {"increments": INCREMENTS, "counts": INCREMENTS, "rev": REVOLUTIONS, "deg": DEGREES, "rad": RADIANS}[unit]
    scale = float(match["scale"] or 1.0)
    if not scale > 0:
        raise ValueError("a positive scale")
    seconds = math.prod(60.0 if t == "min" else 1.0 for t in times)
    return per_rev(code, counts_per_rev) / counts_per_rev / scale * seconds, text.strip()
