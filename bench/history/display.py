"""A history row as people read it: local times and short key figures (the CLI's listing, the GUI's table)."""

from __future__ import annotations

import datetime as dt

# short names for the key figures of a history row (the database keeps the long ones)
SHORT_FIGURES = {"max_abs_heading_error_deg": "static max", "sigma_heading_deg": "σ", "spread_heading_deg": "spread",
                 "max_abs_gyro_bias_dph": "gyro bias", "max_abs_accel_bias_ug": "accel bias",
                 "table_azimuth_offset_deg": "table az", "max_gyro_arw_deg_rth": "ARW",
                 "max_gyro_bias_instability_dph": "bias inst."}
FIGURE_UNITS = {"deg": "°", "dph": "°/h", "ug": "µg", "deg_rth": "°/√h"}


def local_time(stamp: str) -> str:
    """``20261215T152117Z`` (UTC, as records name themselves) as local time ``2026-12-15 16:21:17``."""
    try:
        utc = dt.datetime.strptime(stamp, "%Y%m%dT%H%M%SZ").replace(tzinfo=dt.timezone.utc)
    except ValueError:
        return stamp
    return utc.astimezone().strftime("%Y-%m-%d %H:%M:%S")


def figures_text(figures: dict) -> str:
    """Key figures short: ``static max 0.301°  σ 0.048°``."""
    parts = []
    for key, value in figures.items():
        name = SHORT_FIGURES.get(key, key)
        unit = next((u for suffix, u in sorted(FIGURE_UNITS.items(), key=lambda i: -len(i[0]))
                     if key.endswith("_" + suffix)), "")
        parts.append(f"{name} {value:.3g}{unit}" if isinstance(value, float) else f"{name} {value}")
    return "  ".join(parts)
