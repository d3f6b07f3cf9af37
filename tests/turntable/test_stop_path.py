"""The stop path depends on nothing else: a full disk under the CAN log skips no frame and no axis, becomes a latched
fault naming the disk, and the fault claims only the stop the drives confirmed."""

from __future__ import annotations

import errno
import math
import threading

import pytest

from bench.station import load_station
from bench.backends import open_table
from bench.turntable import TurntableFault

from turntable_helpers import STATIONS

QUICK_STOP = 0x0002


class FullDisk:
    """A log file whose every write and flush fails as on a full disk (ENOSPC), counting the attempts."""

    def __init__(self, file) -> None:  # noqa: ANN001
        self._file = file
        self.attempts = 0

    def _full(self, *args: object) -> None:
        self.attempts += 1
        raise OSError(errno.ENOSPC, "No space left on device")

    write = flush = _full

    def __getattr__(self, name: str) -> object:
        return getattr(self._file, name)


def test_a_full_disk_under_the_can_log_stops_every_axis_and_names_the_disk(tmp_path):
    failures = []
    threading.excepthook, hook = (lambda args: failures.append(args)), threading.excepthook
    try:
        with open_table(load_station(STATIONS / "sim.toml"), tmp_path / "can.asc") as table:
            table.run_rate("outer", math.radians(30))
            table.run_rate("inner", math.radians(-20))
            before = len(table.master.recorder.recent)
            writer = table.master.recorder._writer
            writer.file = disk = FullDisk(writer.file)
            with pytest.raises(TurntableFault) as caught:
                table.master.wait_cycles(50)
            fault = caught.value
            assert fault.axis is None
            assert fault.cause.startswith(f"disk full: ") and f" MB free on {tmp_path}" in fault.cause, fault.cause
            assert fault.stop == "quick stop sent to 3 axes, 3 confirmed at rest", fault.stop
            assert disk.attempts >= 1
            sent = [m for m in list(table.master.recorder.recent)[before:] if not m.is_rx]
            node_ids = {axis.node_id for axis in table.station.axes}
            stopped = {m.arbitration_id - 0x200 for m in sent
                       if m.arbitration_id - 0x200 in node_ids and int.from_bytes(m.data[:2], "little") == QUICK_STOP}
            assert stopped == node_ids
            for name, reading in table.read().axes.items():
                assert reading.state == "SWITCH_ON_DISABLED", (name, reading.state)
                assert abs(reading.rate) < 1e-5, (name, reading.rate)
    finally:
        threading.excepthook = hook
    assert failures == []  # no thread died with a traceback (notifier, SYNC, heartbeat)


def test_every_axis_gets_its_quick_stop_when_one_send_fails(tmp_path):
    with open_table(load_station(STATIONS / "sim.toml"), tmp_path / "can.asc") as table:
        table.run_rate("outer", math.radians(30))
        table.run_rate("inner", math.radians(-20))
        middle = table.master.axes["middle"]

        def broken(word: int, target: int | None = None) -> None:
            raise OSError(errno.EIO, "transmit failed")
        middle.send_controlword = broken
        fault = table.master.fail(None, "test: a fault")
        assert fault.stop.startswith("quick stop sent to 2 of 3 axes, ")
        for name in ("outer", "inner"):
            reading = table.read().axes[name]
            assert reading.state == "SWITCH_ON_DISABLED" and abs(reading.rate) < 1e-5, (name, reading)
