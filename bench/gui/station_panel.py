"""The station: which file, the CAN bus, each axis (state, angle, faults), the unit; jog and homing.

The panel shows a :class:`StationView` on a 5-Hz timer: the idle station's drivers' cached state, or
the view a campaign's process last sent; taking one never waits on the bus. Jog and homing
are confirmed by the operator and then queued to the station thread; a target outside the soft
limits is refused before anything is asked.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from PyQt6.QtCore import QTimer, pyqtSignal
from PyQt6.QtWidgets import (
    QDoubleSpinBox, QGridLayout, QGroupBox, QHBoxLayout, QLabel, QMessageBox, QPushButton, QVBoxLayout, QWidget,
)

from bench.checked_toml import ConfigError
from bench.gui.live_feed import LiveFeed
from bench.gui.station import StationConnection
from bench.gui.station_view import StationView
from bench.sgunit.messages import Stage, StatusFlags
from bench.station import AXIS_NAMES
from bench.turntable.limits import check_position

POLL_MS = 200


def ask(parent: QWidget, text: str) -> bool:
    """The operator's confirmation (a modal question)."""
    answer = QMessageBox.question(parent, "Confirm", text)
    return answer == QMessageBox.StandardButton.Yes


def stage_name(stage: int) -> str:
    try:
        return Stage(stage).name.replace("_", " ").lower()
    except ValueError:
        return f"stage {stage}"


def flags_text(flags: int) -> str:
    names = [f.name.lower().replace("_", " ") for f in StatusFlags if f & flags]
    return ", ".join(names) or "none"


TABLE_CLEAR = "Is the table clear (nobody and nothing within its reach) and the unit mounted?"


def degrees_text(value: float, decimals: int = 3, wrap: bool = False) -> str:
    """An angle in degrees as shown: rounded first, then (``wrap``) put in [0, 360), so that 359.99995 reads
    "0.000", never "360.000"; no "-0.000"."""
    value = round(value, decimals)
    if wrap:
        value = round(value % 360.0, decimals) % 360.0
    return f"{0.0 if abs(value) < 0.5 * 10 ** -decimals else value:.{decimals}f}"


def angle_text(name: str, radians: float, decimals: int = 3) -> str:
    """A table angle as every tab shows it: the outer axis in [0, 360) (the heading convention), the others
    signed."""
    return degrees_text(math.degrees(radians), decimals, wrap=name == AXIS_NAMES[0])


def power_text(state: str) -> str:
    return state.replace("_", " ").lower()


class StationPanel(QWidget):
    confirmed = pyqtSignal(str, bool)
    """(question, answer) of every confirmation the operator was asked: the window records each."""
    enable_requested = pyqtSignal()
    """The operator confirmed that the drives may be enabled again after a quick stop or a fault."""

    def __init__(self, connection: StationConnection, feed: LiveFeed, source: Callable[[], StationView | None],
                 parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.connection = connection
        self.feed = feed
        self.source = source
        """() -> the station now in use (the idle one or the running campaign's), or None."""
        self.confirm: Callable[[str], bool] = lambda text: ask(self, text)
        self.unavailable: str | None = None
        """Why the last open failed (None once the station opened)."""
        self.held: str | None = None
        """Why the table was quick-stopped (an abort, a fault): its drives stay disabled until the operator
        enables them (``enable_button``); None otherwise."""
        self.identity_text = "–"
        self.campaign_running = False
        layout = QVBoxLayout(self)
        layout.addLayout(self._make_connection())
        layout.addWidget(self._make_axes())
        layout.addWidget(self._make_unit())
        layout.addStretch(1)
        self.home_button.clicked.connect(self.home)
        self.reset_button.clicked.connect(self.reset)
        self.enable_button.clicked.connect(self.request_enable)
        connection.busy.connect(self.activity.setText)
        connection.opened.connect(self._opened)
        connection.unavailable.connect(self._unavailable)
        self.timer = QTimer(self)
        self.timer.timeout.connect(self.refresh)
        self.timer.start(POLL_MS)
        self._enable_commands()

    def _make_connection(self) -> QGridLayout:
        """The station file, the bus, Connect / Disconnect, the connection state and the quick-stop hold."""
        self.station_file = QLabel("–")
        self.station_file.setObjectName("station-file")
        self.connect_button = QPushButton("Connect")
        self.disconnect_button = QPushButton("Disconnect")
        self.activity = QLabel("")
        self.link = QLabel("")
        self.link.setObjectName("link-state")
        """Connected or not, shown in the window's status bar (and here): the one place the operator looks."""
        self.link_here = QLabel("")
        self.link_here.setObjectName("link-state-panel")
        self.link_here.setWordWrap(True)
        self.bus = QLabel("closed")
        self.bus.setObjectName("can-bus")
        self.bus.setWordWrap(True)
        self.hold = QLabel("")
        self.hold.setObjectName("quick-stop-hold")
        self.hold.setWordWrap(True)
        self.hold.setStyleSheet("QLabel { background: #b71c1c; color: white; font-weight: bold; padding: 6px; }")
        self.enable_button = QPushButton("Enable drives…")
        self.enable_button.setObjectName("enable-drives")
        self.enable_button.setToolTip("after a quick stop: open the station again, which enables the drives "
                                      "(asks for confirmation first)")
        top = QGridLayout()
        top.addWidget(QLabel("station file"), 0, 0)
        top.addWidget(self.station_file, 0, 1, 1, 3)
        top.addWidget(QLabel("CAN bus"), 1, 0)
        top.addWidget(self.bus, 1, 1, 1, 3)
        top.addWidget(self.connect_button, 2, 0)
        top.addWidget(self.disconnect_button, 2, 1)
        top.addWidget(self.activity, 2, 2, 1, 2)
        top.addWidget(self.link_here, 3, 0, 1, 4)
        hold_row = QHBoxLayout()
        hold_row.addWidget(self.hold, 1)
        hold_row.addWidget(self.enable_button)
        top.addLayout(hold_row, 4, 0, 1, 4)
        top.setColumnStretch(3, 1)
        return top

    def _make_axes(self) -> QGroupBox:
        """Each axis's state, angle, rate and fault; jog per axis; homing and reset."""
        axes_box = QGroupBox("Turntable")
        grid = QGridLayout(axes_box)
        for column, title in enumerate(("axis", "state", "angle (deg)", "rate (deg/s)", "fault", "jog step (deg)")):
            grid.addWidget(QLabel(f"<b>{title}</b>"), 0, column)
        self.axis_labels: dict[str, dict[str, QLabel]] = {}
        self.jog_steps: dict[str, QDoubleSpinBox] = {}
        self.jog_buttons: list[QPushButton] = []
        for row, name in enumerate(AXIS_NAMES, start=1):
            labels = {key: QLabel("–") for key in ("state", "angle", "rate", "fault")}
            for column, (key, label) in enumerate(labels.items(), start=1):
                label.setObjectName(f"{name}-{key}")
                grid.addWidget(label, row, column)
            labels["fault"].setWordWrap(True)
            self.axis_labels[name] = labels
            grid.addWidget(QLabel(name), row, 0)
            step = QDoubleSpinBox()
            step.setRange(0.001, 360.0)
            step.setDecimals(3)
            step.setValue(10.0)
            self.jog_steps[name] = step
            grid.addWidget(step, row, 5)
            for column, sign in ((6, -1), (7, +1)):
                button = QPushButton("−" if sign < 0 else "+")
                button.setObjectName(f"jog-{name}-{'minus' if sign < 0 else 'plus'}")
                button.clicked.connect(lambda _=False, n=name, s=sign: self.jog(n, s * self.jog_steps[n].value()))
                self.jog_buttons.append(button)
                grid.addWidget(button, row, column)
        grid.setColumnStretch(4, 1)
        self.home_button = QPushButton("Home all axes")
        self.reset_button = QPushButton("Reset / enable")
        grid.addWidget(self.home_button, len(AXIS_NAMES) + 1, 0, 1, 2)
        grid.addWidget(self.reset_button, len(AXIS_NAMES) + 1, 2, 1, 2)
        return axes_box

    def _make_unit(self) -> QGroupBox:
        unit_box = QGroupBox("Unit")
        unit_grid = QGridLayout(unit_box)
        self.unit_labels = {}
        for row, key in enumerate(("identity", "stage", "status", "frames", "errors")):
            label = QLabel("–")
            label.setObjectName(f"unit-{key}")
            label.setWordWrap(True)
            self.unit_labels[key] = label
            unit_grid.addWidget(QLabel(key), row, 0)
            unit_grid.addWidget(label, row, 1)
        unit_grid.setColumnStretch(1, 1)
        return unit_box

    # --- commands ------------------------------------------------------------------------------------
    def jog(self, axis: str, delta_deg: float) -> bool:
        table = self.connection.table
        if table is None or self.campaign_running:
            self.connection.error.emit("jog: the idle station is not open" if table is None
                                       else "jog: a campaign is running")
            return False
        current = table.axes[axis].angle()
        try:
            check_position(table.axes[axis].config, current + math.radians(delta_deg))
        except ConfigError as exc:
            self.connection.error.emit(str(exc))
            return False
        target = math.degrees(current) + delta_deg
        if not self.ask_recorded(f"Move the {axis} axis by {delta_deg:+g} deg, to {target:.3f} deg? {TABLE_CLEAR}"):
            return False
        try:
            self.connection.jog(axis, delta_deg)
        except ConfigError as exc:
            self.connection.error.emit(str(exc))
            return False
        return True

    def home(self) -> bool:
        if not self.connection.is_open or self.campaign_running:
            self.connection.error.emit("homing: the idle station is not open")
            return False
        if not self.ask_recorded("Home all three axes (each drive's homing method from the station file)? "
                                 + TABLE_CLEAR):
            return False
        self.connection.home()
        return True

    def ask_recorded(self, question: str) -> bool:
        """The operator's answer to ``question``, announced (``confirmed``) so that it is recorded."""
        answer = bool(self.confirm(question))
        self.confirmed.emit(question, answer)
        return answer

    def reset(self) -> None:
        if self.connection.is_open and not self.campaign_running:
            self.connection.reset()

    def request_enable(self) -> bool:
        """After a quick stop: the operator confirms (recorded), then the window opens the station again."""
        if self.held is None or self.campaign_running:
            return False
        if not self.ask_recorded(f"The table was quick-stopped ({self.held}); its drives are disabled. Open the "
                                 f"station again and ENABLE THE DRIVES? {TABLE_CLEAR}"):
            return False
        self.set_held(None)
        self.enable_requested.emit()
        return True

    def set_held(self, cause: str | None) -> None:
        """The table quick-stopped for ``cause``: shown per axis, Connect replaced by Enable drives (None: no hold)."""
        self.held = cause
        self.hold.setText(f"QUICK-STOPPED: {cause} — the drives stay disabled until Enable drives…"
                          if cause else "")
        self._enable_commands()

    def set_campaign_running(self, running: bool) -> None:
        self.campaign_running = running
        self._enable_commands()

    def _enable_commands(self) -> None:
        idle = self.connection.is_open and not self.campaign_running
        for button in (*self.jog_buttons, self.home_button, self.reset_button):
            button.setEnabled(idle)
        held = self.held is not None and not self.campaign_running
        self.connect_button.setEnabled(not self.campaign_running and not self.connection.is_open and not held)
        self.disconnect_button.setEnabled(idle)
        self.hold.setVisible(held)
        self.enable_button.setVisible(held)
        self.enable_button.setEnabled(held)
        self._show_link()

    def _show_link(self) -> None:
        if self.campaign_running:
            text, colour = "● station in use by the campaign", "#1f5fbf"
        elif self.connection.is_open:
            serial = getattr(self.connection.identity, "serial_number", "?")
            text, colour = f"● connected — {self.connection.station_path} — unit {serial}", "#2e7d32"
        elif self.held is not None:
            text, colour = f"✖ quick-stopped, drives disabled: {self.held}", "#b71c1c"
        elif self.unavailable:
            text, colour = f"✖ not connected: {self.unavailable}", "#c62828"
        else:
            text, colour = "○ not connected — press Connect on the Station tab", "#c62828"
        # the status bar's label stays short (the whole text is on the Station tab and in its tooltip)
        short = text if len(text) <= 90 else text[:87] + "…"
        if text != self.link_here.text():
            self.link_here.setText(text)
            self.link.setText(short)
            for label in (self.link, self.link_here):
                label.setStyleSheet(f"QLabel {{ color: {colour}; font-weight: bold; }}")
            self.link.setToolTip(text)

    def _unavailable(self, text: str) -> None:
        self.unavailable = text
        self._enable_commands()

    def _opened(self, table: Any, unit: Any, identity: Any) -> None:
        if table is not None:
            self.unavailable = None
        self.identity_text = (f"{identity.serial_number} — {identity.model}, firmware {identity.firmware}, "
                              f"calibration v{identity.calibration_version}, {identity.sample_rate_hz:g} Hz")
        self._enable_commands()

    def set_identity(self, identity: Any) -> None:
        self._opened(None, None, identity)

    # --- the 5-Hz view ------------------------------------------------------------------------------
    def refresh(self) -> None:
        self._enable_commands()
        view = self.source()
        if view is None:
            self.bus.setText("closed")
            for labels in self.axis_labels.values():
                for label in labels.values():
                    label.setText("–")
            for label in self.unit_labels.values():
                label.setText("–")
            return
        fault = view.fault or "no fault"
        self.bus.setText(f"{view.can} — SYNC cycle {view.sync_cycles}, "
                         f"station time {view.station_time_s:.1f} s — {fault}")
        held = self.held if not self.campaign_running else None
        for name, axis in view.reading.axes.items():
            labels = self.axis_labels[name]
            state = power_text(axis.state)
            labels["state"].setText(f"quick-stopped — {state}" if held else state)
            labels["angle"].setText(angle_text(name, axis.angle))
            labels["rate"].setText(f"{math.degrees(axis.rate):.3f}")
            drive_fault = "FAULT" if axis.statusword & 0x0008 else "–"
            labels["fault"].setText(view.fault if view.fault_axis == name else held or drive_fault)
        self._show_unit(view)

    def _show_unit(self, view: StationView) -> None:
        self.unit_labels["identity"].setText(self.identity_text)
        latest = self.feed.latest
        self.unit_labels["stage"].setText(stage_name(latest.stage) if latest else "no output yet")
        self.unit_labels["status"].setText(flags_text(latest.flags) if latest else "–")
        stats = view.unit_stats
        self.unit_labels["frames"].setText(f"{stats.frames} frames, {stats.bytes_received} bytes")
        self.unit_labels["errors"].setText(f"{stats.crc_errors} CRC errors, {stats.resyncs} resyncs, "
                                           f"{stats.frames_lost} frames lost, {stats.unknown_frames} unknown")
