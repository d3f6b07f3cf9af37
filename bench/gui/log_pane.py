"""The log pane: engine log lines, station messages and Python logging, newest last, bounded."""

from __future__ import annotations

import logging
import time

from PyQt6.QtCore import QObject, pyqtSignal
from PyQt6.QtGui import QFont
from PyQt6.QtWidgets import QPlainTextEdit

MAX_LINES = 5000


class LogPane(QPlainTextEdit):
    def __init__(self, parent=None) -> None:  # noqa: ANN001
        super().__init__(parent)
        self.setReadOnly(True)
        self.setMaximumBlockCount(MAX_LINES)
        self.setFont(QFont("monospace", 9))
        self.setObjectName("log")

    def add(self, level: str, text: str) -> None:
        """One entry (GUI thread; other threads reach it through a signal)."""
        stamp = time.strftime("%H:%M:%S")
        prefix = "" if level == "info" else f"{level.upper()}: "
        bar = self.verticalScrollBar()
        following = bar.value() >= bar.maximum() - 2  # the operator scrolled up to read: stay there
        self.appendPlainText(f"{stamp}  {prefix}{text}")
        if following:
            bar.setValue(bar.maximum())


class _Relay(QObject):
    line = pyqtSignal(str, str)


class QtLogHandler(logging.Handler):
    """Python logging records (warnings and up, from any thread) into a :class:`LogPane`."""

    def __init__(self, pane: LogPane, level: int = logging.WARNING, quiet: tuple[str, ...] = ()) -> None:
        super().__init__(level)
        self.relay = _Relay()
        self.relay.line.connect(pane.add)
        self.quiet = quiet
        """Loggers (and their children) kept out of the pane (a report renderer's font warnings: its own file)."""
        self.addFilter(lambda record: not any(record.name == q or record.name.startswith(q + ".") for q in quiet))

    def emit(self, record: logging.LogRecord) -> None:
        try:
            self.relay.line.emit(record.levelname.lower(), f"{record.name}: {record.getMessage()}")
        except RuntimeError:  # the pane is gone (window closed)
            pass
