"""``bench gui``: the QApplication, the main window, and errors that reach the log pane, not a dialog."""

from __future__ import annotations

import logging
import sys
import traceback

from PyQt6.QtWidgets import QApplication

from bench.checked_toml import ConfigError
from bench.gui.campaign import RENDERER_LOGGERS
from bench.gui.log_pane import QtLogHandler
from bench.gui.window import GuiSettings, MainWindow


def install_excepthook(window: MainWindow) -> None:
    """An exception escaping a slot is shown in the log pane and the status bar (PyQt6 would abort)."""
    def hook(kind, value, tb) -> None:  # noqa: ANN001
        if isinstance(value, ConfigError):
            text = str(value)
        else:
            text = f"{kind.__name__}: {value}"
            logging.getLogger("bench.gui").debug("".join(traceback.format_exception(kind, value, tb)))
        window.log.add("error", text)
        window.statusBar().showMessage(text, 15000)
    sys.excepthook = hook


def run_gui(settings: GuiSettings, argv: list[str] | None = None) -> int:
    app = QApplication.instance() or QApplication(argv or sys.argv[:1])
    app.setApplicationName("bench")
    window = MainWindow(settings)
    logging.getLogger().addHandler(QtLogHandler(window.log, quiet=RENDERER_LOGGERS))
    install_excepthook(window)
    window.show()
    return app.exec()
