"""The simulated table's shortcuts for a unit on it: its stand-still marker and its unattended steps."""

from __future__ import annotations

import math
import time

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
        sim.master_waiting, sim.last_heard = True, time.monotonic()  # as a command or a SYNC with the counter byte
        before = sim.clock.now
        assert not sim.advance_unattended(before + 1.0) and sim.clock.now == before
    finally:
        sim.close()
