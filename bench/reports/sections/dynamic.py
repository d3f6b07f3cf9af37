"""The report's rate-of-turn section: per turn, the heading error and the reference rate against time, and
the figures against their limits, redrawn from results.json alone."""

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


def figures(section: dict[str, Any]) -> dict[str, str]:
    """One panel per turn: heading error (with the reference's 2u band and the limits) over the table rate."""
    turns = section["turns"]
    with matplotlib.rc_context({**STYLE, "svg.hashsalt": "rate_of_turn"}):
        fig = Figure(figsize=(6.6, 1.9 * len(turns)))
        FigureCanvasAgg(fig)
        for row, turn in enumerate(turns):
            s = {key: np.array(value) for key, value in turn["series"].items()}
            ax = fig.add_subplot(len(turns), 1, row + 1)
            ax.fill_between(s["time_s"], s["heading_error_deg"] - 2 * s["u_reference_deg"],
                            s["heading_error_deg"] + 2 * s["u_reference_deg"], color="tab:blue", alpha=0.2, linewidth=0)
            ax.plot(s["time_s"], s["heading_error_deg"], color="tab:blue", linewidth=0.9, label="heading error")
            for limit in (section["limit_during_deg"], -section["limit_during_deg"]):
                ax.axhline(limit, color="tab:red", linewidth=0.6, linestyle=":")
            for limit in (section["limit_after_deg"], -section["limit_after_deg"]):
                ax.axhline(limit, color="tab:red", linewidth=0.6, linestyle="--")
            ax.set_ylabel("error, °")
            ax.set_title(f"turn at {turn['rate_deg_s']:+g} °/s", fontsize=9)
            ax.grid(alpha=0.3)
            rate = ax.twinx()
            rate.plot(s["time_s"], s["reference_rate_deg_s"], color="tab:grey", linewidth=0.8)
            rate.set_ylabel("table rate, °/s", color="tab:grey")
        fig.axes[-2].set_xlabel("time from the turn's start, s (unit clock)")
        fig.tight_layout()
        return {"time_series": svg(fig)}


def conformity(section: dict[str, Any]) -> list[dict[str, Any]]:
    worst_during = max(abs(t["error_during_max_deg"]) for t in section["turns"])
    worst_after = max((t["error_after_deg"] for t in section["turns"]), key=abs)
    return [{"specification": "Rate of turn: max |heading error| during the turns; heading error after them "
                              "(limits × sec φ)",
             "result": f"{worst_during:.3f}°; {worst_after:+.3f}°",
             "limit": f"≤ {section['limit_during_deg']:.3f}°; ±{section['limit_after_deg']:.3f}°",
             "verdict": section["verdict"]}]


SECTION = register(Section("rate_of_turn", "Rate of turn (heading in motion)", load, figures, conformity))
