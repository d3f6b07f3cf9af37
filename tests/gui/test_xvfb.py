"""One real-window screenshot: the main window on an X server (Xvfb, xcb platform), not offscreen."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from PyQt6.QtGui import QImage

HERE = Path(__file__).parent


@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="xvfb-run is not installed "
                    "(scripts/install-system-packages)")
def test_the_main_window_on_a_real_x_server(artifacts, tmp_path, qapp):
    out = artifacts / "9-xvfb-main-window.png"
    out.unlink(missing_ok=True)
    env = {k: v for k, v in os.environ.items() if k != "QT_QPA_PLATFORM"}
    env["QT_QPA_PLATFORM"] = "xcb"
    done = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1400x1000x24", sys.executable,
                           str(HERE / "xvfb_window.py"), str(out), str(tmp_path / "history.sqlite")],
                          capture_output=True, text=True, timeout=90, env=env, cwd=HERE.parents[1])
    assert done.returncode == 0, done.stderr
    platform, width, height, visible = done.stdout.split()[-4:]
    assert (platform, visible) == ("xcb", "True") and (int(width), int(height)) == (1400, 1000)
    image = QImage(str(out))
    assert not image.isNull() and image.width() == 1400
    colours = {image.pixel(x, y) for x in range(0, 1300, 37) for y in range(0, 900, 29)}
    assert len(colours) > 5                                       # a painted window, not a blank screen
