"""The campaign history, with verdicts; open or regenerate a record's report; the control chart of the selected
campaign's unit on its station, and every chart out of control at its latest campaign named above the table (the
check standards of the window's station first)."""

from __future__ import annotations

from pathlib import Path

from PyQt6.QtCore import Qt, QUrl, pyqtSignal
from PyQt6.QtGui import QColor, QDesktopServices
from PyQt6.QtWidgets import (
    QAbstractItemView, QHBoxLayout, QLabel, QPushButton, QSplitter, QTableWidget, QTableWidgetItem, QVBoxLayout,
    QWidget,
)

from bench.history.control_chart import station_alarms, unit_charts
from bench.history.display import figures_text, local_time
from bench.gui.campaign import render_in_thread
from bench.gui.control_chart_view import ALARM_STYLE, ControlChartView
from bench.history import Entry, History
from bench.records.record import REPORT_HTML, REPORT_PDF, SUMMARY
from bench.station import Station

VERDICT_COLOURS = {"PASS": "#c8f0c8", "FAIL": "#f5c0c0", "UNFINISHED": "#f0e0a0"}
COLUMNS = ("started (local time)", "unit", "procedure", "verdict", "key figures", "record")


class HistoryPanel(QWidget):
    report_ready = pyqtSignal(str)
    log = pyqtSignal(str, str)
    resume_requested = pyqtSignal(str)
    """The record directory of an unfinished campaign the operator wants to go on with."""

    def __init__(self, history: str | Path, watched: Station | None = None, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.history = history
        self.watched = watched
        """The station whose check standards ([control_chart]) head the alarms."""
        self.entries: list[Entry] = []
        self.table = QTableWidget(0, len(COLUMNS))
        self.table.setHorizontalHeaderLabels(COLUMNS)
        self.table.setSelectionBehavior(QAbstractItemView.SelectionBehavior.SelectRows)
        self.table.setSelectionMode(QAbstractItemView.SelectionMode.SingleSelection)
        self.table.setEditTriggers(QAbstractItemView.EditTrigger.NoEditTriggers)
        self.table.horizontalHeader().setStretchLastSection(True)
        self.table.setWordWrap(False)
        self.table.setTextElideMode(Qt.TextElideMode.ElideMiddle)  # a long record path keeps its end (the id)
        self.refresh_button = QPushButton("Refresh")
        self.open_button = QPushButton("Open report")
        self.regenerate_button = QPushButton("Regenerate report")
        self.resume_button = QPushButton("Resume selected")
        self.resume_button.setObjectName("resume-record")
        self.resume_button.setToolTip("go on with an UNFINISHED campaign in its own record (what it measured is "
                                      "kept; the same procedure, parameters and unit)")
        self.resume_button.setEnabled(False)
        self.resume_button.clicked.connect(self.request_resume)
        self.refresh_button.clicked.connect(self.refresh)
        self.open_button.clicked.connect(self.open_report)
        self.regenerate_button.clicked.connect(self.regenerate)
        self.opener = lambda path: QDesktopServices.openUrl(QUrl.fromLocalFile(str(path)))
        """How a report is shown (tests replace it)."""
        buttons = QHBoxLayout()
        for b in (self.refresh_button, self.open_button, self.regenerate_button, self.resume_button):
            buttons.addWidget(b)
        buttons.addStretch(1)
        self.alarms = QLabel("")
        self.alarms.setObjectName("history-alarms")
        self.alarms.setWordWrap(True)
        self.alarms.setStyleSheet(ALARM_STYLE)
        self.chart_view = ControlChartView()
        self.chart_view.log.connect(self.log)
        split = QSplitter(Qt.Orientation.Vertical)
        split.addWidget(self.table)
        split.addWidget(self.chart_view)
        layout = QVBoxLayout(self)
        layout.addWidget(self.alarms)
        layout.addWidget(split)
        layout.addLayout(buttons)
        self._renders: list[object] = []
        self.table.itemSelectionChanged.connect(self._selection_changed)
        self.refresh()

    def refresh(self) -> None:
        """Reload the history; the operator's selection stays on the same record (new rows come in at the top)
        and the buttons and the chart follow it."""
        try:
            store = History(self.history)
            entries = list(reversed(store.entries()))  # newest first
            alarms = self._alarms(store, entries)
        except Exception as exc:  # a locked or broken database is reported, not raised
            self.log.emit("error", f"history: {exc}")
            return
        chosen = self.selected()
        self.alarms.setText("\n".join(alarms))
        self.alarms.setVisible(bool(alarms))
        self.table.blockSignals(True)
        self.entries = entries
        self._fill()
        self.table.clearSelection()
        row = next((i for i, e in enumerate(entries) if chosen is not None and e.record_path == chosen.record_path),
                   None)
        if row is not None:
            self.table.selectRow(row)
        self.table.blockSignals(False)
        self._selection_changed()

    def _fill(self) -> None:
        self.table.setRowCount(len(self.entries))
        for row, e in enumerate(self.entries):
            figures = figures_text(e.key_figures)
            for column, text in enumerate((local_time(e.started), e.unit_serial, e.procedure, e.verdict, figures,
                                           e.record_path)):
                item = QTableWidgetItem(text)
                item.setToolTip(text if column != 4 else "\n".join(f"{k} = {v}" for k, v in e.key_figures.items()))
                if column == 3:
                    item.setBackground(QColor(VERDICT_COLOURS.get(e.verdict, "#ffffff")))
                self.table.setItem(row, column, item)
        self.table.resizeColumnsToContents()

    def _alarms(self, store: History, entries: list[Entry]) -> list[str]:
        """The watched station's check standards out of control first, then every other unit's chart that is."""
        lines, charted = [], set()
        if self.watched is not None:
            name, config = self.watched.name, self.watched.control_chart
            lines = [f"CHECK STANDARD of station {name}: {c.summary()}"
                     for c in station_alarms(store, station=name, config=config)]
            charted = {(name, serial) for serial in config.check_standards}
        pairs = sorted({(e.station, e.unit_serial) for e in entries} - charted)
        return lines + [c.summary() for station, unit in pairs for c in unit_charts(store, station=station, unit=unit)
                        if c.points[-1].out]

    def _selection_changed(self) -> None:
        entry = self.selected()
        self.resume_button.setEnabled(entry is not None and entry.verdict == "UNFINISHED")
        if entry is not None:
            self.chart_view.show_unit(History(self.history), entry.station, entry.unit_serial)

    def request_resume(self) -> None:
        entry = self.selected()
        if entry is None or entry.verdict != "UNFINISHED":
            self.log.emit("warning", "select an UNFINISHED campaign to resume")
            return
        self.resume_requested.emit(entry.record_path)

    def selected(self) -> Entry | None:
        rows = self.table.selectionModel().selectedRows()
        return self.entries[rows[0].row()] if rows else None

    def open_report(self) -> None:
        entry = self.selected()
        if entry is None:
            self.log.emit("warning", "select a campaign first")
            return
        directory = Path(entry.record_path)
        for name in (REPORT_PDF, REPORT_HTML):
            if (directory / name).exists():
                self.opener(directory / name)
                return
        self.log.emit("warning", f"{directory} has no report yet: press Regenerate report")

    def regenerate(self) -> None:
        entry = self.selected()
        if entry is None:
            self.log.emit("warning", "select a campaign first")
            return
        if not (Path(entry.record_path) / SUMMARY).exists():
            self.log.emit("warning", f"{entry.record_path}: unfinished campaign, no results to report")
            return
        self.log.emit("info", f"rendering the report of {entry.record_path} …")
        self._renders.append(render_in_thread(Path(entry.record_path), self.report_ready, self.log))
