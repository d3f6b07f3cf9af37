"""A campaign from the GUI, in a child process: ``run_campaign`` with its events, live samples and
station view sent over a pipe, and the operator's commands obeyed.

A campaign's threads (simulated table and unit, CAN, serial reader, engine) would share the GUI's
interpreter lock and stall its event loop; in a process of their own they cannot. The child is
started with the "spawn" method (Qt and fork do not mix) and this module imports no Qt.

Child to GUI: :class:`Opened`, then :class:`Batch` every ``BATCH_S`` (engine events in order, the
attitude and raw rows a :class:`LiveFeed` drained, a :class:`StationView` every ``VIEW_S``), and
last :class:`Finished` or :class:`Failed`. GUI to child: one of ``COMMANDS`` at a time.

The operator's power prompt (a unit whose power the operator switches) is relayed: the child sends a
:class:`PowerQuestion` and its campaign thread waits; the window shows the dialog and sends the
:class:`PowerAnswer` back. The window gone, or an abort meanwhile, is a "no".
"""

from __future__ import annotations

import contextlib
import logging
import os
import queue
import shutil
import signal
import threading
import time
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

import can
import numpy as np

from bench.campaign.runner import HISTORY, CampaignOutcome, run_campaign
from bench.station.diagnose import can_open_failure
from bench.checked_toml import ConfigError
from bench.engine.engine import Engine
from bench.engine.events import Event, LogLine
from bench.records.record import SNAPSHOT
from bench.gui.live_feed import LiveFeed
from bench.gui.station_view import StationView
from bench.sgunit.driver import UnitDriver
from bench.sgunit.errors import UnitError
from bench.sgunit.messages import Identity
from bench.station import load_station
from bench.turntable import TurntableFault

BATCH_S = 0.03
VIEW_S = 0.2
COMMANDS = ("pause", "resume", "stop", "abort")


@dataclass(frozen=True)
class CampaignRequest:
    procedure: str
    station: Path
    unit_serial: str
    """The serial number the operator entered: the campaign refuses any other unit."""
    assignments: list[str] = field(default_factory=list)
    sim_unit: Path | None = None
    out: Path | None = None
    history: str | Path = HISTORY
    render_report: bool = True
    resume: Path | None = None
    """An unfinished record to go on with (run_campaign(resume=...): its procedure and parameters)."""
    operator: str = ""
    """Who runs the campaign (the procedure panel's operator field), recorded in the snapshot."""
    confirmation: str = ""
    """What the operator confirmed before the start (unit mounted, table clear): recorded as an event."""


@dataclass(frozen=True)
class PowerQuestion:
    """Child to GUI: ask the operator this (bench.power.operator), answer with a :class:`PowerAnswer`."""
    text: str


@dataclass(frozen=True)
class PowerAnswer:
    """GUI to child: the operator did what the question said (True) or declined (False)."""
    done: bool


@dataclass(frozen=True)
class Opened:
    """The campaign's station is open and its unit is the one the operator named."""
    identity: Identity


@dataclass(frozen=True)
class Batch:
    events: list[Event]
    """Engine events, and the child's Python logging (warnings and up) as LogLine."""
    attitude: np.ndarray
    raw: np.ndarray
    view: StationView | None


@dataclass(frozen=True)
class Finished:
    outcome: CampaignOutcome
    view: StationView | None
    """The table and unit as their drivers last reported them, after the station closed."""


@dataclass(frozen=True)
class Failed:
    text: str
    """Why the campaign could not run: bad input (ConfigError text) or the station failed."""


class Cancelled(Exception):
    """A safe stop or an abort arrived before the engine started: the campaign is not begun."""


SIMULATION_NICENESS = 10
"""How much lower a simulated campaign runs than the window: an unthrottled simulation takes every cycle it
gets, and on two busy cores the window's event loop would wait its turn. Hardware keeps its priority (the
table's SYNC timing must not suffer); a simulated station's time is data time, so it only runs slower."""


def main(request: CampaignRequest, conn: Connection) -> None:
    """The child's entry point: run the campaign, report its end, exit."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C in the terminal is the GUI's to handle, not ours
    if _simulated(request.station):
        os.nice(SIMULATION_NICENESS)
    _Child(request, conn).run()


def _simulated(station: Path) -> bool:
    try:
        return load_station(station).simulation is not None
    except ConfigError:
        return False  # run_campaign reports the bad file to the window


class _Child:
    def __init__(self, request: CampaignRequest, conn: Connection) -> None:
        self.request = request
        self.conn = conn
        self.feed = LiveFeed()
        self.events: queue.SimpleQueue[Event | Opened | PowerQuestion] = queue.SimpleQueue()
        self.answers: queue.SimpleQueue[bool] = queue.SimpleQueue()
        self.asking = threading.Event()
        """Set while the campaign thread waits for the operator's power answer."""
        self.table: Any = None
        self.unit: UnitDriver | None = None
        self.engine: Engine | None = None
        self.started = threading.Event()
        """Set at the engine's first state change: from then on it obeys commands."""
        self.cancelled = False
        self.refused: Path | None = None
        self.done = threading.Event()

    def run(self) -> None:
        logging.getLogger().addHandler(_EventHandler(self.events))
        sender = threading.Thread(target=self._send_batches, name="bench-campaign-pipe", daemon=True)
        sender.start()
        threading.Thread(target=self._obey, name="bench-campaign-commands", daemon=True).start()
        end = self._campaign()
        self.done.set()
        sender.join()
        try:
            self.conn.send(end)
        except OSError:  # the window is gone; the record and history say how it ended
            pass

    def _campaign(self) -> Finished | Failed:
        r = self.request
        try:
            outcome = run_campaign(r.procedure, r.station, sim_unit=r.sim_unit, assignments=r.assignments, out=r.out,
                                   resume=r.resume, history=r.history, operator=r.operator, subscribers=[self._event],
                                   on_open=self._opened, on_engine=self._engine, ask=self._ask)
        except Cancelled:
            self._remove_orphan()
            return Failed("cancelled before the campaign started")
        except ConfigError as exc:
            self._remove_orphan()
            return Failed(str(exc))
        except (can.CanError, OSError) as exc:
            if self.table is None:  # the bus did not open: name it, its channel and the likely cause
                self._remove_orphan()
                if r.station is None:  # a resume: the snapshot's station
                    return Failed(f"the station's CAN bus did not open: {exc}")
                return Failed(can_open_failure(load_station(r.station), exc))
            return Failed(f"could not finish: {exc}")
        except (UnitError, TurntableFault) as exc:
            return Failed(f"could not finish: {exc}")
        except Exception as exc:  # reported to the window, which shows it as a message
            return Failed(f"{type(exc).__name__}: {exc}")
        return Finished(outcome, self._view())

    # --- run_campaign's hooks ------------------------------------------------------------------------
    def _opened(self, table: Any, unit: UnitDriver) -> None:
        identity = unit.identity()
        if unit.recorder is not None and self.request.resume is None:
            self.refused = unit.recorder.current_path().parent  # the new record's directory, until the unit is accepted
        if identity.serial_number != self.request.unit_serial.strip():
            raise ConfigError("unit", "serial_number", f"the serial number of the unit on the station "
                              f"({identity.serial_number})", self.request.unit_serial)
        if self.cancelled:
            raise Cancelled()
        self.refused = None
        self.table, self.unit = table, unit
        self.feed.attach(table, unit)
        self.events.put(Opened(identity))

    def _engine(self, engine: Engine) -> None:
        self.engine = engine
        if self.request.confirmation:  # into the record's event log (events.jsonl), before the first step
            engine.bus.publish(LogLine("info", f"operator confirmed: {self.request.confirmation}"))

    def _ask(self, text: str) -> bool:
        """The operator's power prompt, from the campaign thread: asked in the window, answered over the pipe."""
        self.asking.set()
        try:
            self.events.put(PowerQuestion(text))
            return self.answers.get()
        finally:
            self.asking.clear()

    def _remove_orphan(self) -> None:
        """A campaign refused before its record began (a wrong serial, a cancel, a bus that did not open) leaves
        no record behind: the new directory then holds only this attempt's serial and CAN logs, no snapshot.
        (With no --out, a bus that did not open leaves the runner's reports/.incoming/ directory: the runner's.)"""
        directory, self.refused = self.refused, None
        if directory is None and self.request.resume is None and self.table is None:
            directory = self.request.out  # refused before the unit was seen (the bus did not open)
        if directory is None or not directory.is_dir() or (directory / SNAPSHOT).exists():
            return
        shutil.rmtree(directory, ignore_errors=True)
        if self.request.out is None:
            with contextlib.suppress(OSError):
                directory.parent.rmdir()  # reports/<serial>/ if this was its only record

    def _event(self, event: Event) -> None:
        self.events.put(event)
        self.started.set()

    # --- the pipe --------------------------------------------------------------------------------------
    def _obey(self) -> None:
        """Commands from the window, applied once the engine runs; the window gone is an abort."""
        gone = False
        while not gone:
            try:
                command = self.conn.recv()
            except (EOFError, OSError):
                command, gone = "abort", True  # nobody watches the table any more
            if isinstance(command, PowerAnswer):
                self.answers.put(command.done)
                continue
            if command not in COMMANDS:
                continue
            if command in ("stop", "abort"):
                self.cancelled = True
            if command == "abort" and self.asking.is_set():
                self.answers.put(False)  # the open power question is declined (a safe stop lets the step finish)
            self.started.wait()
            getattr(self.engine, command)()  # an abort quick-stops the table here, at once
            if command == "abort" and self.engine is not None and self.engine.ended:
                self._quick_stop_late()

    def _quick_stop_late(self) -> None:
        """An abort after the engine ended (a safe stop's clean-up done, the station not yet closed): the table
        is quick-stopped all the same, for ABORT stays the operator's until the axes are confirmed at rest."""
        table = self.table
        if table is None or self.done.is_set():
            return
        try:
            table.quick_stop()
            self.events.put(LogLine("warning", "ABORT after the procedure's end: the table quick-stopped"))
        except Exception as exc:  # the station closing under it: its close disables the drives anyway
            self.events.put(LogLine("warning", f"ABORT after the procedure's end: {type(exc).__name__}: {exc}"))

    def _send_batches(self) -> None:
        next_view = 0.0
        while True:
            last = self.done.wait(BATCH_S)
            items = _take(self.events)
            messages: list[object] = [item for item in items if isinstance(item, (Opened, PowerQuestion))]
            events = [item for item in items if not isinstance(item, (Opened, PowerQuestion))]
            attitude, raw = self.feed.drain()
            view = None
            if self.table is not None and (last or time.monotonic() >= next_view):
                view, next_view = self._view(), time.monotonic() + VIEW_S
            if events or len(attitude) or len(raw) or view is not None:
                messages.append(Batch(events, attitude, raw, view))
            try:
                for message in messages:
                    self.conn.send(message)
            except OSError:  # the window is gone: the command reader sees it too and aborts
                return
            if last:
                return

    def _view(self) -> StationView | None:
        if self.table is None or self.unit is None:
            return None
        try:
            return StationView.of(self.table, self.unit)
        except Exception:  # a view is a courtesy: the campaign's end must reach the window regardless
            return None


def _take(events: queue.SimpleQueue) -> list:
    out = []
    while True:
        try:
            out.append(events.get_nowait())
        except queue.Empty:
            return out


class _EventHandler(logging.Handler):
    """The child's Python logging (warnings and up) as LogLine events for the window's log pane."""

    def __init__(self, events: queue.SimpleQueue) -> None:
        super().__init__(logging.WARNING)
        self.events = events

    def emit(self, record: logging.LogRecord) -> None:
        self.events.put(LogLine(record.levelname.lower(), f"{record.name}: {record.getMessage()}"))
