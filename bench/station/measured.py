"""A station file updated with the installation a calibration measured, comments and layout kept.

Only the three installation keys change; a lab reviews the file (the record keeps it as
``station-measured.toml``) and puts it in place of the old one with its certificate's figures.
"""

from __future__ import annotations

import re

KEYS = ("azimuth_offset_deg", "level_pitch_arcmin", "level_roll_arcmin")


def with_installation(text: str, azimuth_offset_deg: float, level_pitch_arcmin: float, level_roll_arcmin: float,
                      note: str) -> str:
    """``text`` with [installation]'s azimuth offset and level errors replaced (added if absent)."""
    values = dict(zip(KEYS, (azimuth_offset_deg, level_pitch_arcmin, level_roll_arcmin)))
    lines = text.splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.strip() == "[installation]")
    except StopIteration:
        raise ValueError("the station file has no [installation] table") from None
    end = next((i for i in range(start + 1, len(lines)) if lines[i].lstrip().startswith("[")), len(lines))
    for i in range(start + 1, end):
        match = re.match(r"\s*([A-Za-z_]+)\s*=", lines[i])
        if match and match.group(1) in values:
            key = match.group(1)
            lines[i] = f"{key} = {values.pop(key):.6f}"
    lines[start + 1:start + 1] = [f"# {note}"] + [f"{key} = {value:.6f}" for key, value in values.items()]
    return "\n".join(lines) + "\n"
