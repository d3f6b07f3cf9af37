"""The report's dynamic sections, redrawn from results.json alone: per turn (``rate_of_turn``) or per
motion (``ship_motion``), the heading error and the reference's heading rate against time, and the
figures against their limits."""

from __future__ import annotations

from typing import Any

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bench.config import Table
from bench.reports.figures import STYLE, svg
from bench.reports.sections import Section, register

TURN_FIGURES = ("rate_deg_s", "clock_offset_s", "u_clock_offset_s", "clock_drift_ppm", "latency_s", "u_latency_s",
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
        rot = turn.data.get("rot_error_deg_s")
        row["rot_error_deg_s"] = None if rot is None else turn.float("rot_error_deg_s")
        row["series"] = _series(turn.table("series", required=True))
        loaded.append(row)
    failures = table.data.get("failures", [])
    if not isinstance(failures, list) or not all(isinstance(f, str) for f in failures):
        raise table.error("failures", "a list of texts", failures)
    return {"turns": loaded, "latitude_deg": table.float("latitude_deg", minimum=-90.0, maximum=90.0),
            "limit_during_deg": table.float("limit_during_deg", minimum=0.0),
            "limit_after_deg": table.float("limit_after_deg", minimum=0.0),
            "verdict": table.str("verdict", choices=("PASS", "FAIL")), "failures": failures}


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


MOTION_FIGURES = ("heading_deg", "clock_offset_s", "u_clock_offset_s", "error_before_deg", "mean_deg", "peak_deg",
                  "rms_deg", "pitch_peak_deg", "roll_peak_deg", "u_reference_max_deg")


def load_motion(table: Table) -> dict[str, Any]:
    motions = table.data.get("motions")
    if not isinstance(motions, list) or not motions:
        raise table.error("motions", "a non-empty list of motions", motions)
    loaded = []
    for i, raw in enumerate(motions):
        if not isinstance(raw, dict):
            raise table.error(f"motions[{i}]", "a table of the motion's figures", raw)
        motion = Table(raw, table.source, table.key_path(f"motions[{i}]"))
        loaded.append({"where": motion.str("where"), **{key: motion.float(key) for key in MOTION_FIGURES},
                       "series": _series(motion.table("series", required=True))})
    failures = table.data.get("failures", [])
    if not isinstance(failures, list) or not all(isinstance(f, str) for f in failures):
        raise table.error("failures", "a list of texts", failures)
    return {"motions": loaded, "latitude_deg": table.float("latitude_deg", minimum=-90.0, maximum=90.0),
            "limit_mean_deg": table.float("limit_mean_deg", minimum=0.0),
            "limit_peak_deg": table.float("limit_peak_deg", minimum=0.0),
            "verdict": table.str("verdict", choices=("PASS", "FAIL")), "failures": failures}


def motion_figures(section: dict[str, Any]) -> dict[str, str]:
    panels = [(f"ship motion {m['where']} (heading {m['heading_deg']:g}°)", m["series"]) for m in section["motions"]]
    limits = [(section["limit_peak_deg"], ":"), (section["limit_mean_deg"], "--")]
    return {"time_series": time_series(panels, limits, "ship_motion")}


def motion_conformity(section: dict[str, Any]) -> list[dict[str, Any]]:
    mean = max((m["mean_deg"] for m in section["motions"]), key=abs)
    peak = max(abs(m["peak_deg"]) for m in section["motions"])
    return [{"specification": "Ship motion: mean and peak heading error after settling in motion (limits × sec φ)",
             "result": f"{mean:+.3f}°; {peak:.3f}°",
             "limit": f"±{section['limit_mean_deg']:.3f}°; ≤ {section['limit_peak_deg']:.3f}°",
             "verdict": section["verdict"]}]


MOTION_SECTION = register(Section("ship_motion", "Ship motion (Scorsby table)", load_motion, motion_figures,
                                  motion_conformity))
