"""A campaign in a child process (:mod:`bench.gui.campaign_process`), its pipe bridged into Qt signals.

A reader thread receives the child's messages: live rows go straight into the window's
:class:`LiveFeed` (drained by the plot timer), engine events and the end become signals delivered on
the GUI thread (queued connections: the controller lives there). Commands are one short write on
the pipe, so the GUI never waits on the table. If the child dies, :attr:`failed` says so with its
exit code and the last error it reported; whatever it recorded stays on disk.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from PyQt6.QtCore import QObject, pyqtSignal
from PyQt6.QtWidgets import QWidget

from bench.campaign.runner import CampaignOutcome
from bench.checked_toml import ConfigError
from bench.engine.events import LogLine, State, StateChanged
from bench.gui import campaign_process
from bench.gui.campaign_process import Batch, CampaignRequest, Failed, Finished, Opened, PowerAnswer, PowerQuestion
from bench.gui.live_feed import LiveFeed
from bench.gui.power_dialog import ask_operator
from bench.gui.station_view import StationView

EXIT_WAIT_S = 10.0
"""How long a child that has reported its end gets to exit before it is killed."""


class CampaignController(QObject):
    """One campaign at a time. Connect to the signals, then :meth:`start`."""

    opened = pyqtSignal(object)
    """The unit's Identity: the campaign's station is open and its unit is the one named."""
    event = pyqtSignal(object)
    """Every engine event (:mod:`bench.engine.events`)."""
    finished = pyqtSignal(object)
    """The :class:`~bench.campaign.runner.CampaignOutcome` (finished or not)."""
    failed = pyqtSignal(str)
    """The campaign could not run (bad input, the station failed) or its process died."""
    report_ready = pyqtSignal(str)
    log = pyqtSignal(str, str)
    """(level, text) from the controller itself."""
    power_asked = pyqtSignal(str)
    """The campaign asks the operator to switch the unit's power (answered by :attr:`ask`)."""

    def __init__(self, feed: LiveFeed, parent: QObject | None = None, ask: Callable[[str], bool] | None = None) -> None:
        super().__init__(parent)
        self.feed = feed
        self.ask = ask or (lambda text: ask_operator(parent if isinstance(parent, QWidget) else None, text))
        """The operator's power prompt (GUI thread): the dialog of bench.gui.power_dialog by default."""
        self.power_asked.connect(self._answer_power)
        self.state: State | None = None
        """The engine's state as its last StateChanged said (None before the engine starts)."""
        self.view: StationView | None = None
        """The campaign's station as the child last sent it (after the end: as its drivers last reported)."""
        self.outcome: CampaignOutcome | None = None
        self.quick_stopped: str | None = None
        """Why the campaign's table was quick-stopped (the engine went through ABORTING), or None."""
        self.station_opened = False
        """The campaign's station opened (its drives were enabled): a failure after that leaves the table held."""
        self.process: multiprocessing.process.BaseProcess | None = None
        self._conn: Any = None
        self._reader: threading.Thread | None = None
        self._active = False

    @property
    def running(self) -> bool:
        """From :meth:`start` until the end is reported (finished or failed)."""
        return self._active

    def start(self, request: CampaignRequest) -> None:
        if self.running:
            raise RuntimeError("a campaign is running")
        self.state, self.view, self.outcome = None, None, None
        self.quick_stopped, self.station_opened = None, False
        context = multiprocessing.get_context("spawn")  # Qt and fork do not mix
        ours, theirs = context.Pipe()
        process = context.Process(target=campaign_process.main, args=(request, theirs), name="bench-gui-campaign",
                                  daemon=True)
        process.start()
        theirs.close()
        self.process, self._conn, self._active = process, ours, True
        self._reader = threading.Thread(target=self._read, args=(request, ours, process), name="bench-gui-pipe",
                                        daemon=True)
        self._reader.start()

    def wait(self, timeout: float | None = None) -> bool:
        """Join the reader (and so the child); True when the campaign has ended."""
        if self._reader is not None:
            self._reader.join(timeout)
        return not (self._reader is not None and self._reader.is_alive())

    def shutdown(self, timeout: float = 30.0) -> None:
        """Abort a running campaign and join its process; kill it if it does not end in ``timeout``."""
        if self.process is None:
            return
        self.abort()
        if not self.wait(timeout) and self.process.is_alive():
            self.process.kill()
            self.wait(EXIT_WAIT_S)

    # --- operator's commands (GUI thread; a write on the pipe, no wait) ---------------------------------
    def pause(self) -> None:
        self._send("pause")

    def resume(self) -> None:
        self._send("resume")

    def stop(self) -> None:
        """Safe stop: the current step finishes, clean-up runs, no quick stop."""
        self._send("stop")

    def abort(self) -> None:
        """Quick stop now (the child calls engine.abort at once), then clean-up. The table is then held
        quick-stopped (:attr:`quick_stopped`) until the operator enables it again."""
        if self.running and self.quick_stopped is None:
            self.quick_stopped = "aborted by the operator"
        self._send("abort")

    def _answer_power(self, text: str) -> None:
        """The child's power question, on the GUI thread: the dialog, its answer back to the child."""
        done = self.ask(text)
        if self.running:
            try:
                self._conn.send(PowerAnswer(done))
            except OSError:
                pass

    def _send(self, command: str) -> None:
        if not self.running:
            return
        try:
            self._conn.send(command)
        except OSError:  # the child is gone; the reader reports how it ended
            pass

    # --- reader thread ----------------------------------------------------------------------------------
    def _read(self, request: CampaignRequest, conn: Any, process: multiprocessing.process.BaseProcess) -> None:
        end: Finished | Failed | None = None
        last_error = ""
        try:
            while end is None:
                message = conn.recv()
                if isinstance(message, Batch):
                    last_error = self._take(message) or last_error
                elif isinstance(message, Opened):
                    self.station_opened = True
                    self.opened.emit(message.identity)
                elif isinstance(message, PowerQuestion):
                    self.power_asked.emit(message.text)
                else:
                    end = message
        except (EOFError, OSError):
            pass  # the child closed the pipe: it ended or died
        except Exception as exc:  # a message that cannot be read is the child's last word
            last_error = f"{type(exc).__name__}: {exc}"
        conn.close()
        process.join(EXIT_WAIT_S)
        if process.is_alive():
            process.kill()
            process.join()
        self._active = False
        if isinstance(end, Finished):
            self.outcome, self.view = end.outcome, end.view or self.view
            self.finished.emit(end.outcome)
            if end.outcome.results is not None and request.render_report:
                render_in_thread(end.outcome.directory, self.report_ready, self.log)
        elif isinstance(end, Failed):
            self.failed.emit(end.text)
        else:
            where = f" in {request.out}" if request.out is not None else ""
            self.failed.emit(f"the campaign process died (exit code {process.exitcode}); last error: "
                             f"{last_error or 'none reported'}; what it recorded stays on disk{where}")

    def _take(self, batch: Batch) -> str:
        """A batch into the feed and the signals; the last error line it held, if any."""
        self.feed.extend(batch.attitude, batch.raw)
        if batch.view is not None:
            self.view = batch.view
        last_error = ""
        for event in batch.events:
            if isinstance(event, StateChanged):
                self.state = event.state
                if event.state is State.ABORTING and self.quick_stopped is None:
                    self.quick_stopped = event.detail or "aborted"
            elif isinstance(event, LogLine) and event.level == "error" and event.text.strip():
                last_error = event.text.strip().splitlines()[-1]  # a traceback's last line says what
            self.event.emit(event)
        return last_error


REPORT_LOG = "report.log"
"""Beside the report in the record: what the renderer (WeasyPrint, fontTools) said while rendering it."""
RENDERER_LOGGERS = ("weasyprint", "fontTools")
"""Loggers whose warnings ("Anchor defined twice: 'DejaVuSans-3'", twenty a report) are no news for the operator:
they go to the record's REPORT_LOG, never to the log pane."""


@contextlib.contextmanager
def report_log(directory: Path) -> Iterator[Path]:
    """While rendering ``directory``'s report on this thread: the renderer's logging into its REPORT_LOG."""
    path = directory / REPORT_LOG
    handler = logging.FileHandler(path, encoding="utf-8", delay=True)
    handler.setFormatter(logging.Formatter("%(asctime)s %(name)s %(levelname)s: %(message)s"))
    thread = threading.get_ident()
    handler.addFilter(lambda record: record.thread == thread)  # another render at the same time logs to its own
    loggers = [logging.getLogger(name) for name in RENDERER_LOGGERS]
    for logger in loggers:
        logger.addHandler(handler)
    try:
        yield path
    finally:
        for logger in loggers:
            logger.removeHandler(handler)
        handler.close()


def render_in_thread(directory: Path, ready: Any, log: Any) -> threading.Thread:
    """Render a record's report off the GUI thread; ``ready.emit(pdf path)`` or ``log.emit('error', …)``."""
    def render() -> None:
        try:
            from bench.reports import render_report  # WeasyPrint and matplotlib: loaded only when needed

            with report_log(directory):
                html, pdf = render_report(directory)
            ready.emit(str(pdf))
        except ConfigError as exc:
            log.emit("error", f"report: {exc}")
        except Exception as exc:
            log.emit("error", f"report of {directory} failed: {type(exc).__name__}: {exc}")

    thread = threading.Thread(target=render, name="bench-gui-report", daemon=True)
    thread.start()
    return thread
