"""The reference in motion against the simulated table's own truth, and its timing term."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bench.analysis.reference_motion import moving_reference
from bench.analysis.timing import TimeRelation
from bench.sim.table.table import TRAJECTORY_SAMPLE_LEAD
from bench.station import REPO_ROOT, load_station
from bench.backends import open_table
from bench.turntable.interpolation import run_trajectory
from bench.turntable.trajectory import scorsby

D = math.radians


def test_the_moving_reference_is_the_tables_true_attitude_at_the_units_instants(tmp_path: Path):
    station = load_station(REPO_ROOT / "fixtures" / "stations" / "sim.toml")
    with open_table(station, tmp_path / "can.asc") as table:
        run = run_trajectory(table, scorsby(roll=(D(10), 8.0), pitch=(D(5), 6.0), yaw=(D(20), 10.0), duration=24.0))
        offset, drift = 0.037, 20e-6  # the unit's clock 37 ms ahead, 20 ppm fast
        relation = TimeRelation(offset, drift, 0.5e-3, 1e-6, float(run.times[0]), 0.0)
        instants = np.arange(run.times[0] + 1.0, run.times[-1] - 1.0, 0.1)  # true instants, table clock
        unit_times = relation.to_measured(instants)
        reference = moving_reference(station, run.times, run.positions, unit_times, relation)
        truth = table.simulation.body_to_ned(instants)
    assert np.allclose(reference.table_times, instants, atol=1e-9)
    # against the simulation's truth: encoder noise (0.3 arcsec) and interpolation between 10 ms samples
    error = np.degrees(np.linalg.norm((reference.rotation * truth.inv()).as_rotvec(), axis=1)) * 3600.0
    assert error.max() < 3.0
    # the timing term is the attitude's rate times u(t): up to 20 deg * 2 pi / 10 s = 12.6 deg/s in heading
    peak = np.argmax(np.abs(reference.rates[:, 0]))
    assert math.degrees(abs(reference.rates[peak, 0])) == pytest.approx(12.57, rel=0.02)
    u_t = math.hypot(0.5e-3, (reference.table_times[peak] - relation.epoch_s) * 1e-6)
    assert reference.u_timing[peak, 0] == pytest.approx(abs(reference.rates[peak, 0]) * u_t, rel=1e-9)
    assert np.all(reference.u[:, 0] >= reference.u_static[:, 0])
    # a unit whose attitude is the truth shows no error
    quaternions = truth.as_quat()[:, [3, 0, 1, 2]]
    euler, rotvec = reference.errors(quaternions)
    assert np.degrees(np.abs(euler)).max() * 3600.0 < 3.0 and np.degrees(np.abs(rotvec)).max() * 3600 < 3.0


def test_outputs_outside_the_tables_record_are_refused():
    station = load_station(REPO_ROOT / "fixtures" / "stations" / "sim.toml")
    times = np.arange(0.0, 10.0, 0.01)
    relation = TimeRelation(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="outside the table's record"):
        moving_reference(station, times, np.zeros((len(times), 3)), np.array([5.0, 12.0]), relation)


@pytest.mark.parametrize("period, bound", [(0.01, 3.0), (0.05, 8.0)])  # s, arcsec
def test_the_track_follows_the_table_where_its_samples_are_far_apart(tmp_path: Path, period: float, bound: float):
    """On a station its unit paces, the master samples the table only as often as the unit lets the clock on
    (up to 0.5 s apart in a trajectory): the track (the drives' demand plus the interpolated following error)
    stays within arcseconds of the truth, where a straight line between the samples cuts the oscillation's
    chords. At a 50-ms interpolation period the demand's rate steps at every set-point and the servos ring a
    few arcsec about it between the samples (6 arcsec here, 1 at 10 ms)."""
    import dataclasses

    from scipy.optimize import minimize_scalar

    from bench.sim.station import SimulatedStation

    station = load_station(REPO_ROOT / "fixtures" / "stations" / "sim.toml")
    station = dataclasses.replace(station, turntable=dataclasses.replace(station.turntable,
                                                                         interpolation_period=period))
    with SimulatedStation(station) as sim:
        unit = sim.open_unit()
        table = sim.open_turntable(tmp_path / "can.asc")
        try:
            run = run_trajectory(table, scorsby(roll=(D(10), 8.0), pitch=(D(5), 6.0), yaw=(D(20), 10.0),
                                                duration=20.0))
            unit.clock.wait_until(unit.clock.now() + 1.0)  # the truth's history past the search's ±0.05 s
            # station time counts the drives' 0x1013 stamps (simulated time) from where the master's own time stood
            # at the first one: the constant between the two clocks, to within a stamp read between two updates
            master = table.master
            lead = master._last_stamps[master._clock_axis] * 1e-6 - master._drive_us * 1e-6
            # refined from the samples alone (each is the table where it stood)
            fit = minimize_scalar(lambda c: float(np.sum((sim.table.axis_motion(run.times + c)[0] - run.positions) ** 2)),
                                  bounds=(lead - 0.05, lead + 0.05), method="bounded", options={"xatol": 1e-7})
            instants = np.arange(run.times[-1] - 20.0, run.times[-1] - 0.5, 0.01)
            truth, _ = sim.table.axis_motion(instants + fit.x)
            late = sum(drive.ip_late_points for drive in sim.table.drives.values())
        finally:
            table.close()
            unit.close()
    assert late == 0  # no set-point reached a drive after it was due: the FIFOs never ran dry, the table never jerked
    gaps = np.diff(run.times)
    assert gaps.max() <= TRAJECTORY_SAMPLE_LEAD + station.turntable.sync_period + 1e-9  # the unit held to the lead
    assert gaps.max() > 0.2 + station.turntable.sync_period  # and further apart than at rest: the lead in motion
    times, positions = run.track
    assert np.allclose(np.diff(times)[1:-1], run.period)  # the set-points, between the ends of the samples
    tracked = np.column_stack([np.interp(instants, times, positions[:, k]) for k in range(3)])
    chords = np.column_stack([np.interp(instants, run.times, run.positions[:, k]) for k in range(3)])
    track_error = np.degrees(np.abs(tracked - truth)).max() * 3600.0
    chord_error = np.degrees(np.abs(chords - truth)).max() * 3600.0
    assert track_error < bound, (track_error, chord_error, np.median(np.diff(run.times)))
    # the chords' sag the reference's uncertainty takes bounds the track's error, axis by axis (within the
    # encoders' noise and the following error's interpolation, about 1 arcsec)
    per_axis = np.degrees(np.abs(tracked - truth)).max(axis=0) * 3600.0
    assert np.all(per_axis <= np.degrees(run.track_sag.max(axis=0)) * 3600.0 + 1.0), (per_axis, run.track_sag)
    assert track_error <= chord_error


def test_a_trajectory_starts_from_where_the_unit_ran_the_table_not_from_the_masters_last_sample(tmp_path: Path):
    """A master nobody waits on samples a sampled station lazily while its unit runs the table on: station time
    may stand a minute behind the table's clock. A trajectory started then must take its start from a fresh
    sample, else its buffers seem to run empty at once (a false fault: the first turn here failed so every time,
    and intermittently the rate_of_turn campaign)."""
    from bench.sim.station import SimulatedStation
    from bench.turntable.trajectory import turn

    station = load_station(REPO_ROOT / "fixtures" / "stations" / "sim.toml")
    with SimulatedStation(station) as sim:
        unit = sim.open_unit()
        table = sim.open_turntable(tmp_path / "can.asc")
        try:
            run_trajectory(table, turn(D(10), D(20), D(60), D(600)))  # the unit ran the table on since it opened
            unit.clock.wait_until(unit.clock.now() + 30.0)  # and again, the drives still in mode 7
            behind = sim.table.clock.now - table.time
            run = run_trajectory(table, turn(D(20), D(30), D(60), D(600)))
            started = sim.table.axis_motion(run.times)[1][:, 0]  # the outer axis's true rate at the samples
        finally:
            table.close()
            unit.close()
    assert behind > 0.0  # the master's last sample was behind the table's clock when the trajectory began
    first_moving = run.times[np.argmax(np.abs(started) > 0)]
    assert abs(run.start_time - first_moving) < 0.3  # the fitted start is where the drives began
    assert math.degrees(run.positions[-1, 0] - run.starts[0]) == pytest.approx(30.0, abs=1 / 3600)
