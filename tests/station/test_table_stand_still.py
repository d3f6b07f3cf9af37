"""The simulated table's shortcuts for a unit on it: its stand-still marker and its unattended steps."""

from __future__ import annotations

import math
import threading
import time

import can
import numpy as np

from bench.sim.table import SimulatedTable
from bench.sim.table.connect import open_simulated_turntable
from bench.station import REPO_ROOT, load_station

STATION = REPO_ROOT / "fixtures" / "stations" / "sim.toml"


def test_stand_still_is_what_the_interpolated_history_says(tmp_path):
    station = load_station(STATION)
    sim = SimulatedTable(station, "stand-still-sim")
    try:
        start = sim.clock.now
        with open_simulated_turntable(station, tmp_path / "can.asc", simulation=sim,
                                      channel="stand-still-sim") as table:
            table.move_to(inner=math.radians(12))
        sim.advance_at_least(sim.clock.now + 1.0)
        assert sim.rest_angles(start + 0.5) is None  # the table turned after that
        t0 = sim.clock.now - 0.5
        resting = sim.rest_angles(t0)
        angles, rates = sim.axis_motion(np.linspace(t0, sim.clock.now, 51))
        assert resting is not None and resting[2] == angles[0, 2] != 0.0
        assert np.all(angles == np.array(resting)) and not np.any(rates)  # exactly, not approximately
    finally:
        sim.close()


def test_unattended_steps_stop_when_the_master_attends():
    sim = SimulatedTable(load_station(STATION), "unattended-sim")
    try:
        assert sim.advance_unattended(1.0) and sim.clock.now >= 1.0 - 1e-9
        # as a command or a SYNC with the counter byte, from a master that SYNCs
        sim.master_waiting, sim.last_heard = True, time.monotonic()
        sim.last_sync_heard = sim.last_heard
        before = sim.clock.now
        assert not sim.advance_unattended(before + 1.0) and sim.clock.now == before
        sim.last_sync_heard = time.monotonic() - 1.0  # a client that only reads SDOs: no sample to hold the table to
        assert sim.advance_unattended(before + 1.0) and sim.clock.now >= before + 1.0 - 1e-9
    finally:
        sim.close()


def test_stand_still_after_a_trajectory_integrated_in_compiled_blocks(tmp_path):
    """Interpolated position mode records its steps a block at a time: the marker must follow it there too (a
    marker left at the angles before the trajectory fed the unit a table that never moved: 170 deg of heading
    error). While the servos' residue is still above zero (1e-37 counts/s) there is no stand-still to claim."""
    from bench.turntable.interpolation import run_trajectory
    from bench.turntable.trajectory import scorsby

    station = load_station(STATION)
    sim = SimulatedTable(station, "stand-still-ip-sim")
    try:
        with open_simulated_turntable(station, tmp_path / "can.asc", simulation=sim,
                                      channel="stand-still-ip-sim") as table:
            start = sim.clock.now
            run_trajectory(table, scorsby(roll=(math.radians(5), 4.0), pitch=(math.radians(3), 3.0),
                                          yaw=(math.radians(8), 5.0), duration=12.0, ramp=2.0))
            sim.advance_at_least(sim.clock.now + 1.0)
            assert sim.rest_angles(start + 0.5) is None  # the table moved after that
            t0 = sim.clock.now - 0.5
            resting = sim.rest_angles(t0)
            angles, rates = sim.axis_motion(np.linspace(t0, sim.clock.now, 51))
        assert resting is None or (np.all(angles == np.array(resting)) and not np.any(rates))
    finally:
        sim.close()


def test_a_unit_held_at_the_last_sample_goes_on_when_the_next_is_taken():
    """The unit waits on the SYNC answered, not on a poll or its time-out: the wait's time-out is longer than the
    test waits for it."""
    sim = SimulatedTable(load_station(STATION), "sample-wait-sim")
    try:
        sim.paced_externally = True
        sim.advance_at_least(1.0)
        after = sim.last_sync
        waiter = threading.Thread(target=sim.wait_for_sample, args=(after, 120.0))
        with can.Bus(interface="virtual", channel="sample-wait-sim") as master:
            waiter.start()
            master.send(can.Message(arbitration_id=0x80, data=b"", is_extended_id=False))
            waiter.join(timeout=60.0)
        assert not waiter.is_alive() and sim.last_sync == sim.clock.now > after
    finally:
        sim.close()
