"""Live: the unit's heading, pitch, roll and stage and the table's three angles as large readouts; plots
of the heading error against the reference (with the limit lines) and of the raw gyro and accelerometer
data, on a unit-time axis read as h:mm:ss.

A 100-Hz timer drains the :class:`~bench.gui.live_feed.LiveFeed` and redraws the curves once per
tick, whatever the message rate (an unthrottled simulated unit sends thousands a second): each
curve keeps the last ``WINDOW`` points, and pyqtgraph draws only what is in view, downsampled.
The x axis is unit time, kept continuous across the unit's restarts. The traces stay until the operator
clears them ("Clear plots"): a campaign's end or the station reopening does not wipe what was measured.
While attitude arrives but no raw data (a procedure that does not ask the unit for it), the raw plots
say so rather than look frozen.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np
import pyqtgraph as pg
from PyQt6.QtCore import Qt, QTimer
from PyQt6.QtGui import QFont
from PyQt6.QtWidgets import QGridLayout, QLabel, QPushButton, QVBoxLayout, QWidget

from bench.gui.live_feed import LiveFeed
from bench.gui.station_panel import stage_name
from bench.gui.station_view import StationView
from bench.sgunit.messages import Stage
from bench.station import AXIS_NAMES

PLOT_HZ = 100
WINDOW = 3000
"""Points kept per curve."""
AXIS_COLOURS = ("#d62728", "#2ca02c", "#1f77b4")
RAW_QUIET_S = 2.0
"""Wall seconds of attitude without raw data after which the raw plots say that none comes."""
GYRO_TITLE, ACCEL_TITLE = "raw gyro rate (deg/s)", "raw specific force (m/s²)"


def clock_text(seconds: float, spacing: float = 1.0) -> str:
    """Unit time as a person reads it: ``m:ss`` below an hour, ``h:mm:ss`` above (tenths when ticks are close)."""
    sign, seconds = ("-" if seconds < 0 else ""), abs(seconds)
    tenths = spacing < 1.0
    whole = math.floor(seconds + (0.05 if tenths else 0.5))
    h, rest = divmod(whole, 3600)
    m, sec = divmod(rest, 60)
    text = f"{h}:{m:02d}:{sec:02d}" if h else f"{m}:{sec:02d}"
    if tenths:
        text += f".{int((seconds - math.floor(seconds)) * 10 + 0.5) % 10}"
    return sign + text


def degrees_text(radians: float, decimals: int) -> str:
    """An angle in degrees with no "-0.000" for a value that rounds to zero."""
    value = math.degrees(radians)
    return f"{0.0 if abs(value) < 0.5 * 10 ** -decimals else value:.{decimals}f}"


class UnitTimeAxis(pg.AxisItem):
    """A bottom axis of unit time in ``m:ss`` / ``h:mm:ss`` with no SI prefix ("ks" is no time people read)."""

    def __init__(self) -> None:
        super().__init__("bottom")
        self.enableAutoSIPrefix(False)
        self.setLabel("unit time (h:mm:ss)")

    def tickSpacing(self, minVal: float, maxVal: float, size: float) -> list[tuple[float, float]]:  # noqa: N802, N803
        span = max(maxVal - minVal, 1e-9)
        target = span / max(size / 90.0, 1.0)  # a tick every 90 px or so
        steps = (0.1, 0.2, 0.5, 1, 2, 5, 10, 15, 30, 60, 120, 300, 600, 900, 1800, 3600, 7200, 14400, 21600, 43200)
        major = next((s for s in steps if s >= target), 86400.0)
        return [(major, 0.0)]

    def tickStrings(self, values: list[float], scale: float, spacing: float) -> list[str]:  # noqa: N802
        return [clock_text(v, spacing) for v in values]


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
    font.setPointSize(22)
    font.setBold(True)
    value.setFont(font)
    return caption, value


LONGEST_STAGE = max((stage_name(s) for s in Stage), key=len)


class LivePanel(QWidget):
    def __init__(self, feed: LiveFeed, station: Callable[[], StationView | None] = lambda: None,
                 parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.feed = feed
        self.station = station
        """() -> the station in use now (its table angles are shown), or None."""
        pg.setConfigOptions(antialias=False, background="w", foreground="k")
        readouts = QGridLayout()
        self.readouts: dict[str, QLabel] = {}
        unit_keys = ("heading", "pitch", "roll", "stage")
        for column, key in enumerate(unit_keys):
            caption, value = _readout(("unit " if key != "stage" else "") + key + (" (deg)" if key != "stage" else ""))
            value.setObjectName(f"readout-{key}")
            self.readouts[key] = value
            readouts.addWidget(caption, 0, column)
            readouts.addWidget(value, 1, column)
        for column, name in enumerate(AXIS_NAMES):
            caption, value = _readout(f"table {name} (deg)")
            value.setObjectName(f"readout-table-{name}")
            self.readouts[f"table-{name}"] = value
            readouts.addWidget(caption, 2, column)
            readouts.addWidget(value, 3, column)
        self.clear_button = QPushButton("Clear plots")
        self.clear_button.setObjectName("clear-plots")
        self.clear_button.setToolTip("forget the traces shown (they are kept until then, across campaigns)")
        self.clear_button.clicked.connect(self.clear)
        readouts.addWidget(self.clear_button, 3, 3, Qt.AlignmentFlag.AlignCenter)
        # the stage column takes the longest stage name at its font (the test checks that nothing is clipped)
        stage_font = self.readouts["stage"].fontMetrics()
        self.readouts["stage"].setMinimumWidth(stage_font.horizontalAdvance(LONGEST_STAGE) + 12)
        for column in range(4):
            readouts.setColumnStretch(column, 1)

        self.error_plot = pg.PlotWidget(title="heading error against the reference (deg)",
                                        axisItems={"bottom": UnitTimeAxis()})
        self.error_curve = self.error_plot.plot(pen=pg.mkPen("#1f77b4", width=1))
        self.limit_lines = [pg.InfiniteLine(angle=0, pen=pg.mkPen("#d62728", width=1, style=Qt.PenStyle.DashLine))
                            for _ in range(2)]
        for line in self.limit_lines:
            self.error_plot.addItem(line)
        self.gyro_plot = pg.PlotWidget(title=GYRO_TITLE, axisItems={"bottom": UnitTimeAxis()})
        self.accel_plot = pg.PlotWidget(title=ACCEL_TITLE, axisItems={"bottom": UnitTimeAxis()})
        self.gyro_curves, self.accel_curves = [], []
        self.legends = []
        for plot, curves in ((self.gyro_plot, self.gyro_curves), (self.accel_plot, self.accel_curves)):
            # one row of three entries at the top right: a column of three was cut off in a short plot
            legend = plot.addLegend(offset=(5, 5), colCount=3)
            self.legends.append(legend)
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
        self._last_raw = self._last_attitude = 0.0
        self.raw_note = ""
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
        """Forget the traces (the operator's "Clear plots")."""
        self.errors.clear()
        self.raw.clear()
        self.error_curve.setData([], [])
        for curve in (*self.gyro_curves, *self.accel_curves):
            curve.setData([], [])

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
        now = time.monotonic()
        if len(attitude):
            self._last_attitude = now
        if len(raw):
            self._last_raw = now
        self._note_raw(now)
        if self.ticks % 20 == 0:
            self._show_table()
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

    def _note_raw(self, now: float) -> None:
        """Say on the raw plots that the unit sends no raw data now, when attitude keeps coming without it."""
        quiet = now - self._last_attitude < RAW_QUIET_S and now - self._last_raw > RAW_QUIET_S
        note = " — none now (the procedure does not ask for it)" if quiet else ""
        if note != self.raw_note:
            self.raw_note = note
            self.gyro_plot.setTitle(GYRO_TITLE + note)
            self.accel_plot.setTitle(ACCEL_TITLE + note)

    def _show_table(self) -> None:
        view = self.station()
        for name in AXIS_NAMES:
            axis = view.reading.axes.get(name) if view is not None else None
            self.readouts[f"table-{name}"].setText("–" if axis is None else degrees_text(axis.angle, 3))
