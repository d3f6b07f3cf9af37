"""The operator's day in screenshots (tour.py): every stage at 1600x1000 and 1024x700, on a real X server
(Xvfb, xcb platform) when xvfb-run is installed, else on the offscreen platform. The PNGs land in
reports/test-artifacts/gui/tour/ (docs/figures/gui/ keeps the ones looked at for docs/gui.md)."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

from PyQt6.QtGui import QImage

from tour import SIZES

HERE = Path(__file__).parent
STAGES = ("01-idle-connected", "02-confirm-dialog", "03-running", "04-paused", "05-finished", "07-safe-stopping",
          "08-safe-stopped", "09-aborted-quick-stopped", "10-quick-stopped-station", "06-history", "11-no-connect")


def test_every_stage_of_the_operators_day_is_rendered_at_both_sizes(artifacts, tmp_path, qapp):
    out = artifacts / "tour"
    shutil.rmtree(out, ignore_errors=True)
    env = {k: v for k, v in os.environ.items() if k != "QT_QPA_PLATFORM"}
    command = [sys.executable, str(HERE / "tour.py"), str(out), str(tmp_path)]
    if shutil.which("xvfb-run"):
        env["QT_QPA_PLATFORM"] = "xcb"
        command = ["xvfb-run", "-a", "-s", "-screen 0 1600x1000x24", *command]
    else:
        env["QT_QPA_PLATFORM"] = "offscreen"
    done = subprocess.run(command, capture_output=True, text=True, timeout=600, env=env, cwd=HERE.parents[1])
    assert done.returncode == 0, done.stderr[-3000:]
    lines = done.stdout.strip().split("\n")
    assert lines[-1] == f"{env['QT_QPA_PLATFORM']} done"
    expected = [[stage, str(w), str(h)] for stage in STAGES for w, h in SIZES]
    assert [line.split() for line in lines[:-1]] == expected
    for stage in STAGES:
        for width, height in SIZES:
            image = QImage(str(out / f"{stage}-{width}x{height}.png"))
            assert (image.width(), image.height()) == (width, height), stage
            colours = {image.pixel(x, y) for x in range(0, width, 37) for y in range(0, height, 29)}
            assert len(colours) > 5, stage                       # a painted window, not a blank screen
