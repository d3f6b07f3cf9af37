"""The calibration's figures: the fit's normalized residuals per window (and the verification's), and each
re-estimated error before and after the write against its limit."""

from __future__ import annotations

from typing import Any

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bench.reports.figures import STYLE, svg

CHANNELS = ("gyro x", "gyro y", "gyro z", "accel x", "accel y", "accel z")
COLOURS = ("tab:blue", "tab:orange", "tab:green")


def figures(section: dict[str, Any]) -> dict[str, str]:
    drawn = {}
    if section.get("residuals") is not None:
        drawn["residuals"] = residuals_figure(section["residuals"], section.get("verification_residuals"))
    if section.get("before_after"):
        drawn["before_after"] = before_after_figure(section["before_after"])
    return drawn


def residuals_figure(fit: dict[str, Any], verification: dict[str, Any] | None) -> str:
    """Residual / σ of every window of the fit (gyros above, accelerometers below), the verification's windows
    after a dashed line; a good fit keeps nearly all within ±3."""
    parts = [fit["normalized"]] + ([verification["normalized"]] if verification is not None else [])
    values = np.vstack(parts)
    index = np.arange(1, len(values) + 1)
    with matplotlib.rc_context({**STYLE, "svg.hashsalt": "calibration-residuals"}):
        fig = Figure(figsize=(6.6, 3.6))
        FigureCanvasAgg(fig)
        axes = fig.subplots(2, 1, sharex=True)
        for row, (ax, sensor) in enumerate(zip(axes, ("gyro", "accel"))):
            for axis in range(3):
                ax.plot(index, values[:, 3 * row + axis], ".", color=COLOURS[axis], markersize=4,
                        label=f"{sensor} {'xyz'[axis]}")
            for sign in (1, -1):
                ax.axhline(3 * sign, color="tab:red", linestyle=":", linewidth=0.8,
                           label="±3" if sign > 0 else None)
            if verification is not None:
                ax.axvline(len(fit["normalized"]) + 0.5, color="black", linestyle="--", linewidth=0.8)
            ax.set_ylabel(f"{sensor} residual / σ")
            span = max(3.5, 1.15 * float(np.max(np.abs(values[:, 3 * row:3 * row + 3]))))
            ax.set_ylim(-span, span)  # the ±3 lines always inside
            ax.grid(alpha=0.3)
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=6.5, frameon=False)
        axes[-1].set_xlabel("window (fit" + (", then verification after the dashed line)" if verification is not None
                                             else ")"))
        return svg(fig)


def before_after_figure(rows: list[dict[str, Any]]) -> str:
    """Worst |error| of each re-estimated quantity before and after the write, as a fraction of its limit."""
    names = [row["name"] for row in rows]
    before = [row["before"] / row["limit"] if row["limit"] else 0.0 for row in rows]
    after = [row["after"] / row["limit"] if row["limit"] else 0.0 for row in rows]
    position = np.arange(len(rows))
    with matplotlib.rc_context({**STYLE, "svg.hashsalt": "calibration-before-after"}):
        fig = Figure(figsize=(6.6, 0.5 + 0.45 * len(rows) + 0.6))
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        ax.barh(position + 0.2, before, height=0.38, color="tab:gray", label="before the write (estimate)")
        ax.barh(position - 0.2, after, height=0.38, color="tab:blue", label="after the write (verification)")
        ax.axvline(1.0, color="tab:red", linestyle="--", label="limit")
        ax.set_yticks(position, names)
        ax.invert_yaxis()
        ax.set_xscale("symlog", linthresh=0.01)
        ax.set_xlim(0.0, 1.6 * max(1.0, *before, *after))  # every bar and the limit line inside
        ax.set_xlabel("worst |error| / limit")
        ax.grid(alpha=0.3, axis="x")
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=6.5, frameon=False)
        return svg(fig)
