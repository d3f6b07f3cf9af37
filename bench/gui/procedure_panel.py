"""Procedures: pick one, fill its form, enter the unit's serial number, run it and watch it.

Start, pause / resume, a safe stop (the step in progress finishes, clean-up runs, no quick stop)
and a separate abort (quick stop now). Progress with time remaining, each step's status, a
PASS/FAIL lamp per measurement and, at the end, a banner with the verdict and its decision rule.
The panel only shows the engine's events; the window runs the campaign.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from PyQt6.QtCore import Qt, QUrl, pyqtSignal
from PyQt6.QtGui import QColor, QDesktopServices, QFont
from PyQt6.QtWidgets import (
    QComboBox, QFormLayout, QHBoxLayout, QLabel, QLineEdit, QListWidget, QListWidgetItem, QProgressBar, QPushButton,
    QScrollArea, QSizePolicy, QVBoxLayout, QWidget,
)

from bench.campaign.runner import CampaignOutcome
from bench.engine.procedure import PROCEDURES, known, load_procedure
from bench.config import ConfigError
from bench.engine.events import Event, Measurement, Progress, State, StateChanged, StepFinished, StepStarted
from bench.gui.form import ParameterForm

LIVE = (State.RUNNING, State.PAUSING, State.PAUSED, State.STOPPING, State.ABORTING)
LAMP = {"PASS": "#2e9d2e", "FAIL": "#c62828", "UNFINISHED": "#c79100", "INFO": "#607d8b"}
COMBINATION = "The campaign passes only when every judged measurement passes."


def decision_text(measured: list[Measurement]) -> str:
    """Each judged measurement with the decision rule it was decided under (its own, from its event)."""
    judged = [m for m in measured if m.verdict in ("PASS", "FAIL")]
    lines = [f"{m.name} {m.value:.4g} {m.unit} {limit_text(m)}: {m.verdict}. Decision rule: {m.rule or 'not stated'}."
             for m in judged]
    return " ".join([COMBINATION, *lines] if lines else [COMBINATION, "No judged measurement."])


def procedure_names(folder: Path = PROCEDURES) -> list[str]:
    return known(folder)


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def limit_text(m: Measurement) -> str:
    if m.low is not None and m.high is not None:
        return f"{m.low:g} ≤ x ≤ {m.high:g} {m.unit}"
    if m.high is not None:
        return f"≤ {m.high:g} {m.unit}"
    if m.low is not None:
        return f"≥ {m.low:g} {m.unit}"
    return "no limit"


class ProcedurePanel(QWidget):
    start_requested = pyqtSignal(str, list, str)
    """(procedure, NAME=VALUE assignments, unit serial number), once the form is valid."""

    def __init__(self, default: str = "run_to_run", parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.module: Any = None
        self.form: ParameterForm | None = None
        self.picker = QComboBox()
        self.picker.addItems(procedure_names())
        self.doc = QLabel("")
        self.doc.setWordWrap(True)
        self.form_area = QScrollArea()
        self.form_area.setWidgetResizable(True)
        self.form_area.setMinimumHeight(80)
        self.serial = QLineEdit()
        self.serial.setObjectName("unit-serial")
        self.serial.setPlaceholderText("required: the serial number on the unit's label")
        self.operator = QLineEdit()
        self.operator.setObjectName("operator")
        self.operator.setPlaceholderText("who runs the campaign (recorded; without it the report cannot be signed)")
        self.message = QLabel("")
        self.message.setObjectName("procedure-message")
        self.message.setWordWrap(True)
        self.message.setStyleSheet("color: #b00000;")

        self.start_button = QPushButton("Start")
        self.pause_button = QPushButton("Pause")
        self.resume_button = QPushButton("Resume")
        self.stop_button = QPushButton("Safe stop")
        self.stop_button.setToolTip("finish the current step, run the clean-up; no quick stop")
        self.abort_button = QPushButton("ABORT")
        self.abort_button.setToolTip("quick stop of the table now, then clean-up; the record is kept")
        self.abort_button.setStyleSheet("QPushButton { background: #c62828; color: white; font-weight: bold; } "
                                        "QPushButton:disabled { background: #e8c4c4; color: #f8f0f0; }")
        buttons = QHBoxLayout()
        for b in (self.start_button, self.pause_button, self.resume_button, self.stop_button, self.abort_button):
            buttons.addWidget(b)

        self.state = QLabel("idle")
        self.state.setObjectName("campaign-state")
        self.progress = QProgressBar()
        self.remaining = QLabel("")
        self.steps = QListWidget()
        self.steps.setObjectName("steps")
        self.steps.setMinimumHeight(60)  # the lists scroll; the verdict and messages below them must not shrink
        self.measurements = QListWidget()
        self.measurements.setObjectName("measurements")
        self.measurements.setMinimumHeight(40)
        self.banner = QLabel("")
        self.banner.setObjectName("banner")
        # one line, never wrapped: a wrapped label in this crowded column was squeezed to half a line
        font = QFont()
        font.setPointSize(13)
        font.setBold(True)
        self.banner.setFont(font)
        self.banner.setMinimumHeight(self.banner.fontMetrics().height() + 20)  # the text and its 8-px padding
        self.message.setSizePolicy(QSizePolicy.Policy.Preferred, QSizePolicy.Policy.Minimum)
        self.rule = QLabel("")
        self.rule.setObjectName("decision-rule")
        self.rule.setWordWrap(True)
        self.rule.setAlignment(Qt.AlignmentFlag.AlignTop | Qt.AlignmentFlag.AlignLeft)
        self.rule_area = QScrollArea()  # a fixed room that scrolls: the rule is read whole, never cut
        self.rule_area.setWidgetResizable(True)
        self.rule_area.setWidget(self.rule)
        self.rule_area.setFixedHeight(4 * self.rule.fontMetrics().lineSpacing() + 8)
        self.rule_area.setFrameShape(QScrollArea.Shape.NoFrame)
        self.report_button = QPushButton("Open report")
        self.report_button.setObjectName("open-report")
        self.report_button.setEnabled(False)
        self.report_button.clicked.connect(self.open_report)
        self.record_path = QLineEdit("")  # read-only: a long path scrolls and copies, never clipped or wrapped
        self.record_path.setObjectName("record-path")
        self.record_path.setReadOnly(True)
        self.record_path.setFrame(False)
        self.record_path.setStyleSheet("QLineEdit { font-family: monospace; background: transparent; }")
        self.report: Path | None = None
        self.opener = lambda path: QDesktopServices.openUrl(QUrl.fromLocalFile(str(path)))
        """How a report is shown (tests replace it)."""

        top = QFormLayout()
        top.addRow("procedure", self.picker)
        layout = QVBoxLayout(self)
        layout.addLayout(top)
        layout.addWidget(self.doc)
        layout.addWidget(self.form_area, 2)
        serial_row = QFormLayout()
        serial_row.addRow("unit serial number", self.serial)
        serial_row.addRow("operator", self.operator)
        layout.addLayout(serial_row)
        layout.addWidget(self.message)
        layout.addLayout(buttons)
        layout.addWidget(self.state)
        layout.addWidget(self.progress)
        layout.addWidget(self.remaining)
        layout.addWidget(QLabel("steps"))
        layout.addWidget(self.steps, 2)
        layout.addWidget(QLabel("measurements"))
        layout.addWidget(self.measurements, 1)
        verdict_row = QHBoxLayout()
        verdict_row.addWidget(self.banner, 1)
        verdict_row.addWidget(self.report_button)
        layout.addLayout(verdict_row)
        layout.addWidget(self.record_path)
        layout.addWidget(self.rule_area)

        self.picker.currentTextChanged.connect(self.pick)
        self.start_button.clicked.connect(self.request_start)
        self.unavailable: str | None = None
        """Why the station cannot open (Start is disabled meanwhile), or None."""
        self.verdicts: dict[str, str] = {}
        self._measured: list[Measurement] = []
        self._step_items: dict[int, QListWidgetItem] = {}
        self.set_live(None)
        if default in procedure_names():
            self.picker.setCurrentText(default)
        self.pick(self.picker.currentText())

    # --- choosing and starting ----------------------------------------------------------------------
    def pick(self, name: str) -> None:
        self.module, self.form = None, None
        try:
            module = load_procedure(name)
        except ConfigError as exc:
            self._refuse(str(exc))
            self.form_area.setWidget(QLabel(""))
            return
        except Exception as exc:  # a procedure script being edited may not even import
            self._refuse(f"procedures/{name}.py cannot be loaded: {type(exc).__name__}: {exc}")
            self.form_area.setWidget(QLabel(""))
            return
        self.module = module
        self.doc.setText((module.__doc__ or "").strip().split("\n\n")[0])
        self.form = ParameterForm(module.PARAMETERS)
        self.form_area.setWidget(self.form)
        self.message.setText("")

    def request_start(self) -> bool:
        """Check the form and the serial number; emit start_requested. False (with the reason shown) if not."""
        if self.unavailable:
            return self._refuse(f"the station is not available: {self.unavailable}")
        if self.form is None:
            return self._refuse(self.message.text() or "pick a procedure")
        if self.form.validate() is None:
            return self._refuse(self.form.error.text())
        serial = self.serial.text().strip()
        if not serial:
            return self._refuse("unit serial number: required before start (as on the unit's label)")
        self.message.setText("")
        self.reset_view()
        self.start_requested.emit(self.picker.currentText(), self.form.assignments(), serial)
        return True

    def parameters(self) -> dict[str, Any]:
        return self.form.validate() if self.form is not None else {}

    def _refuse(self, text: str) -> bool:
        self.message.setText(text)
        return False

    def reset_view(self) -> None:
        self.steps.clear()
        self.measurements.clear()
        self._step_items.clear()
        self._measured.clear()
        self.verdicts.clear()
        self.banner.setText("")
        self.rule.setText("")
        self.banner.setProperty("verdict", None)
        self.banner.setStyleSheet("")
        self.record_path.setText("")
        self.set_report(None)
        self.progress.setValue(0)
        self.remaining.setText("")
        self.state.setText("opening the station …")

    def set_live(self, state: State | None) -> None:
        """Enable the buttons that make sense in ``state`` (None: no campaign)."""
        idle = state is None
        self._live_state = state
        self.start_button.setEnabled(idle and not self.unavailable)
        self.picker.setEnabled(idle)
        self.form_area.setEnabled(idle)
        self.serial.setEnabled(idle)
        self.pause_button.setEnabled(state is State.RUNNING)
        self.resume_button.setEnabled(state in (State.PAUSING, State.PAUSED))
        self.stop_button.setEnabled(state in (State.RUNNING, State.PAUSING, State.PAUSED))
        self.abort_button.setEnabled(state in (State.RUNNING, State.PAUSING, State.PAUSED, State.STOPPING))

    def set_station_unavailable(self, text: str | None) -> None:
        """The station cannot open (``text`` says why): Start is disabled until it opens again."""
        self.unavailable = text
        if self._live_state is None:
            self.set_live(None)
            if text:
                self.state.setText("station not available — Start disabled until Connect succeeds")
            elif self.state.text().startswith("station not available"):
                self.state.setText("idle")

    def set_starting(self) -> None:
        """While the campaign's station opens: no engine yet, so nothing to press."""
        for widget in (self.start_button, self.picker, self.form_area, self.serial, self.pause_button,
                       self.resume_button, self.stop_button, self.abort_button):
            widget.setEnabled(False)

    # --- the engine's events ------------------------------------------------------------------------
    def on_event(self, event: Event) -> None:
        if isinstance(event, StateChanged):
            self.state.setText(event.state.value + (f": {event.detail}" if event.detail else ""))
            self.set_live(event.state if event.state in LIVE else None)
            if event.state is State.FAILED:
                self._mark_open_steps("✖ ")
        elif isinstance(event, StepStarted):
            item = QListWidgetItem(f"▶ {event.name}")
            self._step_items[event.index] = item
            self.steps.addItem(item)
            self.steps.scrollToItem(item)
        elif isinstance(event, StepFinished):
            item = self._step_items.get(event.index)
            if item is not None:
                item.setText(f"✔ {event.name}")
        elif isinstance(event, Progress):
            self.progress.setMaximum(max(event.total, 1))
            self.progress.setValue(event.done)
            self.progress.setFormat(f"{event.done}/{event.total} steps")
            if event.wall_seconds_left is not None:
                self.remaining.setText(f"about {_duration(event.wall_seconds_left)} left "
                                       f"({_duration(event.unit_seconds_left)} of unit time)")
        elif isinstance(event, Measurement):
            self._measured.append(event)
            self.verdicts[event.name] = event.verdict
            item = QListWidgetItem(f"{event.verdict}   {event.name} = {event.value:.4g} {event.unit}   "
                                   f"(limit {limit_text(event)})")
            item.setBackground(QColor(LAMP[event.verdict]))
            item.setForeground(QColor("white"))
            self.measurements.addItem(item)

    def _mark_open_steps(self, mark: str) -> None:
        for item in self._step_items.values():
            if item.text().startswith("▶"):
                item.setText(mark + item.text()[2:])

    def show_outcome(self, outcome: CampaignOutcome) -> None:
        self.set_live(None)
        if outcome.results is None:
            verdict = "UNFINISHED"
            self.banner.setText("UNFINISHED")
            self.rule.setText(f"No verdict: the campaign did not finish ({outcome.detail}). The record is kept: "
                              "resume it from the History tab (Resume selected) or with `bench run --resume`.")
        else:
            verdict = outcome.results["verdict"]
            self.banner.setText(f"{verdict} — {outcome.results['procedure']}")
            self.rule.setText(f"{outcome.results['procedure']} on unit {outcome.results['unit_serial']}: "
                              f"{decision_text(self._measured)}")
        self.record_path.setText(f"record: {outcome.directory}")
        self.set_report(next((outcome.directory / n for n in ("report.pdf", "report.html")
                              if (outcome.directory / n).exists()), None))
        self.banner.setProperty("verdict", verdict)
        self.banner.setStyleSheet(f"QLabel {{ background: {LAMP[verdict]}; color: white; padding: 8px; }}")

    def set_report(self, path: Path | None) -> None:
        """The report beside the verdict: enabled once it exists (it is rendered after the end)."""
        self.report = Path(path) if path else None
        self.report_button.setEnabled(self.report is not None)
        self.report_button.setToolTip(str(self.report) if self.report else "no report (yet)")

    def open_report(self) -> None:
        if self.report is not None:
            self.opener(self.report)

    def show_failure(self, text: str) -> None:
        self.set_live(None)
        self.state.setText("not started")
        self.message.setText(text)

    @property
    def verdict(self) -> str | None:
        """The verdict the banner shows (None before the end)."""
        return self.banner.property("verdict")
