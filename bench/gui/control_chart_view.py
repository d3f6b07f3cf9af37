"""A control chart in the GUI's history (pyqtgraph): a unit's key figure over its campaigns on a station, its
limits, the out-of-control campaigns and the alarm line; exported as PNG or SVG by the same plot as the CLI's."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Callable

import pyqtgraph as pg
from PyQt6.QtCore import pyqtSignal
from PyQt6.QtWidgets import QComboBox, QFileDialog, QHBoxLayout, QLabel, QPushButton, QVBoxLayout, QWidget

from bench.history.chart_plot import plot
from bench.history.control_chart import EWMA, METHODS, SHEWHART, Chart, unit_charts
from bench.history.display import FIGURE_UNITS, SHORT_FIGURES
from bench.history.store import History

ALARM_STYLE = "color: #b00020; font-weight: bold;"


def figure_label(figure: str) -> str:
    """A key figure as an axis reads it: its short name and unit (``static max (°)``), not the database key."""
    unit = next((u for suffix, u in sorted(FIGURE_UNITS.items(), key=lambda i: -len(i[0]))
                 if figure.endswith("_" + suffix)), "")
    name = SHORT_FIGURES.get(figure, figure.replace("_", " "))
    return f"{name} ({unit})" if unit else name


def _key_title(chart: Chart) -> str:
    """The chart's title with the key of its traces, in their colours: above the plot, never on a point."""
    keys = [("#595959", "●", "campaign")]
    if chart.method != SHEWHART:
        keys.append(("#1f77b4", "━", "EWMA"))
    if chart.established:
        keys += [("#d62728", "━", "limits"), ("#2ca02c", "━", "centre")]
    if any(p.out for p in chart.points):
        keys.append(("#d62728", "○", "out of control"))
    key = "&nbsp;&nbsp;".join(f"<span style='color:{c}'>{mark} {name}</span>" for c, mark, name in keys)
    return f"{chart.figure} — {chart.method}&nbsp;&nbsp;&nbsp;<span style='font-size:9pt'>{key}</span>"


class CampaignAxis(pg.AxisItem):
    """The campaigns' axis: whole numbers only (the n-th campaign), no SI prefix."""

    def __init__(self) -> None:
        super().__init__("bottom")
        self.enableAutoSIPrefix(False)

    def tickSpacing(self, minVal: float, maxVal: float, size: float) -> list[tuple[float, float]]:  # noqa: N802, N803
        target = max(maxVal - minVal, 1.0) / max(size / 60.0, 1.0)  # a tick every 60 px or so
        return [(float(next(s for s in (1, 2, 5, 10, 20, 50, 100, 200, 500, 10**9) if s >= target)), 0.0)]

    def tickStrings(self, values: list[float], scale: float, spacing: float) -> list[str]:  # noqa: N802
        return [f"{v:.0f}" for v in values]


def _finite(points: list[tuple[int, float]]) -> tuple[list[int], list[float]]:
    kept = [(i, v) for i, v in points if not math.isnan(v)]
    return [i for i, _ in kept], [v for _, v in kept]


class ControlChartView(QWidget):
    log = pyqtSignal(str, str)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.charts: dict[str, Chart] = {}
        self.station = self.unit = ""
        self.history: History | None = None
        self.figure_box = QComboBox()
        self.figure_box.setObjectName("chart-figure")
        self.method_box = QComboBox()
        self.method_box.addItems(METHODS)
        self.method_box.setCurrentText(EWMA)
        self.export_button = QPushButton("Export chart…")
        self.export_button.setEnabled(False)
        self.alarm = QLabel("select a campaign to chart its unit on its station")
        self.alarm.setObjectName("chart-alarm")
        self.alarm.setWordWrap(True)
        self.plot = pg.PlotWidget(axisItems={"bottom": CampaignAxis()})
        self.plot.setMinimumHeight(180)
        self.plot.setLabel("bottom", "campaign (n-th on this station)")
        self.plot.getAxis("left").enableAutoSIPrefix(False)  # degrees stay degrees ("(x0.001)" read as millidegrees)
        self.save_path: Callable[[], str] = lambda: QFileDialog.getSaveFileName(
            self, "Export the control chart", f"{self.unit}-{self.chart.figure if self.chart else ''}.png",
            "PNG (*.png);;SVG (*.svg)")[0]
        """Where to export (tests replace it)."""
        self.figure_box.currentTextChanged.connect(self._draw)
        self.method_box.currentTextChanged.connect(self._reload)
        self.export_button.clicked.connect(self.export)
        row = QHBoxLayout()
        for label, widget in (("figure", self.figure_box), ("method", self.method_box)):
            row.addWidget(QLabel(label))
            row.addWidget(widget)
        row.addWidget(self.export_button)
        row.addStretch(1)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addLayout(row)
        layout.addWidget(self.alarm)
        layout.addWidget(self.plot)

    @property
    def chart(self) -> Chart | None:
        return self.charts.get(self.figure_box.currentText())

    def show_unit(self, history: History, station: str, unit: str) -> None:
        """Chart ``unit`` on ``station``: its key figures in the box, the first (or the one shown before) drawn."""
        self.history, self.station, self.unit = history, station, unit
        self._reload()

    def _reload(self) -> None:
        if self.history is None:
            return
        try:
            charts = unit_charts(self.history, station=self.station, unit=self.unit,
                                 method=self.method_box.currentText())
        except Exception as exc:  # a locked or broken database is reported, not raised
            self.log.emit("error", f"history: {exc}")
            return
        shown = self.figure_box.currentText()
        self.charts = {c.figure: c for c in charts}
        self.figure_box.blockSignals(True)
        self.figure_box.clear()
        self.figure_box.addItems(list(self.charts))
        if shown in self.charts:
            self.figure_box.setCurrentText(shown)
        self.figure_box.blockSignals(False)
        self._draw()

    def _draw(self) -> None:
        self.plot.clear()
        self.plot.setTitle(None)
        chart = self.chart
        self.export_button.setEnabled(chart is not None)
        if chart is None:
            self.alarm.setStyleSheet("")
            self.alarm.setText(f"{self.unit} on {self.station or 'any station'}: fewer than two finished campaigns "
                               "with a key figure, nothing to chart")
            return
        latest_out = chart.points[-1].out
        self.alarm.setText(chart.summary())
        self.alarm.setStyleSheet(ALARM_STYLE if latest_out else "")
        index = list(range(1, len(chart.points) + 1))
        self.plot.setLabel("left", figure_label(chart.figure))
        self.plot.setTitle(_key_title(chart))
        self.plot.plot(index, [p.value for p in chart.points], pen=pg.mkPen("#595959", width=1) if chart.method
                       == SHEWHART else None, symbol="o", symbolSize=5, symbolBrush="#595959", name=chart.figure)
        if chart.method != SHEWHART:
            self.plot.plot(index, [p.statistic for p in chart.points], pen=pg.mkPen("#1f77b4", width=2), name="EWMA")
        if chart.established:
            red = pg.mkPen("#d62728", width=1)
            self.plot.plot(*_finite([(i, p.upper) for i, p in zip(index, chart.points)]), pen=red, name="limits")
            self.plot.plot(*_finite([(i, p.lower) for i, p in zip(index, chart.points)]), pen=red)
            self.plot.addItem(pg.InfiniteLine(chart.center, angle=0, pen=pg.mkPen("#2ca02c", width=1)))
        out = [(i, p.statistic) for i, p in zip(index, chart.points) if p.out]
        if out:
            self.plot.plot(*zip(*out), pen=None, symbol="o", symbolSize=11, symbolPen=pg.mkPen("#d62728", width=2),
                           symbolBrush=None, name="out of control")

    def export(self) -> Path | None:
        """The chart shown, as a PNG or SVG file the operator names (matplotlib, as ``bench history --plot``)."""
        chart = self.chart
        if chart is None:
            return None
        name = self.save_path()
        if not name:
            return None
        path = Path(name)
        if path.suffix.lower() not in (".png", ".svg"):
            path = path.with_suffix(".png")
        try:
            plot(chart, path)
        except OSError as exc:
            self.log.emit("error", f"{path}: {exc.strerror or exc}")
            return None
        self.log.emit("info", f"control chart written to {path}")
        return path
