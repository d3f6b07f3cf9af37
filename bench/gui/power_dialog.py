"""The operator's power prompt in the GUI: "switch the unit off / on", confirmed or declined.

``ask_operator(parent, text)`` is an ``Ask`` for :class:`bench.power.operator.OperatorPower`; it must
run on the GUI thread (a campaign in another thread or process asks through the front end's relay).
"""

from __future__ import annotations

import threading

from PyQt6.QtCore import QObject, Qt, pyqtSignal
from PyQt6.QtWidgets import QMessageBox, QWidget

TITLE = "Unit power"


def ask_operator(parent: QWidget | None, text: str) -> bool:
    """A modal question: Ok once the operator has done it, Abort to stop the campaign."""
    box = QMessageBox(QMessageBox.Icon.Question, TITLE, text,
                      QMessageBox.StandardButton.Ok | QMessageBox.StandardButton.Abort, parent)
    box.setDefaultButton(QMessageBox.StandardButton.Ok)
    return box.exec() == QMessageBox.StandardButton.Ok


class GuiAsk(QObject):
    """An ``Ask`` callable from any thread: the question is shown on the GUI thread, the caller waits
    for the operator's answer (a campaign thread blocks in ``restart()`` meanwhile, as it should)."""

    _asked = pyqtSignal(str)

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__()
        self._parent = parent
        self._answer = False
        self._answered = threading.Event()
        self._asked.connect(self._show, Qt.ConnectionType.QueuedConnection)

    def __call__(self, text: str) -> bool:
        self._answered.clear()
        self._asked.emit(text)
        self._answered.wait()
        return self._answer

    def _show(self, text: str) -> None:
        self._answer = ask_operator(self._parent, text)
        self._answered.set()
