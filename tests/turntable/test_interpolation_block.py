"""Mode 7 in compiled blocks against the drive's own per-step path: the same motion, the same monitors."""

from __future__ import annotations

import math
import uuid

import can
import canopen
import numpy as np
import pytest

from bench.sim.table.drive import SimulatedDrive
from bench.turntable import cia402 as c
from bench.turntable.cia402 import PowerState

COUNTS_PER_REV = 2**23
DT = 1e-3
PERIOD = 0.01  # the interpolation period, s: one point per 10 steps
FIELDS = ("p", "v", "cmd", "cmd_v", "a", "x", "xd", "e", "ed")


@pytest.fixture
def buses():
    opened: list[can.BusABC] = []
    yield opened
    for bus in opened:
        bus.shutdown()


def _drive(buses: list) -> SimulatedDrive:
    buses.append(can.Bus(interface="virtual", channel=f"block-{uuid.uuid4().hex}", ignore_config=True))
    return SimulatedDrive(canopen.Network(buses[-1]), 1, COUNTS_PER_REV, 15.0, 0.0, np.random.default_rng(0))


def _write(drive: SimulatedDrive, index: int, subindex: int, value: int) -> None:
    entry = drive.node.object_dictionary[index]
    entry = entry[subindex] if subindex else entry
    drive.node.set_data(index, subindex, entry.encode_raw(value))


def _interpolating(buses: list, fe_window: int) -> SimulatedDrive:
    """A drive enabled in mode 7, interpolation started (bit 4), following-error window ``fe_window`` counts."""
    drive = _drive(buses)
    _write(drive, c.MODE, 0, c.INTERPOLATED_POSITION)
    _write(drive, c.FOLLOWING_ERROR_WINDOW, 0, fe_window)
    _write(drive, c.FOLLOWING_ERROR_TIMEOUT, 0, 20)
    _write(drive, c.POSITION_WINDOW, 0, 10)
    for word in (0x06, 0x07, 0x0F):
        _write(drive, c.CONTROLWORD, 0, word)
    drive.step(DT, DT)
    _write(drive, c.CONTROLWORD, 0, 0x0F | c.CW_NEW_SETPOINT)
    assert drive.ip_active and drive.state == PowerState.OPERATION_ENABLED
    return drive


def _state(drive: SimulatedDrive) -> tuple:
    servo = drive.servo
    drained = min(servo._steady, len(servo._window))  # at rest a drive skips the steps: its count stops there
    return (*(getattr(servo, name) for name in FIELDS), drained, drive.demand_done, drive.target,
            drive.in_window_since, drive.fe_since, drive.state, drive.following_error, len(drive.ip_buffer),
            drive.statusword())


@pytest.mark.parametrize(("fe_window", "faults"), [(0, False), (2000, True)])
def test_blocks_of_steps_give_the_per_step_motion_and_monitors(buses, fe_window, faults):
    """A 2 s oscillation of 30 deg fed ahead as the master does, the buffer running dry at the end; with a
    following-error window of 2000 counts the monitor trips mid-block and the quick stop follows step by step."""
    blocked, stepped = _interpolating(buses, fe_window), _interpolating(buses, fe_window)
    t = np.arange(1, 301) * PERIOD
    points = np.round(COUNTS_PER_REV / 12 * np.sin(2 * math.pi * t / 2.0) * np.minimum(t, 1.0)).astype(int)
    now, fed, tracks = DT, 0, []
    while now < 4.0:
        for _ in range(min(fed + 100, len(points)) - fed):  # the feeder keeps about a second ahead
            for drive in (blocked, stepped):
                _write(drive, c.IP_DATA_RECORD, 1, int(points[fed]))
            fed += 1
        steps = 200  # the table's longest step (the station's sample lead)
        times = now + DT * np.arange(1, steps + 1)
        x, xd = blocked.advance(times, DT)
        for k in range(steps):
            stepped.step(float(times[k]), DT)
            tracks.append((x[k] - stepped.servo.x, xd[k] - stepped.servo.xd))
        now = float(times[-1])
        assert _state(blocked)[9:] == _state(stepped)[9:]
        assert np.allclose(_state(blocked)[:9], _state(stepped)[:9], rtol=0.0, atol=1e-9)
    assert np.abs(tracks).max() <= 1e-9  # counts
    assert (blocked.state == PowerState.FAULT) == faults
    if faults:
        assert blocked.error_code == stepped.error_code == 0x8611 and blocked.following_error
    else:  # the buffer ran dry: the last point held, the monitors saw it
        assert blocked.demand_done and blocked.in_window_since is not None
        assert blocked.servo.x == pytest.approx(points[-1], abs=1e-6)
