"""Report section: gyro drift and accelerometer bias from the static-characteristic errors alone.

Reads results.json's ``error_inversion`` (bench/analysis/error_inversion_section.py) strictly; a
value the positions could not determine is ``null`` and shows as "not observable". The figure
puts the measured heading error beside what the estimated errors predict, residuals below.
"""

from __future__ import annotations

from typing import Any

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bench.checked_toml import Table
from bench.reports.figures import STYLE, svg
from bench.reports.section import Section, register

CHANNELS = ("heading", "pitch", "roll")
MEASURED_KEYS = ("outer_deg", "middle_deg", "inner_deg", *(f"{c}_error_deg" for c in CHANNELS))
POSITION_KEYS = ("outer_deg", "middle_deg", "inner_deg",
                 *(f"{prefix}{c}_{suffix}" for c in CHANNELS
                   for prefix, suffix in (("", "error_deg"), ("predicted_", "error_deg"), ("", "residual_deg"))))


def load(table: Table) -> dict[str, Any]:
    """The section; withheld estimates are not read (a withheld section holds the measured errors alone: nothing
    the report shows is computed from the estimates)."""
    withheld = table.str("withheld") if table.data.get("withheld") is not None else None
    positions = table.data.get("positions")
    if not isinstance(positions, list) or not positions:
        raise table.error("positions", "a non-empty list of positions", positions)
    keys = MEASURED_KEYS if withheld else POSITION_KEYS
    rows = []
    for i, position in enumerate(positions):
        if not isinstance(position, dict):
            raise table.error(f"positions[{i}]", "an object", position)
        row = Table(position, table.source, table.key_path(f"positions[{i}]"))
        loaded = {key: row.float(key) for key in keys}
        for key in () if withheld else ("east_drift_dph", "east_drift_u_dph", "east_drift_measured_dph"):
            loaded[key] = _optional(row, key)
        rows.append(loaded)
    common = {"mode": table.str("mode", choices=("realign", "tracking")), "model": table.str("model"),
              "observability": table.str("observability"), "rank": table.int("rank", minimum=0, maximum=6),
              "fit": _fit(table), "withheld": withheld, "positions": rows}
    if withheld:
        return common
    return {
        **common,
        "sigma_source": table.str("sigma_source", choices=("a priori", "residual variance")),
        **{key: _optional_vector(table, key) for key in ("gyro_drift_dph", "gyro_drift_u_dph",
                                                          "accel_bias_ug", "accel_bias_u_ug")},
        "rms_residual_deg": _channels(table, "rms_residual_deg"),
        "channel_sigma_deg": _channels(table, "channel_sigma_deg"),
        "chi_square": table.float("chi_square", minimum=0.0),
        "dof": table.int("dof", minimum=0),
    }


def _fit(table: Table) -> dict[str, Any] | None:
    """The fit judged against a-priori σ (absent from records made before it was)."""
    if table.data.get("fit") is None:
        return None
    fit = table.table("fit")
    return {"statement": fit.str("statement"), "dof": fit.int("dof", minimum=0),
            **{key: fit.float(key, minimum=0.0) if fit.data.get(key) is not None else None
               for key in ("chi_square", "p_value")}}


def figures(section: dict[str, Any]) -> dict[str, str]:
    """Measured and predicted heading error per position, and their residuals (withheld: the measured alone)."""
    rows = section["positions"]
    index = np.arange(1, len(rows) + 1)
    if section.get("withheld"):
        return {"heading": _measured_figure(rows, index)}
    with matplotlib.rc_context({**STYLE, "svg.hashsalt": "error_inversion"}):
        fig = Figure(figsize=(6.6, 3.6))
        FigureCanvasAgg(fig)
        top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [2, 1]})
        top.plot(index, [r["heading_error_deg"] for r in rows], "o", color="tab:blue", label="measured")
        top.plot(index, [r["predicted_heading_error_deg"] for r in rows], "x-", color="tab:orange",
                 label="predicted from the estimated errors")
        top.set_ylabel("heading error, °")
        top.legend(loc="best", fontsize=8)
        bottom.bar(index, [r["heading_residual_deg"] for r in rows], color="tab:gray")
        bottom.axhline(0.0, color="black", linewidth=0.6)
        bottom.set_ylabel("residual, °")
        bottom.set_xlabel("position")
        bottom.set_xticks(index)
        for ax in (top, bottom):
            ax.grid(alpha=0.3)
        return {"heading": svg(fig)}


def _measured_figure(rows: list[dict[str, Any]], index: np.ndarray) -> str:
    with matplotlib.rc_context({**STYLE, "svg.hashsalt": "error_inversion"}):
        fig = Figure(figsize=(6.6, 2.6))
        FigureCanvasAgg(fig)
        ax = fig.subplots()
        ax.plot(index, [r["heading_error_deg"] for r in rows], "o", color="tab:blue", label="measured")
        ax.set_ylabel("heading error, °")
        ax.set_xlabel("position")
        ax.set_xticks(index)
        ax.legend(loc="best", fontsize=8)
        ax.grid(alpha=0.3)
        return svg(fig)


def _optional(row: Table, key: str) -> float | None:
    """A number, or null for "not observable" (but the key must be there)."""
    return None if row.has(key) and row.data[key] is None else row.float(key)


def _optional_vector(table: Table, key: str) -> list[float | None]:
    value = table.data.get(key)
    if not isinstance(value, list) or len(value) != 3 or not all(
            v is None or (isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v)) for v in value):
        raise table.error(key, "a list of 3 numbers or nulls (not observable)", value)
    return [None if v is None else float(v) for v in value]


def _channels(table: Table, key: str) -> dict[str, float]:
    child = table.table(key, required=True)
    return {channel: child.float(channel, minimum=0.0) for channel in CHANNELS}


register(Section(key="error_inversion", title="Instrument errors from the attitude errors", load=load,
                 figures=figures))
