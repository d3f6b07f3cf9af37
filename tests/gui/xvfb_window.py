"""Run under Xvfb by test_xvfb.py: the real main window on the X server, the screen grabbed into a PNG.

Usage: python xvfb_window.py OUT.png HISTORY.sqlite
"""

import sys
import time
from pathlib import Path

from PyQt6.QtWidgets import QApplication

from bench.gui.window import GuiSettings, MainWindow


def main() -> int:
    out, history = Path(sys.argv[1]), Path(sys.argv[2])
    app = QApplication(sys.argv[:1])
    window = MainWindow(GuiSettings(history=history, connect=False, render_reports=False))
    window.show()
    window.raise_()
    end = time.monotonic() + 2.0
    while time.monotonic() < end:  # let the window manager-less X server map and paint it
        app.processEvents()
        time.sleep(0.01)
    shot = window.screen().grabWindow(0)  # the X screen itself, not the widget's own rendering
    ok = shot.save(str(out))
    print(app.platformName(), shot.width(), shot.height(), window.isVisible())
    window.shutdown()
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
