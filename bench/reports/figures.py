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

STYLE = {"font.family": "DejaVu Sans", "font.size": 9, "svg.fonttype": "path"}
"""matplotlib settings of every report figure (the section figures too)."""


def static_figure(static: dict[str, Any]) -> str:
    """Heading error per position with the ±limit lines (the paper's Fig. 1)."""
    errors = [p["heading_error_deg"] for p in static["positions"]]
    limit = static["limit_deg"]
    index = np.arange(1, len(errors) + 1)
    with matplotlib.rc_context({**STYLE, "svg.hashsalt": "static"}):
        fig, ax = _axes()
        ax.plot(index, errors, "o-", color="tab:blue", label="heading error")
        for sign in (1, -1):
            ax.axhline(sign * limit, color="tab:red", linestyle="--", label=f"±{limit:g}° limit" if sign > 0 else None)
        ax.set_xlabel("position")
        ax.set_ylabel("heading error, °")
        ax.set_xticks(index)
        span = max(limit, max(abs(e) for e in errors)) * 1.25
        ax.set_ylim(-span, span)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
        return svg(fig)


def run_to_run_figure(runs: dict[str, Any]) -> str:
    """Heading per run with its mean and the ±σ band (the paper's Fig. 2)."""
    headings = np.asarray(runs["headings_deg"])
    mean, sigma = float(headings.mean()), runs["sigma_heading_deg"]
    index = np.arange(1, len(headings) + 1)
    with matplotlib.rc_context({**STYLE, "svg.hashsalt": "run_to_run"}):
        fig, ax = _axes()
        ax.axhspan(mean - sigma, mean + sigma, color="tab:orange", alpha=0.2, label=f"mean ± σ (σ = {sigma:.4f}°)")
        ax.axhline(mean, color="tab:orange", label=f"mean {mean:.4f}°")
        ax.plot(index, headings, "o", color="tab:blue", label="heading")
        ax.set_xlabel("run")
        ax.set_ylabel("heading, °")
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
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
