"""Benchmark: the GUI's event-loop latency while the live plots update at 100 Hz.

Two phases in one main window (offscreen by default; ``--platform xcb`` under a real X server):
1. the idle simulated station at real time, raw output at 100 Hz and attitude at 10 Hz;
2. a run-to-run campaign from the GUI (unthrottled simulated station, thousands of attitude messages
   a second) while the raw plots are fed 100 rows/s of synthetic raw data too, so that all three
   plots redraw on every 10-ms tick.
A 5-ms probe timer measures how late the event loop runs it: latency = gap between two probes - 5 ms.
Prints figures; asserts nothing. Target (issue 7): event-loop latency under 50 ms.
Run: .venv/bin/python benchmarks/gui_latency.py [--runs N] [--idle-s S] [--platform offscreen|xcb]
"""

from __future__ import annotations

import argparse
import math
import os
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


def report(name: str, latency: np.ndarray, ticks: list[float], seconds: float, drawn: int) -> None:
    print(f"{name}: {seconds:.1f} s wall, {len(latency)} probes")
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


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=26)
    parser.add_argument("--idle-s", type=float, default=10.0)
    parser.add_argument("--platform", default="offscreen")
    args = parser.parse_args()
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
        ticks.clear()
        drawn0 = window.live.samples_drawn
        probe.start()
        start = time.monotonic()
        spin(lambda: False, args.idle_s)
        report("idle station at 1x, raw 100 Hz", probe.stop(), ticks, time.monotonic() - start,
               window.live.samples_drawn - drawn0)

        panel = window.procedure
        panel.picker.setCurrentText("run_to_run")
        panel.form.set_value("runs", args.runs)
        panel.serial.setText("SIM-PAPER-0001")
        stop = threading.Event()
        feeder = threading.Thread(target=synthetic_raw, args=(window.feed, stop), daemon=True)
        ticks.clear()
        drawn0 = window.live.samples_drawn
        probe.start()
        start = time.monotonic()
        assert panel.request_start(), panel.message.text()
        feeder.start()
        spin(lambda: panel.verdict is not None, 600)
        seconds = time.monotonic() - start
        stop.set()
        latency = probe.stop()
        outcome = window.controller.outcome
        report(f"run_to_run campaign ({args.runs} runs) + synthetic raw 100 rows/s", latency, ticks, seconds,
               window.live.samples_drawn - drawn0)
        if outcome is not None:
            print(f"  campaign: {panel.verdict}, {outcome.unit_seconds / 3600:.1f} h of unit time in {seconds:.0f} s "
                  f"({outcome.unit_seconds / seconds:.0f}x)")
        window.shutdown()


if __name__ == "__main__":
    main()
