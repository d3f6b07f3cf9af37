"""History tests: offscreen Qt for the GUI's history panel (set before pytest-qt makes the QApplication)."""

import os

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
