"""Run under Xvfb by test_xvfb.py: the real main window at 1600x1000 on the embedded simulated station,
each tab grabbed from the X screen into a PNG once it shows live data.

Usage: python xvfb_tour.py OUT_DIR HISTORY.sqlite
Prints one line per screenshot: ``name width height`` and, last, ``platform visible``.
"""

import sys
import time
from pathlib import Path

from PyQt6.QtWidgets import QApplication

from bench.gui.window import GuiSettings, MainWindow


def pump(app: QApplication, seconds: float, until=lambda: False) -> bool:  # noqa: ANN001
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        app.processEvents()
        if until():
            return True
        time.sleep(0.01)
    return until()


def main() -> int:
    out, history = Path(sys.argv[1]), Path(sys.argv[2])
    app = QApplication(sys.argv[:1])
    window = MainWindow(GuiSettings(history=history, connect=True, render_reports=False, idle_speed=20.0))
    window.resize(1600, 1000)
    window.show()
    window.raise_()
    pump(app, 60.0, lambda: window.live.readouts["stage"].text() not in ("–", "") and window.live.raw.count > 300)
    pump(app, 1.0)
    for index, name in enumerate(("live", "station", "history")):
        window.tabs.setCurrentIndex(index)
        pump(app, 0.8)
        shot = window.screen().grabWindow(0)  # the X screen itself, not the widget's own rendering
        path = out / f"xvfb-{index + 1}-{name}.png"
        if not shot.save(str(path)):
            return 1
        print(name, shot.width(), shot.height())
    print(app.platformName(), window.isVisible())
    window.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
