"""The session's CAN traffic, both directions, reads back from its ASC or BLF log."""

from __future__ import annotations

import math
import re
import time

import can
import pytest

from bench.station import load_station
from bench.backends import open_table

from turntable_helpers import STATIONS


@pytest.mark.parametrize("suffix", [".asc", ".blf"])
def test_can_log_reads_back_with_the_session_frames(tmp_path, suffix):
    path = tmp_path / f"session{suffix}"
    opened = time.time()
    with open_table(load_station(STATIONS / "sim.toml"), path) as table:
        table.move_to(outer=math.radians(5))
    cycles, sent, closed = table.master.cycle, table.master.recorder.sent, time.time()
    frames = list(can.LogReader(str(path)))
    ids = [msg.arbitration_id for msg in frames]
    node_ids = [axis.node_id for axis in table.station.axes]
    assert ids.count(0x80) == pytest.approx(cycles, abs=2)  # every SYNC the master sent
    assert sum(not msg.is_rx for msg in frames) == sent
    assert ids.count(0x000) >= 2  # NMT reset communication and start (and pre-operational at close)
    for node in node_ids:
        assert 0x700 + node in ids  # boot-up and heartbeats
        assert 0x600 + node in ids and 0x580 + node in ids  # SDO both ways
        assert 0x180 + node in ids and 0x200 + node in ids  # TPDO 1 in, RPDO 1 out
    rx_directions = {msg.arbitration_id: msg.is_rx for msg in frames}
    assert rx_directions[0x80] is False and rx_directions[0x181] is True
    # Frames carry their bus times (logged in the order the master handled them; the ASC
    # reader gives them relative to the start of the measurement, BLF absolute).
    times = [msg.timestamp for msg in frames]
    assert 0.0 < max(times) - min(times) <= closed - opened


def test_the_can_log_is_flushed_at_a_fault_and_ends_with_a_marker(tmp_path):
    path = tmp_path / "fault.asc"
    with open_table(load_station(STATIONS / "sim.toml"), path) as table:
        table.master.trip("inner", "injected for the test")
        text = path.read_text()  # the file as a crash right now would leave it
        assert "bench: fault latched: axis inner: injected for the test" in text
        assert re.search(r" 203\s+Tx\s+d 6 02 00", text)  # the quick stop (RPDO 1 of node 3) is in the file too
    lines = path.read_text().splitlines()
    assert any("bench: end of log, closed after fault: axis inner: injected for the test" in line for line in lines[-3:])
