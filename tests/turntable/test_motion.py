"""Moves settle on target in the time the limits allow; rate mode holds its rate; INT32 wraps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bench.station import load_station
from bench.backends import open_table
from bench.turntable.axis import profile_time

from turntable_helpers import STATIONS

ARCSEC = math.radians(1 / 3600)


def test_random_moves_settle_within_an_arcsecond_in_the_expected_time(table):
    rng = np.random.default_rng(20261213)
    sim = table.simulation
    for _ in range(3):
        targets = np.radians([rng.uniform(0, 360), rng.uniform(-90, 90), rng.uniform(-180, 180)])
        start = table.read()
        result = table.move_to(*targets)
        # The reading the bench reports, and the simulator's truth at the settle time, both on target.
        reported = np.array([math.remainder(a - t, 2 * math.pi) for a, t in zip(result.angles, targets)])
        truth, rates = sim.axis_motion(np.array([result.time]))
        true_error = np.array([math.remainder(a - t, 2 * math.pi) for a, t in zip(truth[0], targets)])
        assert np.all(np.abs(reported) < ARCSEC), np.degrees(reported) * 3600
        assert np.all(np.abs(true_error) < ARCSEC), np.degrees(true_error) * 3600
        assert np.all(np.abs(rates[0]) < 10 * ARCSEC)
        # Duration: the slowest axis's rate/acceleration-limited profile, plus settling.
        profile = max(profile_time(math.remainder(t - a, 2 * math.pi) if axis.continuous else t - a,
                                   axis.max_rate, axis.max_accel, axis.max_jerk)
                      for axis, a, t in zip(table.station.axes, start.angles, targets))
        settle = max(axis.settle_time for axis in table.station.axes)
        assert profile * 0.97 + settle <= result.duration <= profile + settle + 0.3, (profile, result.duration)


def test_continuous_axis_takes_the_shortest_way(table):
    table.move_to(outer=math.radians(350))
    assert table.axes["outer"].angle() == pytest.approx(math.radians(-10), abs=ARCSEC)
    result = table.move_by(outer=math.radians(725))
    assert table.axes["outer"].angle() == pytest.approx(math.radians(715), abs=ARCSEC)
    assert math.degrees(result.angles[0]) == pytest.approx(355.0, abs=1 / 3600)


def test_rate_mode_holds_the_rate_over_a_revolution(table):
    rate = math.radians(45.0)
    table.run_rate("outer", rate)
    axis = table.axes["outer"]
    t0, p0 = axis.sample_time, axis.angle()
    table.master.wait_until(lambda: axis.angle() - p0 >= 2 * math.pi, 10.0, lambda: "no revolution")
    mean = (axis.angle() - p0) / (axis.sample_time - t0)
    assert abs(mean / rate - 1) < 1e-4
    table.stop()
    assert abs(table.read().axes["outer"].rate) < 1e-5


def test_continuous_rotation_crosses_the_int32_position_range(tmp_path):
    station = load_station(STATIONS / "sim.toml")
    with open_table(station, tmp_path / "can.asc", start=False) as table:
        servo = table.simulation.drives["inner"].servo
        servo.x = servo.p = 2**31 - 2 * 2**23  # two revolutions below the INT32 maximum
        table.start()
        axis = table.axes["inner"]
        start = axis.angle()
        table.run_rate("inner", math.radians(60.0))
        table.master.wait_until(lambda: axis.angle() - start > 4 * 2 * math.pi, 30.0, lambda: "not there")
        table.stop("inner")
        assert servo.x > 2**31 + 2**23  # the drive's own register has wrapped ...
        truth, _ = table.simulation.axis_motion(np.array([axis.sample_time]))
        assert axis.angle() - start == pytest.approx(truth[0, 2] - start, abs=5 * ARCSEC)  # ... the bench has not
        table.move_to(inner=0.0)
        assert table.read().axes["inner"].angle == pytest.approx(0.0, abs=ARCSEC)


def test_rate_and_move_refuse_a_limited_axis_or_excess(table):
    from bench.turntable import SoftLimitError
    with pytest.raises(SoftLimitError, match="middle.*continuous-rotation axis"):
        table.run_rate("middle", 0.1)
    with pytest.raises(SoftLimitError, match="outer.*max_rate_deg_s = 60"):
        table.run_rate("outer", math.radians(61))
    with pytest.raises(SoftLimitError, match="inner.*acceleration"):
        table.move_to(inner=1.0, accel=math.radians(500))
    with pytest.raises(SoftLimitError, match="outer: target: expected a finite angle"):
        table.move_to(outer=math.nan)


def test_home_returns_every_axis_to_its_index(table):
    for _ in range(2):  # the second time from homing mode: no stale "attained"
        table.move_to(math.radians(20), math.radians(10), math.radians(-30))
        reading = table.home()
        assert np.all(np.abs([math.remainder(a, 2 * math.pi) for a in reading.angles]) < 2 * ARCSEC)


def test_homing_to_the_index_pulse(tmp_path):
    from turntable_helpers import edited_station
    station = edited_station(tmp_path, replace={"homing_method = 35": "homing_method = 33"})
    with open_table(station, tmp_path / "can.asc") as table:
        table.move_to(math.radians(20), math.radians(10), math.radians(30))
        started = table.time
        reading = table.home()
        off_zero = [math.remainder(a, 2 * math.pi) for a in reading.angles]
        assert np.all(np.abs(off_zero) < 2 * ARCSEC)  # the index (encoder zero) below each start
        slowest = max(profile_time(math.radians(30), axis.homing_rate, axis.max_accel) for axis in station.axes)
        assert reading.time - started >= slowest  # it really travelled there at the homing rate


def test_driving_a_simulated_table_someone_else_owns(tmp_path):
    from bench.sim.table import SimulatedTable
    from bench.sim.table.connect import open_simulated_turntable
    station = load_station(STATIONS / "sim.toml")
    sim = SimulatedTable(station, "owned-elsewhere-sim")
    try:
        with open_simulated_turntable(station, tmp_path / "can.asc", simulation=sim,
                                      channel="owned-elsewhere-sim") as table:
            assert table.simulation is sim
            table.move_to(inner=math.radians(12))
            assert sim.last_sync == pytest.approx(sim.clock.now)  # SYNC-paced: each SYNC advanced it
        before = sim.clock.now
        sim.advance_at_least(before + 0.015)  # still usable: whole SYNC periods, at least that far
        assert sim.clock.now == pytest.approx(before + 0.02)
        assert sim.axis_motion(np.array([sim.clock.now]))[0][0, 2] == pytest.approx(math.radians(12), abs=ARCSEC)
    finally:
        sim.close()
