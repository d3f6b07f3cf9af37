"""GUI tests: offscreen Qt, a window on the embedded simulated station, temporary history and records,
screenshots of the main states under reports/test-artifacts/gui/."""

import os

os.environ["QT_QPA_PLATFORM"] = "offscreen"  # before pytest-qt makes the QApplication

from pathlib import Path  # noqa: E402

import pytest  # noqa: E402

from bench.station import REPO_ROOT  # noqa: E402

ARTIFACTS = REPO_ROOT / "reports" / "test-artifacts" / "gui"


@pytest.fixture
def artifacts() -> Path:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS


@pytest.fixture
def make_window(qtbot, tmp_path):
    """``make_window(**settings)``: a shown main window, connected to the embedded simulated station unless
    ``connect=False`` or another station is named; shut down (campaign aborted, station closed) after."""
    from bench.gui.window import GuiSettings, MainWindow

    windows = []

    def make(**overrides):
        settings = GuiSettings(history=tmp_path / "history.sqlite", records=tmp_path / "records", connect=True,
                               render_reports=False)
        for key, value in overrides.items():
            setattr(settings, key, value)
        window = MainWindow(settings)
        window.station.confirm = lambda text: True  # the operator says yes (tests that refuse replace it)
        qtbot.addWidget(window)
        window.show()
        windows.append(window)
        if settings.connect and "station" not in overrides:  # Start needs the station connected
            qtbot.waitUntil(lambda: window.connection.is_open and window.procedure.start_button.isEnabled(),
                            timeout=30_000)
        return window

    yield make
    for window in windows:
        window.shutdown()

