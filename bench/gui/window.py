"""The main window: procedure panel on the left; live plots, the station and the history on the right;
the log pane below. It runs campaigns through :class:`CampaignController` (each in a child process)
and keeps the idle station open between them through :class:`StationConnection`."""

from __future__ import annotations

import uuid
from dataclasses import dataclass
from pathlib import Path

from PyQt6.QtCore import Qt
from PyQt6.QtWidgets import QDockWidget, QMainWindow, QScrollArea, QSplitter, QTabWidget

from bench.campaign.runner import HISTORY, CampaignOutcome
from bench.engine.events import Event, LogLine, StateChanged
from bench.gui.campaign import CampaignController
from bench.gui.campaign_process import CampaignRequest
from bench.gui.history_panel import HistoryPanel
from bench.gui.live_feed import LiveFeed
from bench.gui.live_panel import LivePanel
from bench.gui.log_pane import LogPane
from bench.gui.procedure_panel import ProcedurePanel
from bench.gui.station import IDLE_RAW_HZ, StationConnection
from bench.gui.station_panel import StationPanel
from bench.gui.station_view import StationView
from bench.checked_toml import ConfigError
from bench.gui.journal import JOURNAL, OperatorJournal
from bench.station.diagnose import CAN_FAILURE
from bench.records.record import Record, campaign_id
from bench.station import DEFAULT_STATION, Station, load_station


@dataclass
class GuiSettings:
    station: Path = DEFAULT_STATION
    sim_unit: Path | None = None
    history: str | Path = HISTORY
    """An SQLite file or a database URL (``bench gui`` resolves the station's or its lab's)."""
    records: Path | None = None
    """Folder for new records (each campaign a subfolder); None: reports/<serial>/<campaign id>."""
    connect: bool = True
    """Open the idle station at start-up and again after each campaign."""
    idle_speed: float = 1.0
    """Pace of a simulated idle station, x real time (campaigns run it unthrottled)."""
    raw_rate_hz: int = IDLE_RAW_HZ
    render_reports: bool = True
    procedure: str = "run_to_run"


def _watched(station: Path) -> Station | None:
    """The station whose check standards head the history's alarms; a bad file watches none here (opening the
    station reports it in the log, with its key)."""
    try:
        return load_station(station)
    except ConfigError:
        return None


NOT_CONNECTED = "not connected — press Connect on the Station tab (Start needs the station)"
HELD = ("quick-stopped ({cause}): the drives stay disabled — Enable drives… on the Station tab before the next "
        "campaign")
LOG_HEIGHT = 110
"""The log dock's first height, px: the operator drags it taller (it took 180 px from the form)."""


class MainWindow(QMainWindow):
    def __init__(self, settings: GuiSettings | None = None) -> None:
        super().__init__()
        self.settings = settings = settings or GuiSettings()
        self.setWindowTitle(f"bench — {settings.station}")
        self.feed = LiveFeed()
        self.connection = StationConnection(self)
        self.connection.add_unit_listener(self.feed.attach)
        self.controller = CampaignController(self.feed, self)
        self.held: str | None = None
        """Why the table was quick-stopped (an abort, a fault, the campaign's process dying): the window then
        does not open the station (which would enable the drives) until the operator's Enable drives…"""
        self._pending: CampaignRequest | None = None
        self._make_widgets(settings)
        self._connect_procedure()
        self._connect_station()
        self._update_ready()
        self._limit_from_form()
        if settings.connect:
            self.connect_station()

    def _make_widgets(self, settings: GuiSettings) -> None:
        """Procedure panel | tabs (Live, Station, History) in a splitter; the log a dock the operator resizes."""
        self.log = LogPane()
        self.procedure = ProcedurePanel(settings.procedure)
        self.live = LivePanel(self.feed, self.current_station)
        self.station = StationPanel(self.connection, self.feed, self.current_station)
        self.station.station_file.setText(str(settings.station))
        self.history = HistoryPanel(settings.history, _watched(settings.station))
        self.tabs = QTabWidget()
        self.tabs.addTab(self.live, "Live")
        self.station_scroll = QScrollArea()  # its axis grid is wide: at 1024 px it scrolls rather than clips
        self.station_scroll.setWidgetResizable(True)
        self.station_scroll.setWidget(self.station)
        self.tabs.addTab(self.station_scroll, "Station")
        self.tabs.addTab(self.history, "History")
        self.splitter = QSplitter(Qt.Orientation.Horizontal)
        self.splitter.addWidget(self.procedure)
        self.splitter.addWidget(self.tabs)
        self.splitter.setStretchFactor(0, 2)
        self.splitter.setStretchFactor(1, 3)
        self.splitter.setChildrenCollapsible(False)
        self.setCentralWidget(self.splitter)
        self.log_dock = QDockWidget("Log", self)
        self.log_dock.setObjectName("log-dock")
        self.log_dock.setWidget(self.log)
        self.log.setMinimumHeight(2 * self.log.fontMetrics().lineSpacing() + 8)
        self.addDockWidget(Qt.DockWidgetArea.BottomDockWidgetArea, self.log_dock)
        self.resize(1300, 900)
        self.splitter.setSizes([540, 760])  # a wider window gives 2 of each 5 more pixels to the procedure
        self.resizeDocks([self.log_dock], [LOG_HEIGHT], Qt.Orientation.Vertical)
        self.statusBar().addPermanentWidget(self.station.link)

    def _connect_procedure(self) -> None:
        self.procedure.start_requested.connect(self.start_campaign)
        self.procedure.pause_button.clicked.connect(self.controller.pause)
        self.procedure.resume_button.clicked.connect(self.controller.resume)
        self.procedure.stop_button.clicked.connect(self.controller.stop)
        self.procedure.abort_button.clicked.connect(self.controller.abort)
        self.procedure.picker.currentTextChanged.connect(lambda _: self._limit_from_form())
        self.controller.event.connect(self.on_event)
        self.controller.finished.connect(self.on_finished)
        self.controller.failed.connect(self.on_failed)
        self.controller.log.connect(self.log.add)
        self.controller.opened.connect(self._campaign_opened)
        self.controller.report_ready.connect(self._report_ready)
        self.history.log.connect(self.log.add)
        self.history.report_ready.connect(self._report_regenerated)
        self.history.resume_requested.connect(lambda path: self.resume_campaign(Path(path)))

    def _connect_station(self) -> None:
        beside = HISTORY.parent if "://" in str(self.settings.history) else Path(self.settings.history).parent
        self.journal = OperatorJournal(beside / JOURNAL)  # beside an SQLite history, else under reports/
        self.station.confirmed.connect(self.journal.add)
        self.station.enable_requested.connect(self.enable_drives)
        self.connection.error.connect(self._station_error)
        self.connection.done.connect(lambda text: self.log.add("info", text))
        self.connection.opened.connect(lambda table, unit, identity: self._idle_opened(identity))
        self.connection.closed.connect(self._idle_closed)
        self.connection.unavailable.connect(self.procedure.set_station_unavailable)
        self.station.connect_button.clicked.connect(self.connect_station)
        self.station.disconnect_button.clicked.connect(self.connection.close)

    # --- the station --------------------------------------------------------------------------------
    def current_station(self) -> StationView | None:
        """The station in use now: the campaign's as its process last sent it while one runs, else the idle one."""
        if self.controller.running:
            return self.controller.view
        table, unit = self.connection.table, self.connection.unit
        if table is not None and unit is not None:
            return StationView.of(table, unit)
        return self.controller.view if self.held is not None else None  # the quick-stopped table as it ended

    def _update_ready(self) -> None:
        """Start only with the station connected and not held quick-stopped; the procedure panel says why not."""
        if self.held is not None:
            self.procedure.set_blocked(HELD.format(cause=self.held))
        elif self.connection.is_open:
            self.procedure.set_blocked(None)
        else:
            self.procedure.set_blocked(NOT_CONNECTED)

    def enable_drives(self) -> None:
        """The operator confirmed (Station tab): the hold ends and the station opens, enabling the drives."""
        self.log.add("warning", f"the operator enables the drives again after the quick stop ({self.held})")
        self.held = None
        self._update_ready()
        self.connect_station()

    def connect_station(self) -> None:
        self.log.add("info", f"opening the station {self.settings.station} …")
        self.connection.open(self.settings.station, sim_unit=self.settings.sim_unit, speed=self.settings.idle_speed,
                             raw_rate_hz=self.settings.raw_rate_hz)

    def _idle_opened(self, identity) -> None:  # noqa: ANN001
        self.procedure.set_station_unavailable(None)  # the live traces stay until the operator clears them
        self._update_ready()

    def _idle_closed(self) -> None:
        self._update_ready()
        if self._pending is not None:
            request, self._pending = self._pending, None
            self._launch(request)

    def _station_error(self, text: str) -> None:
        self.log.add("error", text)
        if self.connection.is_open:  # a failed command; a station that cannot open shows in the link label
            self.statusBar().showMessage(text, 15000)
        if self._pending is not None and not self.connection.is_open:
            self._idle_closed()

    # --- campaigns ----------------------------------------------------------------------------------
    def _campaign_opened(self, identity) -> None:  # noqa: ANN001
        self.station.set_identity(identity)
        self.log.add("info", "campaign station open")

    def start_campaign(self, procedure: str, assignments: list[str], serial: str,
                       resume: Path | None = None) -> bool:
        """Check what can be checked here, ask the operator's confirmation (recorded), launch. False if refused."""
        identity = self.connection.identity
        if identity is not None and identity.serial_number != serial:  # refused before any record is begun
            self.procedure.show_failure(f"unit: serial_number: expected the serial number of the unit on the station "
                                        f"({identity.serial_number}), got {serial!r}")
            return False
        what = f"resume {resume.name} ({procedure})" if resume else procedure
        question = (f"Before the campaign ({what}): is the unit {serial} mounted on the table as the station file "
                    f"says, and is the table clear (nobody and nothing within its reach)? The table will move.")
        if not self.station.ask_recorded(question):
            self.procedure.show_failure("not started: the operator did not confirm that the unit is mounted and "
                                        "the table clear")
            return False
        out = None
        if self.settings.records is not None and resume is None:
            out = self.settings.records / f"{serial}-{campaign_id()}-{uuid.uuid4().hex[:6]}"
        request = CampaignRequest(procedure, self.settings.station, serial, list(assignments), self.settings.sim_unit,
                                  out, self.settings.history, self.settings.render_reports, resume=resume,
                                  confirmation=f"{question} — yes", operator=self.procedure.operator.text().strip())
        self._limit_from_form()
        self.station.set_campaign_running(True)
        self.procedure.set_starting()
        self.log.add("info", f"starting {procedure} {' '.join(assignments)} on unit {serial}")
        if self.connection.is_open:  # the campaign opens the station itself: the idle connection lets go first
            self._pending = request
            self.connection.close()
        else:
            self._launch(request)
        return True

    def resume_campaign(self, directory: Path) -> bool:
        """Go on with an unfinished record (``run_campaign(resume=...)`` checks it: same procedure, parameters
        and unit); the serial number must be entered as for a new campaign."""
        try:
            snapshot = Record.open(directory).snapshot
        except (ConfigError, OSError, ValueError) as exc:
            self.procedure.show_failure(f"cannot resume {directory}: {exc}")
            return False
        serial = self.procedure.serial.text().strip()
        if not serial:
            self.procedure.show_failure("unit serial number: required before resuming (as on the unit's label)")
            return False
        self.procedure.picker.setCurrentText(snapshot["procedure"])
        self.procedure.reset_view()
        self.log.add("info", f"resuming {directory}")
        return self.start_campaign(snapshot["procedure"], [], serial, resume=directory)

    def _launch(self, request: CampaignRequest) -> None:
        self.controller.start(request)

    def on_event(self, event: Event) -> None:
        self.procedure.on_event(event)
        if isinstance(event, LogLine):
            self.log.add(event.level, event.text)
        elif isinstance(event, StateChanged):
            self.log.add("info", f"campaign {event.state.value}" + (f": {event.detail}" if event.detail else ""))

    def on_finished(self, outcome: CampaignOutcome) -> None:
        self.held = self.controller.quick_stopped
        self.procedure.show_outcome(outcome)
        verdict = outcome.results["verdict"] if outcome.results else "UNFINISHED"
        self.log.add("info", f"campaign ended: {verdict} — record {outcome.directory}")
        self._campaign_over()

    def on_failed(self, text: str) -> None:
        if self.controller.station_opened:  # it failed with its drives enabled: they stay off until confirmed
            self.held = self.controller.quick_stopped or text
        self.procedure.show_failure(text, started=self.controller.station_opened)
        if text.startswith(CAN_FAILURE):  # the campaign's own station could not open its bus
            self.station.unavailable = text
            self.procedure.set_station_unavailable(text)
        self.log.add("error", text)
        self._campaign_over()

    def _campaign_over(self) -> None:
        self.station.set_held(self.held)
        self.station.set_campaign_running(False)
        self._update_ready()
        self.history.refresh()
        if self.held is not None:
            self.log.add("warning", f"the table stays quick-stopped ({self.held}): its drives are enabled again "
                                    "only by Enable drives… on the Station tab")
        elif self.settings.connect:
            self.connect_station()

    def _report_ready(self, path: str) -> None:
        self.log.add("info", f"report {path}")
        self.procedure.set_report(Path(path))

    def _report_regenerated(self, path: str) -> None:
        self.log.add("info", f"report regenerated: {path}")
        if self.procedure.record_path.text() == f"record: {Path(path).parent}":
            self.procedure.set_report(Path(path))
        self.history.refresh()

    def _limit_from_form(self) -> None:
        params = self.procedure.parameters() or {}
        self.live.set_limit(float(params.get("limit_deg", 0.34)))

    # --- shutdown -----------------------------------------------------------------------------------
    def closeEvent(self, event) -> None:  # noqa: ANN001, N802
        self.shutdown()
        super().closeEvent(event)

    def shutdown(self, timeout: float = 30.0) -> None:
        """Abort a running campaign (quick stop, record kept), close the station, end the threads."""
        self.live.timer.stop()
        self.station.timer.stop()
        self.controller.shutdown(timeout)
        self.connection.shutdown(timeout)

