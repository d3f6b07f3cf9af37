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
from PyQt6.QtWidgets import QGridLayout, QHBoxLayout, QLabel, QPushButton, QVBoxLayout, QWidget

from bench.gui.live_feed import LiveFeed
from bench.gui.station_panel import angle_text, degrees_text, stage_name
from bench.gui.station_view import StationView
from bench.sgunit.messages import Stage
from bench.station import AXIS_NAMES

PLOT_HZ = 100
WINDOW = 3000
"""Points kept per curve."""
AXIS_COLOURS = ("#d62728", "#2ca02c", "#1f77b4")
RAW_QUIET_S = 2.0
"""Wall seconds of attitude without raw data after which the raw plots say that none comes."""
GYRO_TITLE, ACCEL_TITLE = "raw gyro", "raw specific force"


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


class UnitTimeAxis(pg.AxisItem):
    """A bottom axis of unit time in ``m:ss`` / ``h:mm:ss`` with no SI prefix ("ks" is no time people read)."""

    def __init__(self) -> None:
        super().__init__("bottom")
        self.enableAutoSIPrefix(False)
        self.setLabel("unit time (h:mm:ss)")

    def tickSpacing(self, minVal: float, maxVal: float, size: float) -> list[tuple[float, float]]:  # noqa: N802, N803
        span = max(maxVal - minVal, 1e-9)
        target = span / max(size / 90.0, 1.0)  # a tick every 90 px or so
        steps = (1, 2, 5, 10, 15, 30, 60, 120, 300, 600, 900, 1800, 3600, 7200, 14400, 21600, 43200)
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


def _readout(title: str, points: int = 18) -> tuple[QLabel, QLabel]:
    caption = QLabel(title)
    caption.setAlignment(Qt.AlignmentFlag.AlignCenter)
    value = QLabel("–")
    value.setAlignment(Qt.AlignmentFlag.AlignCenter)
    font = QFont()
    font.setPointSize(points)
    font.setBold(True)
    value.setFont(font)
    return caption, value


LONGEST_STAGE = max((stage_name(s) for s in Stage), key=len)


def legend_title(title: str) -> str:
    """A raw plot's title with its x, y, z key in the traces' colours: the key sits above the plot, never on a trace."""
    keys = "&nbsp;&nbsp;".join(f"<span style='color:{colour}'>━ {name}</span>" for name, colour in zip("xyz",
                                                                                                       AXIS_COLOURS))
    return f"{title}&nbsp;&nbsp;&nbsp;{keys}"


def _time_plot(title: str, left: str) -> pg.PlotWidget:
    """A plot on unit time with a named left axis (no SI prefix: degrees stay degrees)."""
    plot = pg.PlotWidget(title=title, axisItems={"bottom": UnitTimeAxis()})
    plot.setLabel("left", left)
    plot.getAxis("left").enableAutoSIPrefix(False)
    plot.getAxis("left").setTickDensity(1.6)  # a short plot kept a single tick ("-5") at the default density
    plot.setClipToView(True)
    plot.setDownsampling(auto=True, mode="peak")
    plot.showGrid(x=True, y=True, alpha=0.3)
    return plot


PHASE_BRUSH = {"alignment": (255, 193, 7, 60), "motion": (120, 144, 156, 70)}
"""The shading of the stretches of the heading-error plot that are no measurement."""
ERROR_TITLE = "heading error against the reference"
ERROR_TIME_LABEL = ("unit time (h:mm:ss) — no measurement: <span style='background:#ffe9a8'>&nbsp;alignment&nbsp;"
                    "</span> <span style='background:#d5dbde'>&nbsp;table moving&nbsp;</span>")
"""The heading-error plot's time axis names the shading too: a key in the title was cut off at 1024 px."""


def phase_of(rows: np.ndarray) -> np.ndarray:
    """Per attitude row: "alignment" (the unit not operational), "motion" (the table moving) or ""."""
    kinds = np.full(len(rows), "", dtype=object)
    kinds[rows[:, 7] > 0] = "motion"
    kinds[rows[:, 4] != Stage.OPERATIONAL] = "alignment"
    return kinds


class LivePanel(QWidget):
    def __init__(self, feed: LiveFeed, station: Callable[[], StationView | None] = lambda: None,
                 parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.feed = feed
        self.station = station
        """() -> the station in use now (its table angles are shown), or None."""
        pg.setConfigOptions(antialias=False, background="w", foreground="k")
        layout = QVBoxLayout(self)
        layout.addLayout(self._make_readouts())
        self._make_plots(layout)
        self.errors = _Ring(2)
        self.raw = _Ring(7)
        self.clock = _Clock()
        self.raw_clock = _Clock()
        self.ticks = 0
        self.samples_drawn = 0
        self._last_raw = self._last_attitude = 0.0
        self.raw_note = ""
        self.phases: list[list] = []
        """[kind, start, end, region] of each shaded stretch of the heading-error plot, oldest first."""
        self._open_kind = ""
        """The kind of the stretch the last attitude row was in ("" none)."""
        self.timer = QTimer(self)
        self.timer.setTimerType(Qt.TimerType.PreciseTimer)
        self.timer.timeout.connect(self.tick)
        self.timer.start(1000 // PLOT_HZ)

    def _make_readouts(self) -> QGridLayout:
        readouts = QGridLayout()
        self.readouts: dict[str, QLabel] = {}
        for column, key in enumerate(("heading", "pitch", "roll", "stage")):
            caption, value = _readout(("unit " if key != "stage" else "") + key + (" (deg)" if key != "stage" else ""),
                                      14 if key == "stage" else 18)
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
        return readouts

    def _make_plots(self, layout: QVBoxLayout) -> None:
        """The heading error with its limit lines and phase shading; raw gyro and specific force (keys above)."""
        self.error_plot = _time_plot(ERROR_TITLE, "heading error (deg)")
        self.error_plot.setLabel("bottom", ERROR_TIME_LABEL)
        self.error_curve = self.error_plot.plot(pen=pg.mkPen("#1f77b4", width=1))
        self.limit_lines = [pg.InfiniteLine(angle=0, pen=pg.mkPen("#d62728", width=1, style=Qt.PenStyle.DashLine))
                            for _ in range(2)]
        for line in self.limit_lines:
            self.error_plot.addItem(line)
        self.gyro_plot = _time_plot(legend_title(GYRO_TITLE), "rate (deg/s)")
        self.accel_plot = _time_plot(legend_title(ACCEL_TITLE), "specific force (m/s²)")
        self.gyro_curves = [self.gyro_plot.plot(pen=pg.mkPen(c, width=1), name=n) for n, c in zip("xyz", AXIS_COLOURS)]
        self.accel_curves = [self.accel_plot.plot(pen=pg.mkPen(c, width=1), name=n)
                             for n, c in zip("xyz", AXIS_COLOURS)]
        self.no_raw = QLabel("")
        self.no_raw.setObjectName("no-raw-data")
        self.no_raw.setAlignment(Qt.AlignmentFlag.AlignCenter)
        self.no_raw.setStyleSheet("QLabel { color: #555555; font-style: italic; }")
        self.no_raw.hide()
        self.set_limit(0.34)
        layout.addWidget(self.error_plot, 3)
        self.raw_plots = QWidget()  # side by side: stacked, each was too short for more than one y tick
        raw = QHBoxLayout(self.raw_plots)
        raw.setContentsMargins(0, 0, 0, 0)
        raw.addWidget(self.gyro_plot)
        raw.addWidget(self.accel_plot)
        layout.addWidget(self.raw_plots, 2)
        layout.addWidget(self.no_raw)

    def set_limit(self, limit_deg: float) -> None:
        """The limit lines at ± the procedure's heading-error limit."""
        self.limit_deg = limit_deg
        self.limit_lines[0].setValue(limit_deg)
        self.limit_lines[1].setValue(-limit_deg)
        self.error_plot.setYRange(-3 * limit_deg, 3 * limit_deg)

    def clear(self) -> None:
        """Forget the traces (the operator's "Clear plots")."""
        self.errors.clear()
        self._clear_raw()
        self.error_curve.setData([], [])
        for phase in self.phases:
            self.error_plot.removeItem(phase[3])
        self.phases.clear()
        self._open_kind = ""

    def _clear_raw(self) -> None:
        self.raw.clear()
        for curve in (*self.gyro_curves, *self.accel_curves):
            curve.setData([], [])

    def tick(self) -> None:
        """One redraw: drain what arrived, update readouts and curves (GUI thread, 100 Hz)."""
        self.ticks += 1
        attitude, raw = self.feed.drain()
        now = time.monotonic()
        if len(attitude):
            self._last_attitude = now
            self._show_attitude(attitude[-1])
            self._plot_attitude(attitude[-WINDOW:])
            self.samples_drawn += len(attitude)
        if len(raw):
            self._last_raw = now
        self._note_raw(now)
        if self.ticks % 20 == 0:
            self._show_table()
        if len(raw):
            self._plot_raw(raw[-WINDOW:].copy())
            self.samples_drawn += len(raw)

    def _plot_attitude(self, recent: np.ndarray) -> None:
        times = self.clock(recent[:, 0])
        self.errors.extend(np.column_stack((times, np.where(recent[:, 4] >= Stage.FINE_ALIGNMENT, recent[:, 6],
                                                            np.nan))))
        view = self.errors.view()
        self.error_curve.setData(view[:, 0], view[:, 1], connect="finite", skipFiniteCheck=True)
        self._shade(times, phase_of(recent))

    def _shade(self, times: np.ndarray, kinds: np.ndarray) -> None:
        """Extend or open the shaded stretches (alignment, motion); drop those scrolled out of the kept window."""
        starts = [0, *(np.flatnonzero(kinds[1:] != kinds[:-1]) + 1).tolist()]
        for begin, end in zip(starts, [*starts[1:], len(kinds)]):
            kind, first, last = kinds[begin], float(times[begin]), float(times[end - 1])
            if kind and kind == self._open_kind:
                self.phases[-1][2] = last
            elif kind:
                region = pg.LinearRegionItem((first, last), movable=False, brush=PHASE_BRUSH[kind],
                                             pen=pg.mkPen(None))
                region.setZValue(-10)
                self.error_plot.addItem(region)
                self.phases.append([kind, first, last, region])
            self._open_kind = kind
        oldest = self.errors.view()[0, 0] if self.errors.count else -math.inf
        while self.phases and self.phases[0][2] < oldest:
            self.error_plot.removeItem(self.phases.pop(0)[3])
        if self.phases and self._open_kind:
            self.phases[-1][3].setRegion(self.phases[-1][1:3])

    def _plot_raw(self, raw: np.ndarray) -> None:
        raw[:, 0] = self.raw_clock(raw[:, 0])
        self.raw.extend(raw)
        view = self.raw.view()
        for k, curve in enumerate(self.gyro_curves):
            curve.setData(view[:, 0], view[:, 1 + k], skipFiniteCheck=True)
        for k, curve in enumerate(self.accel_curves):
            curve.setData(view[:, 0], view[:, 4 + k], skipFiniteCheck=True)

    def _show_attitude(self, row: np.ndarray) -> None:
        """One attitude row (``ATTITUDE_COLUMNS``): "–" where the unit's value means nothing yet (the heading
        before fine alignment, every angle in standby or fault)."""
        _, heading, pitch, roll, stage = row[:5].tolist()
        stage = int(stage)
        levelled = stage in (Stage.COARSE_ALIGNMENT, Stage.FINE_ALIGNMENT, Stage.OPERATIONAL)
        aligned = stage in (Stage.FINE_ALIGNMENT, Stage.OPERATIONAL)
        self.readouts["heading"].setText(degrees_text(heading, wrap=True) if aligned else "–")
        self.readouts["pitch"].setText(f"{pitch:+.3f}" if levelled else "–")
        self.readouts["roll"].setText(f"{roll:+.3f}" if levelled else "–")
        self.readouts["stage"].setText(stage_name(stage))

    def _note_raw(self, now: float) -> None:
        """While attitude keeps coming without raw data (a procedure that does not ask for it), the raw plots give
        way to a line that says so, and their old traces (on another stretch of time) are dropped."""
        quiet = now - self._last_attitude < RAW_QUIET_S and now - self._last_raw > RAW_QUIET_S
        note = "raw data: none now (the procedure does not ask the unit for it)" if quiet else ""
        if note != self.raw_note:
            self.raw_note = note
            self.no_raw.setText(note)
            self.no_raw.setVisible(quiet)
            self.raw_plots.setVisible(not quiet)
            if quiet:
                self._clear_raw()

    def _show_table(self) -> None:
        view = self.station()
        for name in AXIS_NAMES:
            axis = view.reading.axes.get(name) if view is not None else None
            self.readouts[f"table-{name}"].setText("–" if axis is None else angle_text(name, axis.angle))
