"""The report's dynamic sections, redrawn from results.json alone: per turn (``rate_of_turn``) or per
motion (``ship_motion``), the heading error and the reference's heading rate against time, and the
figures against their limits."""

from __future__ import annotations

from typing import Any

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bench.checked_toml import Table
from bench.reports.figures import STYLE, svg
from bench.reports.section import Section, register

TURN_FIGURES = ("rate_deg_s", "clock_offset_s", "u_clock_offset_s", "latency_s", "u_latency_s",
                "error_before_deg", "error_during_max_deg", "error_after_deg", "change_deg", "follow_up_deg",
                "u_reference_max_deg")
SERIES = ("time_s", "heading_error_deg", "reference_rate_deg_s", "u_reference_deg")


def _series(table: Table) -> dict[str, list[float]]:
    """The four time series of one turn, equal lengths, finite numbers."""
    first = table.data.get("time_s")
    if not isinstance(first, list) or len(first) < 2:
        raise table.error("time_s", "a list of at least 2 times", first)
    return {key: table.vector(key, len(first)).tolist() for key in SERIES}


def load(table: Table) -> dict[str, Any]:
    turns = table.data.get("turns")
    if not isinstance(turns, list) or not turns:
        raise table.error("turns", "a non-empty list of turns", turns)
    loaded = []
    for i, raw in enumerate(turns):
        turn = Table(raw, table.source, table.key_path(f"turns[{i}]")) if isinstance(raw, dict) else None
        if turn is None:
            raise table.error(f"turns[{i}]", "a table of the turn's figures", raw)
        row = {key: turn.float(key) for key in TURN_FIGURES}
        row["rot_error_deg_s"] = _optional(turn, "rot_error_deg_s")
        row["horizontal_accel_m_s2"] = _optional(turn, "horizontal_accel_m_s2")  # absent in records before it
        row["series"] = _series(turn.table("series", required=True))
        loaded.append(row)
    failures = _failures(table)
    return {"turns": loaded, "clock": _clock(table, len(loaded)), "latitude_deg": table.float("latitude_deg", minimum=-90.0, maximum=90.0),
            "limit_during_deg": table.float("limit_during_deg", minimum=0.0),
            "limit_after_deg": table.float("limit_after_deg", minimum=0.0),
            "verdict": table.str("verdict", choices=("PASS", "FAIL")), "failures": failures}


def _optional(table: Table, key: str) -> float | None:
    """A figure that may be null or absent (not measured: a turn too short to hold its rate, a unit that never
    settled; a record made before the bench reported it)."""
    return None if table.data.get(key) is None else table.float(key)


CLOCK_FIGURES = ("offset_s", "u_offset_s", "drift_ppm", "u_drift_ppm", "epoch_s", "chi")
CLOCK_RECORD_FIGURES = ("u_time_s", "own_relation_off_s", "u_timing_deg")


def _clock(table: Table, records: int) -> dict[str, Any] | None:
    """The campaign's clock relation (``clock``): offset, drift, and per record its timing figures; None for a
    record made before the bench fitted one (its report still renders, and says so)."""
    if "clock" not in table.data:
        return None
    clock = table.table("clock", required=True)
    rows = clock.data.get("records")
    if not isinstance(rows, list) or len(rows) != records or not all(isinstance(r, dict) for r in rows):
        raise clock.error("records", f"a list of {records} tables, one per record", rows)
    return {**{key: clock.float(key) for key in CLOCK_FIGURES},
            "records": [{key: Table(r, table.source, clock.key_path(f"records[{i}]")).float(key, minimum=0.0)
                         for key in CLOCK_RECORD_FIGURES} for i, r in enumerate(rows)]}


def _failures(table: Table) -> list[str]:
    """The section's ``failures``: what failed and why, in words."""
    failures = table.data.get("failures", [])
    if not isinstance(failures, list) or not all(isinstance(f, str) for f in failures):
        raise table.error("failures", "a list of texts", failures)
    return failures


def time_series(panels: list[tuple[str, dict[str, list[float]]]], limits: list[tuple[float, str]], salt: str) -> str:
    """One panel per record: heading error (with the reference's 2u band and ± each limit) over the table rate."""
    with matplotlib.rc_context({**STYLE, "svg.hashsalt": salt}):
        fig = Figure(figsize=(6.6, 1.9 * len(panels)))
        FigureCanvasAgg(fig)
        for row, (title, series) in enumerate(panels):
            s = {key: np.array(value) for key, value in series.items()}
            ax = fig.add_subplot(len(panels), 1, row + 1)
            ax.fill_between(s["time_s"], s["heading_error_deg"] - 2 * s["u_reference_deg"],
                            s["heading_error_deg"] + 2 * s["u_reference_deg"], color="tab:blue", alpha=0.2, linewidth=0)
            ax.plot(s["time_s"], s["heading_error_deg"], color="tab:blue", linewidth=0.9)
            for limit, style in limits:
                for sign in (1.0, -1.0):
                    ax.axhline(sign * limit, color="tab:red", linewidth=0.6, linestyle=style)
            ax.set_ylabel("heading error, °")
            ax.set_title(title, fontsize=9)
            ax.grid(alpha=0.3)
            rate = ax.twinx()
            rate.plot(s["time_s"], s["reference_rate_deg_s"], color="tab:grey", linewidth=0.8)
            rate.set_ylabel("heading rate, °/s", color="tab:grey")
        fig.axes[-2].set_xlabel("time from the motion's start, s (unit clock)")  # the last error axis (its twin follows)
        fig.tight_layout()
        return svg(fig)


def figures(section: dict[str, Any]) -> dict[str, str]:
    panels = [(f"turn at {t['rate_deg_s']:+g} °/s", t["series"]) for t in section["turns"]]
    limits = [(section["limit_during_deg"], ":"), (section["limit_after_deg"], "--")]
    return {"time_series": time_series(panels, limits, "rate_of_turn")}


def conformity(section: dict[str, Any]) -> list[dict[str, Any]]:
    worst_during = max(abs(t["error_during_max_deg"]) for t in section["turns"])
    worst_after = max((t["error_after_deg"] for t in section["turns"]), key=abs)
    return [{"specification": "Rate of turn: max |heading error| during the turns; heading error after them "
                              "(limits × sec φ)",
             "result": f"{worst_during:.3f}°; {worst_after:+.3f}°",
             "limit": f"≤ {section['limit_during_deg']:.3f}°; ±{section['limit_after_deg']:.3f}°",
             "verdict": section["verdict"]}]


SECTION = register(Section("rate_of_turn", "Rate of turn (heading in motion)", load, figures, conformity))


MOTION_FIGURES = ("heading_deg", "clock_offset_s", "u_clock_offset_s", "error_before_deg", "u_reference_max_deg",
                  "motion_s", "horizontal_accel_m_s2")
SETTLED_FIGURES = ("settling_s", "mean_deg", "peak_deg", "rms_deg", "pitch_peak_deg", "roll_peak_deg")
"""Null for a unit that did not settle within the motion."""


def load_motion(table: Table) -> dict[str, Any]:
    motions = table.data.get("motions")
    if not isinstance(motions, list) or not motions:
        raise table.error("motions", "a non-empty list of motions", motions)
    loaded = []
    for i, raw in enumerate(motions):
        if not isinstance(raw, dict):
            raise table.error(f"motions[{i}]", "a table of the motion's figures", raw)
        motion = Table(raw, table.source, table.key_path(f"motions[{i}]"))
        readings = motion.data.get("readings_deg")
        loaded.append({"where": motion.str("where"), **{key: motion.float(key) for key in MOTION_FIGURES},
                       **{key: _optional(motion, key) for key in SETTLED_FIGURES},
                       "readings_deg": motion.vector("readings_deg", len(readings) if isinstance(readings, list) else 0),
                       "series": _series(motion.table("series", required=True))})
    failures = _failures(table)
    return {"motions": loaded, "clock": _clock(table, len(loaded)),
            "latitude_deg": table.float("latitude_deg", minimum=-90.0, maximum=90.0),
            "band_deg": table.float("band_deg", minimum=0.0), "interval_s": table.float("interval_s", minimum=0.0),
            "settling_limit_s": table.float("settling_limit_s", minimum=0.0),
            "limit_mean_deg": table.float("limit_mean_deg", minimum=0.0),
            "limit_peak_deg": table.float("limit_peak_deg", minimum=0.0),
            "verdict": table.str("verdict", choices=("PASS", "FAIL")), "failures": failures}


def motion_figures(section: dict[str, Any]) -> dict[str, str]:
    panels = [(f"ship motion {m['where']} (heading {m['heading_deg']:g}°)", m["series"]) for m in section["motions"]]
    limits = [(section["limit_peak_deg"], ":"), (section["limit_mean_deg"], "--")]
    return {"time_series": time_series(panels, limits, "ship_motion")}


def motion_conformity(section: dict[str, Any]) -> list[dict[str, Any]]:
    settled = [m for m in section["motions"] if m["mean_deg"] is not None]
    unsettled = len(section["motions"]) - len(settled)
    result = "; ".join([*([f"{max((m['mean_deg'] for m in settled), key=abs):+.3f}°",
                           f"{max(abs(m['peak_deg']) for m in settled):.3f}°"] if settled else []),
                        *([f"{unsettled} motion(s) not settled"] if unsettled else [])])
    return [{"specification": "Ship motion: settled in motion, then mean and peak heading error (limits × sec φ)",
             "result": result,
             "limit": f"settled ≤ {section['settling_limit_s']:g} s; ±{section['limit_mean_deg']:.3f}°; "
                      f"≤ {section['limit_peak_deg']:.3f}°",
             "verdict": section["verdict"]}]


MOTION_SECTION = register(Section("ship_motion", "Ship motion (Scorsby table)", load_motion, motion_figures,
                                  motion_conformity))


MAP_NAMES = ("heading", "pitch", "roll")


def _grid(table: Table, key: str, rows: int, columns: int) -> list[list[float | None]]:
    """A rows x columns grid of finite numbers >= 0 or None (a bin the tumble did not visit)."""
    grid = table.data.get(key)
    ok = isinstance(grid, list) and len(grid) == rows and all(isinstance(r, list) and len(r) == columns for r in grid)
    if not ok or not all(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool) and v >= 0.0)
                         for r in grid for v in r):
        raise table.error(key, f"{rows} x {columns} numbers >= 0 (or null)", grid)
    return grid


def load_tumbling(table: Table) -> dict[str, Any]:
    pitch = table.data.get("pitch_edges_deg")
    roll = table.data.get("roll_edges_deg")
    if not isinstance(pitch, list) or len(pitch) < 2 or not isinstance(roll, list) or len(roll) < 2:
        raise table.error("pitch_edges_deg", "lists of bin edges (pitch_edges_deg, roll_edges_deg)", pitch)
    maps = table.table("maps", required=True)
    maxima = table.table("maxima", required=True)
    failures = _failures(table)
    return {"pitch_edges_deg": table.vector("pitch_edges_deg", len(pitch)).tolist(),
            "roll_edges_deg": table.vector("roll_edges_deg", len(roll)).tolist(),
            "maps": {name: _grid(maps, name, len(pitch) - 1, len(roll) - 1) for name in MAP_NAMES},
            "maxima": {name: {key: maxima.table(name, required=True).float(key)
                              for key in ("error_deg", "pitch_deg", "roll_deg")} for name in MAP_NAMES},
            "coverage": table.float("coverage", minimum=0.0, maximum=1.0),
            "clock_offset_s": table.float("clock_offset_s"), "u_clock_offset_s": table.float("u_clock_offset_s"),
            "u_reference_max_deg": table.float("u_reference_max_deg", minimum=0.0),
            "error_before_deg": table.float("error_before_deg"),
            "horizontal_accel_m_s2": _optional(table, "horizontal_accel_m_s2"),  # absent in records before it
            "latitude_deg": table.float("latitude_deg", minimum=-90.0, maximum=90.0),
            "limit_heading_deg": table.float("limit_heading_deg", minimum=0.0),
            "rate_deg_s": table.float("rate_deg_s"), "middle_deg": table.float("middle_deg"),
            "verdict": table.str("verdict", choices=("PASS", "FAIL")), "failures": failures}


def tumbling_figures(section: dict[str, Any]) -> dict[str, str]:
    """The error maps: max |error| per (pitch, roll) bin, blank where the tumble did not pass."""
    pitch, roll = section["pitch_edges_deg"], section["roll_edges_deg"]
    with matplotlib.rc_context({**STYLE, "svg.hashsalt": "tumbling"}):
        fig = Figure(figsize=(6.6, 2.4))
        FigureCanvasAgg(fig)
        for k, name in enumerate(MAP_NAMES):
            ax = fig.add_subplot(1, 3, k + 1)
            grid = np.array([[np.nan if v is None else v for v in row] for row in section["maps"][name]], float)
            mesh = ax.pcolormesh(roll, pitch, np.ma.masked_invalid(grid), cmap="viridis", shading="flat")
            fig.colorbar(mesh, ax=ax, label=f"max |{name} error|, °")
            worst = section["maxima"][name]
            ax.plot(worst["roll_deg"], worst["pitch_deg"], "x", color="tab:red")
            ax.set_xlabel("roll, °")
            ax.set_ylabel("pitch, °") if k == 0 else None
            ax.set_title(name, fontsize=9)
        fig.tight_layout()
        return {"error_map": svg(fig)}


def tumbling_conformity(section: dict[str, Any]) -> list[dict[str, Any]]:
    worst = section["maxima"]["heading"]
    return [{"specification": "Tumbling: max |heading error| over every attitude visited (limit × sec φ)",
             "result": f"{abs(worst['error_deg']):.3f}° at pitch {worst['pitch_deg']:.1f}°, roll {worst['roll_deg']:.1f}°",
             "limit": f"≤ {section['limit_heading_deg']:.3f}°", "verdict": section["verdict"]}]


TUMBLING_SECTION = register(Section("tumbling", "Tumbling (every attitude)", load_tumbling, tumbling_figures,
                                    tumbling_conformity))
