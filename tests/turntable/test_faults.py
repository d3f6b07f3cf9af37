"""Each injected fault quick-stops every axis (seen on the bus) and names the axis and the cause."""

from __future__ import annotations

import math
import re

import pytest

from bench.station import load_station
from bench.backends import open_table
from bench.turntable import SoftLimitError, TurntableFault

from turntable_helpers import STATIONS, edited_station

QUICK_STOP = 0x0002

CAUSES = {
    "emcy": r"EMCY 0x4310 \(drive over-temperature\)",
    "drive_fault": r"drive in FAULT .*error code 0x2310",
    "heartbeat_loss": r"heartbeat lost",
    "following_error": r"EMCY 0x8611 \(following error\)",
    "limit_switch": r"EMCY 0x8612 \(reference limit",
    "sdo_timeout": r"SDO time-out writing 0x60[0-9A-F]{2}",
    "sdo_abort": r"SDO abort writing 0x60[0-9A-F]{2}: Code 0x08000022",
}


def quick_stops_sent(table, node_ids, after_index):
    """Node ids that got an RPDO 1 with a quick-stop controlword among the frames sent after ``after_index``."""
    frames = table.master.recorder.sent_frames()[after_index:]
    return {msg.arbitration_id - 0x200 for msg in frames
            if msg.arbitration_id - 0x200 in node_ids and int.from_bytes(msg.data[:2], "little") == QUICK_STOP}


@pytest.mark.parametrize("kind", sorted(CAUSES))
def test_injected_fault_stops_every_axis_and_names_axis_and_cause(tmp_path, kind):
    with open_table(load_station(STATIONS / "sim.toml"), tmp_path / "can.asc") as table:
        table.run_rate("outer", math.radians(30))  # something moving when it happens
        before = len(table.master.recorder.sent_frames())
        table.simulation.inject("middle", kind)
        with pytest.raises(TurntableFault) as caught:
            table.master.wait_cycles(2)  # the injection lands at the next simulation step
            table.move_to(middle=math.radians(20), inner=math.radians(-10))  # needs SDO: mode, profile
        fault = caught.value
        assert fault.axis == "middle"
        assert str(fault).startswith("axis middle: ")
        assert fault.station_time > 0
        assert re.search(CAUSES[kind], fault.cause), fault.cause
        node_ids = {axis.node_id for axis in table.station.axes}
        assert quick_stops_sent(table, node_ids, before) == node_ids
        # Known state: every drive still talking has stopped driving, the outer one has stopped turning.
        for name, reading in table.read().axes.items():
            if not (kind == "heartbeat_loss" and name == "middle"):
                assert reading.state in ("SWITCH_ON_DISABLED", "FAULT"), (name, reading.state)
        assert abs(table.read().axes["outer"].rate) < 1e-5
        # Until reset, every command refuses with the same fault.
        with pytest.raises(TurntableFault) as again:
            table.move_to(outer=0.0)
        assert again.value is fault


@pytest.mark.parametrize("speed", ["0.0", "0.5"])
def test_heartbeat_loss_is_detected_within_three_periods_at_any_pace(tmp_path, speed):
    station = edited_station(tmp_path, replace={"speed = 0.0": f"speed = {speed}"})
    with open_table(station, tmp_path / "can.asc") as table:
        table.simulation.inject("inner", "heartbeat_loss")
        with pytest.raises(TurntableFault, match="axis inner: heartbeat lost") as caught:
            table.master.wait_cycles(100)
        injected_at = table.simulation.injected[-1][0]
        latency = caught.value.station_time - injected_at
        assert 0 < latency <= 3 * station.turntable.heartbeat_period


def test_scheduled_fault_from_the_station_file(tmp_path):
    station = edited_station(tmp_path, append='\n[simulation.fault]\naxis = "outer"\nkind = "limit_switch"\nat_s = 2.0\n')
    with open_table(station, tmp_path / "can.asc") as table:
        with pytest.raises(TurntableFault, match=r"axis outer: EMCY 0x8612") as caught:
            table.move_to(outer=math.radians(170))
        assert caught.value.station_time >= 2.0


def test_reset_after_a_fault_restores_a_working_table(table):
    table.simulation.inject("outer", "emcy")
    with pytest.raises(TurntableFault):
        table.move_to(outer=1.0)
    table.reset()
    result = table.move_to(outer=math.radians(45))
    assert math.degrees(result.angles[0]) == pytest.approx(45, abs=1 / 3600)


def test_soft_limit_violation_is_refused_before_any_frame(table):
    before = [msg for msg in table.master.recorder.sent_frames() if not sync_or_heartbeat(msg)]
    cycle = table.master.cycle
    with pytest.raises(SoftLimitError, match=r"turntable\.middle: target: expected a position within the travel "
                                             r"\[-95, 95\] deg, got 96"):
        table.move_to(outer=math.radians(10), middle=math.radians(96), inner=math.radians(5))
    with pytest.raises(SoftLimitError, match="rate"):
        table.move_to(outer=math.radians(10), rate=math.radians(90))
    table.master.wait_cycles(3)  # let any frame the refused commands might have sent reach the log
    after = [msg for msg in table.master.recorder.sent_frames() if not sync_or_heartbeat(msg)]
    assert table.master.cycle > cycle
    assert after == before  # only SYNC and the master's heartbeat went out: no SDO, no RPDO, no NMT command
    assert table.read().axes["outer"].position == pytest.approx(0.0, abs=1e-5)  # never moved


def sync_or_heartbeat(msg) -> bool:  # noqa: ANN001
    """The frames a master sends whatever it is told: SYNC (0x080) and its heartbeat (0x700 + node id)."""
    return msg.arbitration_id == 0x80 or 0x700 <= msg.arbitration_id < 0x780
