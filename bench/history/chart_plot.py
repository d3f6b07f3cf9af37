"""A control chart drawn with matplotlib: as a PNG or SVG file (no display needed), or on the report's axes."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402

from bench.checked_toml import ConfigError  # noqa: E402
from bench.history.control_chart import SHEWHART, Chart  # noqa: E402

FORMATS = (".png", ".svg")


def draw(axes: Axes, chart: Chart) -> None:
    """The chart's values (and EWMA), its limits and its out-of-control campaigns in red, on ``axes``."""
    index = list(range(1, len(chart.points) + 1))
    axes.plot(index, [p.value for p in chart.points], "o-" if chart.method == SHEWHART else "o", color="0.35",
              markersize=4, linewidth=1, label=chart.figure)
    if chart.method != SHEWHART:
        axes.plot(index, [p.statistic for p in chart.points], "-", color="tab:blue", linewidth=1.5, label="EWMA")
    if chart.established:
        axes.step(index, [p.upper for p in chart.points], where="mid", color="tab:red", linewidth=1, label="limits")
        axes.step(index, [p.lower for p in chart.points], where="mid", color="tab:red", linewidth=1)
        axes.axhline(chart.center, color="tab:green", linewidth=1, label="centre")
        axes.axvspan(0.5, chart.baseline + 0.5, color="0.92", zorder=0, label="baseline")
    out = [(i, p.statistic) for i, p in zip(index, chart.points) if p.out]
    if out:
        axes.plot(*zip(*out), "o", color="tab:red", markersize=7, fillstyle="none", label="out of control")
    axes.set_xlabel("campaign")
    axes.set_ylabel(chart.figure)
    axes.set_title(f"{chart.unit} on {chart.station or 'any station'}: {chart.method}", fontsize=10)
    axes.legend(fontsize=7, loc="best")


def plot(chart: Chart, path: Path) -> Path:
    """The chart into ``path`` (.png or .svg)."""
    if path.suffix.lower() not in FORMATS:
        raise ConfigError(path, "", "a .png or .svg file name")
    figure, axes = plt.subplots(figsize=(8.0, 3.6), layout="constrained")
    draw(axes, chart)
    figure.savefig(path)
    plt.close(figure)
    return path
