"""Real-window screenshots: the main window at 1600x1000 on an X server (Xvfb, xcb platform), not offscreen,
on the embedded simulated station with live data; kept in reports/test-artifacts/gui/ and looked at."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from PyQt6.QtGui import QImage

HERE = Path(__file__).parent
TABS = ("live", "station", "history")


@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="xvfb-run is not installed "
                    "(scripts/install-system-packages)")
def test_the_main_window_on_a_real_x_server(artifacts, tmp_path, qapp):
    shots = [artifacts / f"xvfb-{i + 1}-{name}.png" for i, name in enumerate(TABS)]
    for shot in shots:
        shot.unlink(missing_ok=True)
    env = {k: v for k, v in os.environ.items() if k != "QT_QPA_PLATFORM"}
    env["QT_QPA_PLATFORM"] = "xcb"
    done = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24", sys.executable,
                           str(HERE / "xvfb_tour.py"), str(artifacts), str(tmp_path / "history.sqlite")],
                          capture_output=True, text=True, timeout=180, env=env, cwd=HERE.parents[1])
    assert done.returncode == 0, done.stderr
    lines = done.stdout.split("\n")
    assert lines[-2].split() == ["xcb", "True"]
    assert [line.split() for line in lines[:3]] == [[name, "1600", "1000"] for name in TABS]
    for shot in shots:
        image = QImage(str(shot))
        assert not image.isNull() and (image.width(), image.height()) == (1600, 1000)
        colours = {image.pixel(x, y) for x in range(0, 1600, 37) for y in range(0, 1000, 29)}
        assert len(colours) > 5                                   # a painted window, not a blank screen
