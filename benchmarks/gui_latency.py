"""Benchmark: the GUI's event-loop latency while the live plots update at 100 Hz.

Three phases in one main window (offscreen by default; ``--platform xcb`` under a real X server):
1. ``idle``: the idle simulated station at real time (in the GUI's process), raw output at 100 Hz and
   attitude at 10 Hz;
2. ``campaign``: a run-to-run campaign from the GUI (in its child process: an unthrottled simulated
   station, thousands of attitude messages a second over the pipe) while the raw plots are fed
   100 rows/s of synthetic raw data too, so that all three plots redraw on every 10-ms tick;
3. ``loaded``: phase 2 again while a second, longer campaign runs in another process (``bench run``'s
   ``run_campaign``, its own history and NVM), so that the 2 cores are busy.
A 5-ms probe timer measures how late the event loop runs it: latency = gap between two probes - 5 ms.
Prints figures; asserts nothing. Target (issue 7): event-loop latency under 50 ms.
Run: .venv/bin/python benchmarks/gui_latency.py [--runs N] [--idle-s S] [--phases idle,campaign,loaded]
     [--platform offscreen|xcb]
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

PROBE_MS = 5


class Probe:
    def __init__(self) -> None:
        from PyQt6.QtCore import Qt, QTimer

        self.gaps: list[float] = []
        self._last: float | None = None
        self.timer = QTimer()
        self.timer.setTimerType(Qt.TimerType.PreciseTimer)
        self.timer.timeout.connect(self._tick)

    def start(self) -> None:
        self.gaps, self._last = [], None
        self.timer.start(PROBE_MS)

    def stop(self) -> np.ndarray:
        self.timer.stop()
        return np.maximum(np.array(self.gaps) - PROBE_MS / 1000.0, 0.0) * 1000.0

    def _tick(self) -> None:
        now = time.perf_counter()
        if self._last is not None:
            self.gaps.append(now - self._last)
        self._last = now


def timed_ticks(panel) -> list[float]:  # noqa: ANN001
    """Wrap the live panel's tick to time each redraw."""
    durations: list[float] = []
    tick = panel.tick

    def timed() -> None:
        start = time.perf_counter()
        tick()
        durations.append((time.perf_counter() - start) * 1000.0)

    panel.timer.timeout.disconnect()
    panel.timer.timeout.connect(timed)
    return durations


def report(name: str, latency: np.ndarray, ticks: list[float], seconds: float, drawn: int, cpu_s: float) -> None:
    print(f"{name}: {seconds:.1f} s wall, {len(latency)} probes, GUI process CPU {100 * cpu_s / seconds:.0f}%")
    print(f"  event-loop latency: max {latency.max():.1f} ms, p99 {np.percentile(latency, 99):.1f} ms, "
          f"median {np.median(latency):.2f} ms")
    print(f"  plot ticks: {len(ticks) / seconds:.0f}/s, redraw max {max(ticks):.1f} ms, mean {np.mean(ticks):.2f} ms; "
          f"{drawn / seconds:.0f} samples/s plotted")


def synthetic_raw(feed, stop: threading.Event) -> None:  # noqa: ANN001
    t = 0.0
    while not stop.is_set():
        for _ in range(10):
            t += 0.01
            feed._raw.append((t, 0.004 * math.sin(t), 0.002, -0.003, 0.01 * math.cos(t), 0.0, -9.81))
        time.sleep(0.1)


def background_campaign(tmp: Path, runs: int) -> subprocess.Popen:
    """A second campaign in a process of its own: the CPU load of another ``bench run``."""
    code = ("import sys; from pathlib import Path; from bench.campaign.runner import run_campaign; "
            "from bench.station import DEFAULT_STATION; "
            "run_campaign('run_to_run', DEFAULT_STATION, assignments=[f'runs={sys.argv[1]}'], "
            "out=Path(sys.argv[2]) / 'background', history=Path(sys.argv[2]) / 'background.sqlite')")
    env = {**os.environ, "BENCH_SIM_NVM": str(tmp / "nvm-background")}
    return subprocess.Popen([sys.executable, "-c", code, str(runs), str(tmp)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=26)
    parser.add_argument("--idle-s", type=float, default=10.0)
    parser.add_argument("--phases", default="idle,campaign,loaded")
    parser.add_argument("--platform", default="offscreen")
    args = parser.parse_args()
    phases = args.phases.split(",")
    os.environ["QT_QPA_PLATFORM"] = args.platform
    from PyQt6.QtWidgets import QApplication

    from bench.gui.window import GuiSettings, MainWindow

    app = QApplication([])
    with tempfile.TemporaryDirectory() as tmp:
        os.environ.setdefault("BENCH_SIM_NVM", str(Path(tmp) / "nvm"))
        window = MainWindow(GuiSettings(history=Path(tmp) / "history.sqlite", records=Path(tmp) / "records",
                                        connect=True, render_reports=False))
        window.show()
        probe = Probe()
        ticks = timed_ticks(window.live)

        def spin(until, limit_s: float) -> None:  # noqa: ANN001
            end = time.monotonic() + limit_s
            while not until() and time.monotonic() < end:
                app.processEvents()
                time.sleep(0.001)

        spin(lambda: window.connection.is_open, 30)
        spin(lambda: window.live.raw.count > 0, 10)
        if "idle" in phases:
            ticks.clear()
            drawn0 = window.live.samples_drawn
            probe.start()
            start, cpu0 = time.monotonic(), time.process_time()
            spin(lambda: False, args.idle_s)
            report("idle station at 1x, raw 100 Hz", probe.stop(), ticks, time.monotonic() - start,
                   window.live.samples_drawn - drawn0, time.process_time() - cpu0)

        def campaign(name: str) -> None:
            panel = window.procedure
            spin(lambda: window.connection.is_open and panel.start_button.isEnabled(), 30)  # reopened after the last
            panel.picker.setCurrentText("run_to_run")
            panel.form.set_value("runs", args.runs)
            panel.serial.setText("SIM-PAPER-0001")
            stop = threading.Event()
            feeder = threading.Thread(target=synthetic_raw, args=(window.feed, stop), daemon=True)
            ticks.clear()
            drawn0 = window.live.samples_drawn
            probe.start()
            start, cpu0 = time.monotonic(), time.process_time()
            assert panel.request_start(), panel.message.text()
            feeder.start()
            spin(lambda: panel.verdict is not None, 600)
            seconds = time.monotonic() - start
            stop.set()
            latency = probe.stop()
            outcome = window.controller.outcome
            report(f"{name}: run_to_run campaign ({args.runs} runs) + synthetic raw 100 rows/s", latency, ticks,
                   seconds, window.live.samples_drawn - drawn0, time.process_time() - cpu0)
            if outcome is not None:
                print(f"  campaign: {panel.verdict}, {outcome.unit_seconds / 3600:.1f} h of unit time in "
                      f"{seconds:.0f} s ({outcome.unit_seconds / seconds:.0f}x)")

        if "campaign" in phases:
            campaign("campaign")
        if "loaded" in phases:
            background = background_campaign(Path(tmp), 4 * args.runs)
            try:
                campaign("loaded, a second campaign in another process")
                print(f"  load average {os.getloadavg()[0]:.1f}; background campaign "
                      f"{'still running' if background.poll() is None else 'ended early'}")
            finally:
                background.terminate()
                background.wait(30)
        window.shutdown()

if __name__ == "__main__":
    main()
