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
    QScrollArea, QSizePolicy, QSplitter, QVBoxLayout, QWidget,
)

from bench.campaign.runner import CampaignOutcome
from bench.engine.procedure import PROCEDURES, known, load_procedure
from bench.checked_toml import ConfigError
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


STATE_COLOURS = {"idle": ("#eceff1", "#263238"), "blocked": ("#d84315", "white"), "starting": ("#1f5fbf", "white"),
                 "running": ("#1f5fbf", "white"), "paused": ("#c79100", "white"), "stopping": ("#ef6c00", "white"),
                 "aborting": ("#c62828", "white"), "quick-stopped": ("#b71c1c", "white"),
                 "safe-stopped": ("#c79100", "white"), "finished": ("#2e7d32", "white"), "failed": ("#b71c1c", "white")}
"""The state banner's background and text colour per kind of state."""
TWO_COLUMNS_PX = 520
"""The form's width from which its group boxes go in two columns."""
SAFE_STOP = "stopped by the operator"
"""The engine's detail of a run ended by a safe stop."""


def _bold_font(points: int) -> QFont:
    font = QFont()
    font.setPointSize(points)
    font.setBold(True)
    return font


class ProcedurePanel(QWidget):
    start_requested = pyqtSignal(str, list, str)
    """(procedure, NAME=VALUE assignments, unit serial number), once the form is valid."""

    def __init__(self, default: str = "run_to_run", parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.module: Any = None
        self.form: ParameterForm | None = None
        self.report: Path | None = None
        self.opener = lambda path: QDesktopServices.openUrl(QUrl.fromLocalFile(str(path)))
        """How a report is shown (tests replace it)."""
        self.unavailable: str | None = None
        """Why the station cannot open (Start is disabled meanwhile), or None."""
        self.blocked: str | None = None
        """Why Start is disabled otherwise (not connected, the table quick-stopped), or None."""
        self.verdicts: dict[str, str] = {}
        self.state_kind = "idle"
        self._measured: list[Measurement] = []
        self._step_items: dict[int, QListWidgetItem] = {}
        self._abort_cause: str | None = None
        self._remaining_text = ""
        self._make_setup()
        self._make_controls()
        self._make_outcome()
        self._lay_out()
        self.picker.currentTextChanged.connect(self.pick)
        self.start_button.clicked.connect(self.request_start)
        self.report_button.clicked.connect(self.open_report)
        self.set_live(None)
        if default in procedure_names():
            self.picker.setCurrentText(default)
        self.pick(self.picker.currentText())

    def _make_setup(self) -> None:
        """What the operator sets before a campaign: the procedure, its form, the unit and who runs it."""
        self.picker = QComboBox()
        self.picker.addItems(procedure_names())
        self.doc = QLabel("")
        self.doc.setWordWrap(True)
        self.form_area = QScrollArea()
        self.form_area.setWidgetResizable(True)
        self.form_area.setFrameShape(QScrollArea.Shape.NoFrame)
        self.serial = QLineEdit()
        self.serial.setObjectName("unit-serial")
        self.serial.setPlaceholderText("required: as on the unit's label")
        self.operator = QLineEdit()
        self.operator.setObjectName("operator")
        self.operator.setPlaceholderText("who runs it (recorded)")
        self.operator.setToolTip("who runs the campaign: recorded in the snapshot; without it the report "
                                 "cannot be signed")

    def _make_controls(self) -> None:
        """The buttons, the state banner, progress, steps and measurements."""
        self.message = QLabel("")
        self.message.setObjectName("procedure-message")
        self.message.setWordWrap(True)
        self.message.setStyleSheet("color: #b00000;")
        self.message.setSizePolicy(QSizePolicy.Policy.Preferred, QSizePolicy.Policy.Minimum)
        self.start_button = QPushButton("Start")
        self.pause_button = QPushButton("Pause")
        self.resume_button = QPushButton("Resume")
        self.stop_button = QPushButton("Safe stop")
        self.stop_button.setToolTip("finish the current step, run the clean-up; no quick stop")
        self.abort_button = QPushButton("ABORT")
        self.abort_button.setObjectName("abort")
        self.abort_button.setToolTip("quick stop of the table now, then clean-up; the record is kept")
        self.abort_button.setStyleSheet("QPushButton { background: #c62828; color: white; font-weight: bold; } "
                                        "QPushButton:disabled { background: #e8c4c4; color: #f8f0f0; }")
        self.state = QLabel("idle")
        self.state.setObjectName("campaign-state")
        self.state.setFont(_bold_font(12))
        self.state.setWordWrap(True)
        self.state.setMinimumHeight(self.state.fontMetrics().height() + 12)
        self.progress = QProgressBar()
        self.progress.setFormat("")  # no "0/100 steps" before a campaign says how many
        self.remaining = QLabel("")
        self.remaining.setObjectName("time-left")
        self.steps = QListWidget()
        self.steps.setObjectName("steps")
        self.steps.setMinimumHeight(48)  # the lists scroll; the verdict and messages below them must not shrink
        self.measurements = QListWidget()
        self.measurements.setObjectName("measurements")
        self.measurements.setMinimumHeight(40)

    def _make_outcome(self) -> None:
        """The verdict banner, Open report, the record's path and the decision rule."""
        self.banner = QLabel("")
        self.banner.setObjectName("banner")
        # one line, never wrapped: a wrapped label in this crowded column was squeezed to half a line
        self.banner.setFont(_bold_font(13))
        self.banner.setMinimumHeight(self.banner.fontMetrics().height() + 20)  # the text and its 8-px padding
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
        self.record_path = QLineEdit("")  # read-only: a long path scrolls and copies, never clipped or wrapped
        self.record_path.setObjectName("record-path")
        self.record_path.setReadOnly(True)
        self.record_path.setFrame(False)
        self.record_path.setStyleSheet("QLineEdit { font-family: monospace; background: transparent; }")

    def _lay_out(self) -> None:
        """Two halves the operator can resize: the set-up (its form scrolls) above, the run below."""
        setup = QWidget()
        top = QFormLayout(setup)
        top.setContentsMargins(0, 0, 0, 0)
        top.addRow("procedure", self.picker)
        top.addRow(self.doc)
        top.addRow(self.form_area)
        top.addRow("unit serial number", self.serial)
        top.addRow("operator", self.operator)
        run = QWidget()
        layout = QVBoxLayout(run)
        layout.setContentsMargins(0, 0, 0, 0)
        buttons = QHBoxLayout()
        for b in (self.start_button, self.pause_button, self.resume_button, self.stop_button, self.abort_button):
            buttons.addWidget(b)
        for widget in (self.message, self.state, self.progress, self.remaining):
            layout.addWidget(widget)
        layout.insertLayout(1, buttons)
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
        self.split = QSplitter(Qt.Orientation.Vertical)
        self.split.setObjectName("procedure-split")
        self.split.addWidget(setup)
        self.split.addWidget(run)
        self.split.setChildrenCollapsible(False)
        self.split.setStretchFactor(0, 3)
        self.split.setStretchFactor(1, 2)
        self._halves_moved = False
        self.split.splitterMoved.connect(lambda *_: setattr(self, "_halves_moved", True))
        outer = QVBoxLayout(self)
        outer.setContentsMargins(4, 4, 4, 4)
        outer.addWidget(self.split)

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
        self.form.set_columns(self._form_columns())
        self.form_area.setWidget(self.form)
        self.message.setText("")
        self._size_halves()

    def _form_columns(self) -> int:
        return 2 if self.form_area.viewport().width() >= TWO_COLUMNS_PX else 1

    def _size_halves(self) -> None:
        """The set-up half as tall as its form needs (when the panel has room for it), the run below."""
        if self.form is None:
            return
        spacing = max(self.split.widget(0).layout().verticalSpacing(), 0)
        rows = (self.picker.sizeHint().height(), self.doc.heightForWidth(max(self.doc.width(), 200)),
                self.form.sizeHint().height() + 2 * self.form_area.frameWidth(), self.serial.sizeHint().height(),
                self.operator.sizeHint().height())
        need = sum(rows) + spacing * (len(rows) - 1)
        total = sum(self.split.sizes()) or self.height()
        run = self.split.widget(1).minimumSizeHint().height()
        self.split.setSizes([min(need, max(total - run, 0)), max(total - need, run)])

    def resizeEvent(self, event) -> None:  # noqa: ANN001, N802
        super().resizeEvent(event)
        if self.form is not None:
            self.form.set_columns(self._form_columns())
            if not self._halves_moved:  # the operator's own division stays
                self._size_halves()

    def request_start(self) -> bool:
        """Check the form and the serial number; emit start_requested. False (with the reason shown) if not."""
        if self.unavailable:
            return self._refuse(f"the station is not available: {self.unavailable}")
        if self.blocked:
            return self._refuse(self.blocked)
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
        self._abort_cause = None
        self.banner.setText("")
        self.rule.setText("")
        self.banner.setProperty("verdict", None)
        self.banner.setStyleSheet("")
        self.record_path.setText("")
        self.set_report(None)
        self.progress.setValue(0)
        self.progress.setFormat("")
        self._set_remaining("")

    def show_state(self, kind: str, text: str) -> None:
        """The state banner: ``text`` on the colour of ``kind`` (a key of STATE_COLOURS)."""
        self.state_kind = kind
        background, colour = STATE_COLOURS[kind]
        self.state.setText(text)
        self.state.setProperty("kind", kind)
        self.state.setStyleSheet(f"QLabel {{ background: {background}; color: {colour}; padding: 4px 8px; }}")
        self.remaining.setVisible(kind == "running" and bool(self._remaining_text))

    def set_live(self, state: State | None) -> None:
        """Enable the buttons that make sense in ``state`` (None: no campaign). The set-up cannot change while a
        campaign runs (its fields are read-only)."""
        idle = state is None
        self._live_state = state
        self.start_button.setEnabled(idle and not self.unavailable and not self.blocked)
        self.picker.setEnabled(idle)
        if self.form is not None:
            self.form.set_read_only(not idle)
        for field in (self.serial, self.operator):
            field.setReadOnly(not idle)
        self.pause_button.setEnabled(state is State.RUNNING)
        self.resume_button.setEnabled(state in (State.PAUSING, State.PAUSED))
        self.stop_button.setEnabled(state in (State.RUNNING, State.PAUSING, State.PAUSED))
        self.abort_button.setEnabled(state in (State.RUNNING, State.PAUSING, State.PAUSED, State.STOPPING,
                                               State.ABORTING))
        if idle and self.state_kind in ("idle", "blocked"):
            self._show_ready()

    def _show_ready(self) -> None:
        if self.unavailable:
            self.show_state("blocked", "station not available — Start disabled until Connect succeeds")
        elif self.blocked:
            self.show_state("blocked", self.blocked)
        else:
            self.show_state("idle", "idle — ready to start")

    def set_station_unavailable(self, text: str | None) -> None:
        """The station cannot open (``text`` says why): Start is disabled until it opens again."""
        self.unavailable = text
        if self._live_state is None:
            self.set_live(None)

    def set_blocked(self, text: str | None) -> None:
        """Start disabled for ``text`` (not connected; the table quick-stopped), or enabled again (None)."""
        self.blocked = text
        if self._live_state is None:
            self.set_live(None)

    def set_starting(self) -> None:
        """While the campaign's station opens: no engine yet; only ABORT (which cancels the campaign)."""
        self.set_live(State.STOPPING)
        self.stop_button.setEnabled(False)
        self.show_state("starting", "starting — opening the campaign's station …")

    # --- the engine's events ------------------------------------------------------------------------
    def on_event(self, event: Event) -> None:
        if isinstance(event, StateChanged):
            self._on_state(event)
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
            self._on_progress(event)
        elif isinstance(event, Measurement):
            self._on_measurement(event)

    def _on_state(self, event: StateChanged) -> None:
        """The banner says what happened; ABORT stays until the campaign's end confirms the axes at rest."""
        state, detail = event.state, event.detail
        if state is State.ABORTING:
            self._abort_cause = detail or "aborted"
        if state in LIVE:
            self.set_live(state)
        else:  # the engine is done, the child still stops and closes the station: only ABORT remains
            self.set_live(State.ABORTING)
        if state is State.FAILED:
            self._mark_open_steps("✖ ")
        self.show_state(*self._state_text(state, detail))

    def _state_text(self, state: State, detail: str) -> tuple[str, str]:
        if state is State.RUNNING:
            return "running", "running"
        if state in (State.PAUSING, State.PAUSED):
            return "paused", "paused" if state is State.PAUSED else "pausing — at the end of the step in progress"
        if state is State.STOPPING:
            return "stopping", "safe-stopping — the step in progress finishes, then clean-up (no quick stop)"
        if state is State.ABORTING:
            return "aborting", f"aborting — quick stop of the table: {detail}"
        if state is State.FINISHED:
            return "finished", "finished"
        if self._abort_cause is not None:
            return "quick-stopped", f"quick-stopped: {self._abort_cause}"
        if detail == SAFE_STOP:
            return "safe-stopped", "safe-stopped by the operator — the record can be resumed"
        return "failed", f"failed: {detail}" if detail else "failed"

    def _on_progress(self, event: Progress) -> None:
        self.progress.setMaximum(max(event.total, 1))
        self.progress.setValue(event.done)
        self.progress.setFormat(f"{event.done}/{event.total} steps")
        if event.wall_seconds_left is not None and event.done < event.total:
            self._set_remaining(f"about {_duration(event.wall_seconds_left)} left "
                                f"({_duration(event.unit_seconds_left)} of unit time)")
        else:
            self._set_remaining("")

    def _set_remaining(self, text: str) -> None:
        """The time left: shown only while the campaign runs (not paused, stopping or ended)."""
        self._remaining_text = text
        self.remaining.setText(text)
        self.remaining.setVisible(self.state_kind == "running" and bool(text))

    def _on_measurement(self, event: Measurement) -> None:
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
        self._set_remaining("")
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

    def show_failure(self, text: str, started: bool = False) -> None:
        """The campaign refused (``started`` False: nothing ran) or ended by a failure after its start."""
        self.set_live(None)
        self._set_remaining("")
        if started:
            self.show_state("quick-stopped" if self._abort_cause else "failed",
                            f"quick-stopped: {self._abort_cause}" if self._abort_cause else "failed")
        elif self.state_kind not in ("idle", "blocked"):
            self.show_state("failed", "not started")
        self.message.setText(text)

    @property
    def verdict(self) -> str | None:
        """The verdict the banner shows (None before the end)."""
        return self.banner.property("verdict")
