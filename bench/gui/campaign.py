"""A campaign on a worker thread: ``run_campaign`` with its engine events bridged into Qt signals.

Signals are emitted from the campaign's threads and delivered on the GUI thread (queued
connections: the controller lives on the GUI thread). Pause and resume only flip the engine's
state; a safe stop and an abort (whose quick stop waits for the drives) are sent from a short
thread of their own, so the GUI never waits on the table.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import can
from PyQt6.QtCore import QObject, pyqtSignal

from bench.campaign.runner import HISTORY, Outcome, run_campaign
from bench.config import ConfigError
from bench.engine.engine import Engine
from bench.sgunit.driver import UnitDriver
from bench.sgunit.errors import UnitError
from bench.turntable import TurntableFault


@dataclass(frozen=True)
class CampaignRequest:
    procedure: str
    station: Path
    unit_serial: str
    """The serial number the operator entered: the campaign refuses any other unit."""
    assignments: list[str] = field(default_factory=list)
    sim_unit: Path | None = None
    out: Path | None = None
    history: Path = HISTORY
    render_report: bool = True


class CampaignController(QObject):
    """One campaign at a time. Connect to the signals, then :meth:`start`."""

    opened = pyqtSignal(object, object)
    """(table, unit): the campaign's station is open (emitted from the campaign thread's hook)."""
    event = pyqtSignal(object)
    """Every engine event (:mod:`bench.engine.events`)."""
    finished = pyqtSignal(object)
    """The :class:`~bench.campaign.runner.Outcome` (finished or not)."""
    failed = pyqtSignal(str)
    """The campaign could not run: bad input (ConfigError text) or the station failed."""
    report_ready = pyqtSignal(str)
    log = pyqtSignal(str, str)
    """(level, text) from the controller itself."""

    def __init__(self, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.engine: Engine | None = None
        self.outcome: Outcome | None = None
        self.table: Any = None
        self.unit: UnitDriver | None = None
        self._thread: threading.Thread | None = None
        self._listeners: list[Any] = []

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def add_unit_listener(self, attach: Any) -> None:
        """``attach(table, unit)`` runs on the campaign thread as soon as its station is open, before any
        step (e.g. :meth:`bench.gui.live.LiveFeed.attach`)."""
        self._listeners.append(attach)

    def start(self, request: CampaignRequest) -> None:
        if self.running:
            raise RuntimeError("a campaign is running")
        self.engine, self.outcome, self.table, self.unit = None, None, None, None
        self._thread = threading.Thread(target=self._run, args=(request,), name="bench-gui-campaign", daemon=True)
        self._thread.start()

    def wait(self, timeout: float | None = None) -> bool:
        """Join the campaign thread (tests, shutdown); True when it has ended."""
        if self._thread is not None:
            self._thread.join(timeout)
        return not self.running

    # --- operator's commands (GUI thread; none of them waits on hardware) -----------------------------
    def pause(self) -> None:
        if self.engine is not None:
            self.engine.pause()

    def resume(self) -> None:
        if self.engine is not None:
            self.engine.resume()

    def stop(self) -> None:
        """Safe stop: the current step finishes, clean-up runs, no quick stop."""
        if self.engine is not None:
            self.engine.stop()

    def abort(self) -> None:
        """Quick stop now (from a thread of its own: it waits for the drives), then clean-up."""
        engine = self.engine
        if engine is not None:
            threading.Thread(target=engine.abort, name="bench-gui-abort", daemon=True).start()

    # --- campaign thread ----------------------------------------------------------------------------
    def _run(self, request: CampaignRequest) -> None:
        try:
            outcome = run_campaign(request.procedure, request.station, sim_unit=request.sim_unit,
                                   assignments=request.assignments, out=request.out, history=request.history,
                                   subscribers=[self.event.emit], on_open=self._on_open(request.unit_serial),
                                   on_engine=self._on_engine)
        except ConfigError as exc:
            self.failed.emit(str(exc))
            return
        except (UnitError, TurntableFault, can.CanError, OSError) as exc:
            self.failed.emit(f"could not finish: {exc}")
            return
        except Exception as exc:  # a front end reports, it does not crash
            self.failed.emit(f"{type(exc).__name__}: {exc}")
            return
        self.outcome = outcome
        self.finished.emit(outcome)
        if outcome.results is not None and request.render_report:
            render_in_thread(outcome.directory, self.report_ready, self.log)

    def _on_open(self, serial: str):
        def opened(table: Any, unit: UnitDriver) -> None:
            actual = unit.identity().serial_number
            if actual != serial.strip():
                raise ConfigError("unit", "serial_number", f"the serial number of the unit on the station ({actual})",
                                  serial)
            self.table, self.unit = table, unit
            for attach in self._listeners:
                attach(table, unit)
            self.opened.emit(table, unit)
        return opened

    def _on_engine(self, engine: Engine) -> None:
        self.engine = engine


def render_in_thread(directory: Path, ready: Any, log: Any) -> threading.Thread:
    """Render a record's report off the GUI thread; ``ready.emit(pdf path)`` or ``log.emit('error', …)``."""
    def render() -> None:
        try:
            from bench.reports import render_report  # WeasyPrint and matplotlib: loaded only when needed

            html, pdf = render_report(directory)
            ready.emit(str(pdf))
        except ConfigError as exc:
            log.emit("error", f"report: {exc}")
        except Exception as exc:
            log.emit("error", f"report of {directory} failed: {type(exc).__name__}: {exc}")

    thread = threading.Thread(target=render, name="bench-gui-report", daemon=True)
    thread.start()
    return thread
