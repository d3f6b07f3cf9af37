"""The report's two figures, drawn with matplotlib as SVG text to inline in the HTML.

SVG keeps the figures vector in the PDF and needs no file or network; text is drawn as paths
with matplotlib's own DejaVu, so no system font is used. Each figure gets its own hash salt so
the element ids of two inline SVGs never collide.
"""

from __future__ import annotations

import io
from typing import Any

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bench.metrology.circular import heading_statistics

STYLE = {"font.family": "DejaVu Sans", "font.size": 9, "svg.fonttype": "path"}
"""matplotlib settings of every report figure (the section figures too)."""
ABOVE = {"loc": "lower left", "bbox_to_anchor": (0.0, 1.0), "ncol": 4, "fontsize": 7, "frameon": False}
"""A legend in one row above the axes: it never hides a point or a limit line."""


def static_figure(static: dict[str, Any]) -> str:
    """Heading error per position: every pass, their mean and spread, the ±limit lines (the paper's Fig. 1, and
    what its mean hides)."""
    errors = [p["heading_error_deg"] for p in static["positions"]]
    passes = [p.get("heading_passes_deg") or [] for p in static["positions"]]
    limit = static["limit_deg"]
    index = np.arange(1, len(errors) + 1)
    with matplotlib.rc_context({**STYLE, "svg.hashsalt": "static"}):
        fig, ax = _axes()
        if all(len(each) > 1 for each in passes):
            low, high = [min(each) for each in passes], [max(each) for each in passes]
            ax.fill_between(index, low, high, color="tab:blue", alpha=0.15, label="spread over the passes")
            for n in range(len(passes[0])):
                ax.plot(index, [each[n] for each in passes], ".", color="tab:gray", markersize=4,
                        label="each pass" if n == 0 else None)
        ax.plot(index, errors, "o-", color="tab:blue", label="mean over the passes")
        for sign in (1, -1):
            ax.axhline(sign * limit, color="tab:red", linestyle="--",
                       label=f"±{limit:g}° limit" if sign > 0 else None)
        ax.set_xlabel("position")
        ax.set_ylabel("heading error, °")
        ax.set_xticks(index)
        span = max(limit, max(abs(e) for each in passes for e in each) if any(passes) else 0.0,
                   max(abs(e) for e in errors)) * 1.25
        ax.set_ylim(-span, span)
        ax.grid(alpha=0.3)
        ax.legend(**ABOVE)
        return svg(fig)


def run_to_run_figure(runs: dict[str, Any]) -> str:
    """Heading per run about its circular mean, with the ±σ band (the paper's Fig. 2, across 0/360°)."""
    stats = heading_statistics(runs["headings_deg"])
    deviations, sigma = np.asarray(stats.deviations_deg), stats.sigma_deg
    index = np.arange(1, len(deviations) + 1)
    with matplotlib.rc_context({**STYLE, "svg.hashsalt": "run_to_run"}):
        fig, ax = _axes()
        ax.axhspan(-sigma, sigma, color="tab:orange", alpha=0.2, label=f"±σ (σ = {sigma:.4f}°)")
        ax.axhline(0.0, color="tab:orange", label=f"circular mean {stats.mean_deg:.4f}°")
        ax.plot(index, deviations, "o", color="tab:blue", label="heading − mean")
        ax.set_xlabel("run")
        ax.set_ylabel("heading − circular mean, °")
        ax.grid(alpha=0.3)
        ax.legend(**ABOVE)
        return svg(fig)


def _axes() -> tuple[Figure, Any]:
    """A figure on its own Agg canvas: no pyplot, so no global figure state or GUI backend."""
    fig = Figure(figsize=(6.6, 2.8))
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot()


def svg(fig: Figure) -> str:
    """The figure as an <svg> element (no XML prolog)."""
    buffer = io.StringIO()
    fig.tight_layout()
    fig.savefig(buffer, format="svg", metadata={"Date": None})
    text = buffer.getvalue()
    return text[text.index("<svg"):]
