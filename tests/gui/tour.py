"""The operator's day in screenshots, run by test_tour.py (under Xvfb when it is installed, else offscreen): the real
main window on the embedded simulated station, each stage grabbed at 1600x1000 and at 1024x700.

Stages: idle and connected, the confirm dialog, running, paused, finished, the history, safe-stopped,
aborted (the Procedure and the Station tab, quick-stopped), and a window started with --no-connect.

Usage: python tour.py OUT_DIR WORK_DIR
Prints one line per screenshot: ``stage width height``, and last ``platform done``.
"""

import sys
import time
from pathlib import Path

from PyQt6.QtCore import Qt
from PyQt6.QtGui import QImage
from PyQt6.QtWidgets import QApplication, QMessageBox

from bench.engine.events import State
from bench.gui.window import GuiSettings, MainWindow

SIZES = ((1600, 1000), (1024, 700))
NO_DITHER = Qt.ImageConversionFlag.ThresholdDither | Qt.ImageConversionFlag.AvoidDither
"""A palette without dithering: the screenshots stay small enough to keep in docs/figures/gui/."""
SERIAL = "SIM-PAPER-0001"


class Tour:
    def __init__(self, app: QApplication, out: Path, work: Path) -> None:
        self.app, self.out, self.work = app, out, work
        self.window = self._window(connect=True)

    def _window(self, connect: bool) -> MainWindow:
        settings = GuiSettings(history=self.work / "history.sqlite", records=self.work / "records", connect=connect,
                               render_reports=False, idle_speed=20.0)
        window = MainWindow(settings)
        window.move(0, 0)
        window.show()
        return window

    def pump(self, seconds: float, until=lambda: False) -> bool:  # noqa: ANN001
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.app.processEvents()
            if until():
                return True
            time.sleep(0.01)
        return until()

    def shoot(self, stage: str, tab: int | None = None, window: MainWindow | None = None,
              dialog: QMessageBox | None = None) -> None:
        """The window (and any dialog over it) at each size, from the screen itself on a real X server."""
        window = window or self.window
        if tab is not None:
            window.tabs.setCurrentIndex(tab)
        for width, height in SIZES:
            window.resize(width, height)
            self.pump(0.6)
            if dialog is not None:  # over the middle of the window, as a window manager would put it
                dialog.move((width - dialog.width()) // 2, (height - dialog.height()) // 2)
                self.pump(0.3)
            if self.app.platformName() == "xcb":
                shot = window.screen().grabWindow(0, 0, 0, width, height)
            else:
                shot = window.grab()
            image = shot.toImage().convertToFormat(QImage.Format.Format_Indexed8, NO_DITHER)  # small PNGs
            path = self.out / f"{stage}-{width}x{height}.png"
            if not image.save(str(path)):
                raise SystemExit(f"could not save {path}")
            print(stage, shot.width(), shot.height(), flush=True)
        window.resize(*SIZES[0])

    def confirm_with_a_shot(self, text: str) -> bool:
        """The operator's confirmation as a real dialog over the window, grabbed, then answered yes."""
        box = QMessageBox(QMessageBox.Icon.Question, "Confirm", text,
                          QMessageBox.StandardButton.Yes | QMessageBox.StandardButton.No, self.window)
        box.open()
        self.shoot("02-confirm-dialog", dialog=box)
        box.done(QMessageBox.StandardButton.Yes.value)
        return True

    def start(self, runs: int, confirm=None) -> None:  # noqa: ANN001
        panel = self.window.procedure
        self.pump(60, lambda: panel.start_button.isEnabled())
        panel.picker.setCurrentText("run_to_run")
        panel.form.set_value("runs", runs)
        panel.form.set_value("average_s", 20)
        panel.serial.setText(SERIAL)
        panel.operator.setText("A. Operator")
        self.window.station.confirm = confirm or (lambda text: True)
        self.pump(60, lambda: panel.start_button.isEnabled())
        panel.start_button.click()
        self.pump(120, lambda: self.window.controller.state is State.RUNNING and panel.steps.count() >= 2)

    def ended(self) -> bool:
        return self.pump(180, lambda: not self.window.controller.running and self.window.procedure.verdict)

    def run(self) -> None:
        window, panel = self.window, self.window.procedure
        self.pump(60, lambda: window.live.readouts["stage"].text() == "operational" and window.live.raw.count > 300)
        self.shoot("01-idle-connected", tab=0)
        self.start(6, confirm=self.confirm_with_a_shot)
        self.shoot("03-running", tab=0)
        panel.pause_button.click()
        self.pump(120, lambda: window.controller.state is State.PAUSED)
        self.shoot("04-paused", tab=0)
        panel.resume_button.click()
        self.ended()
        self.shoot("05-finished", tab=0)
        self.start(2)  # a second finished campaign: the history charts the unit
        self.ended()
        self.start(6)
        panel.stop_button.click()
        self.pump(5, lambda: panel.state_kind == "stopping")
        self.shoot("07-safe-stopping", tab=1)
        self.ended()
        self.shoot("08-safe-stopped", tab=0)
        self.pump(60, lambda: panel.start_button.isEnabled())
        self.start(6)
        panel.abort_button.click()
        self.ended()
        self.shoot("09-aborted-quick-stopped", tab=0)
        self.shoot("10-quick-stopped-station", tab=1)
        window.history.table.selectRow(1)
        self.shoot("06-history", tab=2)
        window.shutdown()
        window.close()
        offline = self._window(connect=False)
        self.pump(1.0)
        self.shoot("11-no-connect", tab=0, window=offline)
        offline.shutdown()


def main() -> int:
    out, work = Path(sys.argv[1]), Path(sys.argv[2])
    out.mkdir(parents=True, exist_ok=True)
    app = QApplication(sys.argv[:1])
    Tour(app, out, work).run()
    print(app.platformName(), "done")
    return 0


if __name__ == "__main__":
    sys.exit(main())
