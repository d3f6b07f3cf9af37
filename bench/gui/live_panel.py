"""Live: the unit's heading, pitch, roll and stage as large readouts; plots of the heading error against
the reference (with the limit lines) and of the raw gyro and accelerometer data.

A 100-Hz timer drains the :class:`~bench.gui.live_feed.LiveFeed` and redraws the curves once per
tick, whatever the message rate (an unthrottled simulated unit sends thousands a second): each
curve keeps the last ``WINDOW`` points, and pyqtgraph draws only what is in view, downsampled.
The x axis is unit time, kept continuous across the unit's restarts.
"""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PyQt6.QtCore import Qt, QTimer
from PyQt6.QtGui import QFont
from PyQt6.QtWidgets import QGridLayout, QLabel, QVBoxLayout, QWidget

from bench.gui.live_feed import LiveFeed
from bench.gui.station_panel import stage_name
from bench.sgunit.messages import Stage

PLOT_HZ = 100
WINDOW = 3000
"""Points kept per curve."""
AXIS_COLOURS = ("#d62728", "#2ca02c", "#1f77b4")


class _Ring:
    """The last ``size`` rows of ``columns`` floats."""

    def __init__(self, columns: int, size: int = WINDOW) -> None:
        self.data = np.full((size, columns), np.nan)
        self.count = 0

    def extend(self, rows: np.ndarray) -> None:
        rows = rows[-len(self.data):]
        n = len(rows)
        self.data = np.roll(self.data, -n, axis=0)
        self.data[-n:] = rows
        self.count = min(len(self.data), self.count + n)

    def view(self) -> np.ndarray:
        return self.data[len(self.data) - self.count:]

    def clear(self) -> None:
        self.data[:] = np.nan
        self.count = 0


class _Clock:
    """Unit time made continuous: a restart of the unit (time going back) adds an offset."""

    def __init__(self) -> None:
        self.offset = 0.0
        self.last: float | None = None

    def __call__(self, times: np.ndarray) -> np.ndarray:
        out = np.empty_like(times)
        for i, t in enumerate(times):
            if self.last is not None and t + self.offset < self.last - 1e-6:
                self.offset = self.last - t
            out[i] = self.last = t + self.offset
        return out


def _readout(title: str) -> tuple[QLabel, QLabel]:
    caption = QLabel(title)
    caption.setAlignment(Qt.AlignmentFlag.AlignCenter)
    value = QLabel("–")
    value.setAlignment(Qt.AlignmentFlag.AlignCenter)
    font = QFont()
    font.setPointSize(26)
    font.setBold(True)
    value.setFont(font)
    value.setMinimumWidth(170)
    return caption, value


class LivePanel(QWidget):
    def __init__(self, feed: LiveFeed, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.feed = feed
        pg.setConfigOptions(antialias=False, background="w", foreground="k")
        readouts = QGridLayout()
        self.readouts: dict[str, QLabel] = {}
        for column, key in enumerate(("heading", "pitch", "roll", "stage")):
            caption, value = _readout(key + (" (deg)" if key != "stage" else ""))
            value.setObjectName(f"readout-{key}")
            self.readouts[key] = value
            readouts.addWidget(caption, 0, column)
            readouts.addWidget(value, 1, column)

        self.error_plot = pg.PlotWidget(title="heading error against the reference (deg)")
        self.error_plot.setLabel("bottom", "unit time", "s")
        self.error_curve = self.error_plot.plot(pen=pg.mkPen("#1f77b4", width=1))
        self.limit_lines = [pg.InfiniteLine(angle=0, pen=pg.mkPen("#d62728", width=1, style=Qt.PenStyle.DashLine))
                            for _ in range(2)]
        for line in self.limit_lines:
            self.error_plot.addItem(line)
        self.gyro_plot = pg.PlotWidget(title="raw gyro rate (deg/s)")
        self.accel_plot = pg.PlotWidget(title="raw specific force (m/s²)")
        self.gyro_curves, self.accel_curves = [], []
        for plot, curves in ((self.gyro_plot, self.gyro_curves), (self.accel_plot, self.accel_curves)):
            plot.addLegend(offset=(5, 5))
            plot.setLabel("bottom", "unit time", "s")
            for name, colour in zip("xyz", AXIS_COLOURS):
                curves.append(plot.plot(pen=pg.mkPen(colour, width=1), name=name))
        for plot in (self.error_plot, self.gyro_plot, self.accel_plot):
            plot.setClipToView(True)
            plot.setDownsampling(auto=True, mode="peak")
            plot.showGrid(x=True, y=True, alpha=0.3)
        self.set_limit(0.34)

        layout = QVBoxLayout(self)
        layout.addLayout(readouts)
        layout.addWidget(self.error_plot, 2)
        layout.addWidget(self.gyro_plot, 1)
        layout.addWidget(self.accel_plot, 1)

        self.errors = _Ring(2)
        self.raw = _Ring(7)
        self.clock = _Clock()
        self.raw_clock = _Clock()
        self.ticks = 0
        self.samples_drawn = 0
        self.timer = QTimer(self)
        self.timer.setTimerType(Qt.TimerType.PreciseTimer)
        self.timer.timeout.connect(self.tick)
        self.timer.start(1000 // PLOT_HZ)

    def set_limit(self, limit_deg: float) -> None:
        """The limit lines at ± the procedure's heading-error limit."""
        self.limit_deg = limit_deg
        self.limit_lines[0].setValue(limit_deg)
        self.limit_lines[1].setValue(-limit_deg)
        self.error_plot.setYRange(-3 * limit_deg, 3 * limit_deg)

    def clear(self) -> None:
        self.errors.clear()
        self.raw.clear()

    def tick(self) -> None:
        """One redraw: drain what arrived, update readouts and curves (GUI thread, 100 Hz)."""
        self.ticks += 1
        attitude, raw = self.feed.drain()
        if len(attitude):
            self._show_attitude(attitude[-1])
            recent = attitude[-WINDOW:]
            rows = np.column_stack((self.clock(recent[:, 0]),
                                    np.where(recent[:, 4] >= Stage.FINE_ALIGNMENT, recent[:, 6], np.nan)))
            self.errors.extend(rows)
            view = self.errors.view()
            self.error_curve.setData(view[:, 0], view[:, 1], connect="finite", skipFiniteCheck=True)
            self.samples_drawn += len(attitude)
        if len(raw):
            raw = raw[-WINDOW:].copy()
            raw[:, 0] = self.raw_clock(raw[:, 0])
            self.raw.extend(raw)
            view = self.raw.view()
            for k, curve in enumerate(self.gyro_curves):
                curve.setData(view[:, 0], view[:, 1 + k], skipFiniteCheck=True)
            for k, curve in enumerate(self.accel_curves):
                curve.setData(view[:, 0], view[:, 4 + k], skipFiniteCheck=True)
            self.samples_drawn += len(raw)

    def _show_attitude(self, row: np.ndarray) -> None:
        """One attitude row (``ATTITUDE_COLUMNS``)."""
        _, heading, pitch, roll, stage = row[:5].tolist()
        self.readouts["heading"].setText(f"{heading:.3f}")
        self.readouts["pitch"].setText(f"{pitch:+.3f}")
        self.readouts["roll"].setText(f"{roll:+.3f}")
        self.readouts["stage"].setText(stage_name(int(stage)))
