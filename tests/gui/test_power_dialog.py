"""Run-to-run's power cycle on the NMEA unit confirmed by the operator in the GUI dialog (offscreen Qt)."""

import os

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

import threading  # noqa: E402

from PyQt6.QtWidgets import QApplication, QMessageBox  # noqa: E402

from bench.gui.power_dialog import TITLE, GuiAsk  # noqa: E402
import pytest  # noqa: E402

from bench.sim.unit.static_run import alignment_seconds  # noqa: E402
from tests.unit_drivers.test_nmea_unit import UNIT, aligned, aligned_heading, served  # noqa: E402


def answer_dialogs(qtbot, answers: list[bool], seen: list[str]):  # noqa: ANN001, ANN201
    """Click the power dialog's Ok (True) or Abort (False) each time one is shown."""
    def click() -> None:
        box = next((w for w in QApplication.topLevelWidgets() if isinstance(w, QMessageBox) and w.isVisible()
                    and w.windowTitle() == TITLE), None)
        if box is None or not answers:
            return
        seen.append(box.text())
        button = QMessageBox.StandardButton.Ok if answers.pop(0) else QMessageBox.StandardButton.Abort
        qtbot.wait(250)   # the operator takes a moment (the bench wants at least off_s off)
        box.button(button).click()

    from PyQt6.QtCore import QTimer

    timer = QTimer()
    timer.timeout.connect(click)
    timer.start(50)
    return timer


def test_power_cycle_confirmed_in_the_gui_dialog(qtbot):
    unit = served("operator")
    try:
        driver = unit.open_unit(ask=GuiAsk())
        try:
            aligned_heading(driver, 5.0)
            seen: list[str] = []
            timer = answer_dialogs(qtbot, [True, True], seen)
            worker = threading.Thread(target=driver.restart)
            worker.start()
            qtbot.waitUntil(lambda: not worker.is_alive(), timeout=30_000)
            timer.stop()
            assert "Switch the unit OFF" in seen[0] and "switch the unit ON" in seen[1]
            assert driver.power_cycles[0].source == "operator" and driver.power_cycles[0].off_s >= 0.2
            assert unit.server.power_ons == 1
            _, realigned_at = aligned(driver, 5.0)
            assert realigned_at - driver.powered_on_s == pytest.approx(alignment_seconds(UNIT), abs=0.15)
        finally:
            driver.shutdown()
    finally:
        unit.stop()
