"""A unit off the table's centre of rotation: the station key, what the simulated accelerometers sense
(against the closed form ω̇ × r + ω × (ω × r)) and the horizontal acceleration the analysis reports."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.ndimage import uniform_filter1d

from bench.analysis.dynamic_lever_arm import horizontal_acceleration
from bench.checked_toml import ConfigError
from bench.station import REPO_ROOT, load_station
from bench.sim.station import TableMotion
from bench.sim.unit.motion import increments_from_attitudes
from bench.backends import open_table
from bench.turntable.interpolation import run_trajectory
from bench.turntable.trajectory import scorsby

D = math.radians
SIM = REPO_ROOT / "fixtures" / "stations" / "sim.toml"
LEVER_ARM = np.array([0.3, -0.2, -0.8])
"""m, platform axes: the unit 0.8 m above the centre of rotation and off to one side."""


def station_file(tmp_path: Path, value: str) -> Path:
    path = tmp_path / "station.toml"
    path.write_text(SIM.read_text().replace("[mount]\n", f"[mount]\nlever_arm_m = {value}\n", 1))
    return path


def test_the_station_file_gives_the_lever_arm_in_metres_and_refuses_a_bad_one(tmp_path: Path):
    assert np.array_equal(load_station(station_file(tmp_path, "[0.3, -0.2, -0.8]")).mount.lever_arm, LEVER_ARM)
    assert not np.any(load_station(SIM).mount.lever_arm)  # absent: at the centre of rotation
    for bad, expected in (("[0.0, 0.5]", "a list of 3 numbers"), ("[0.0, 0.0, 80.0]", "within ±5 m"),
                          ('"up"', "a list of 3 numbers")):
        with pytest.raises(ConfigError, match=rf"mount\.lever_arm_m: expected .*{expected}"):
            load_station(station_file(tmp_path, bad))


@pytest.fixture(scope="module")
def scorsby_run(tmp_path_factory):
    station = load_station(SIM)
    # set-points every 10 ms: the closed form differentiates the table's rate over 10 ms, across which the
    # rate of a 50-ms set-point stream steps at every point (the analysis's 1.4-s filter does not see them)
    station = dataclasses.replace(station, mount=dataclasses.replace(station.mount, lever_arm=LEVER_ARM),
                                  turntable=dataclasses.replace(station.turntable, interpolation_period=0.01))
    with open_table(station, tmp_path_factory.mktemp("lever") / "can.asc") as table:
        run = run_trajectory(table, scorsby(roll=(D(5), 10.0), pitch=(D(5), 7.0), yaw=(D(10), 15.0), duration=30.0))
        simulation = table.simulation
    return station, run, simulation


def closed_form(simulation, times: np.ndarray, r: np.ndarray, h: float = 0.005) -> np.ndarray:
    """ω̇ × r + ω × (ω × r) in platform axes at ``times`` (ω̇ by central difference of the table's rates)."""
    omega = simulation.platform_rate(times)
    omega_dot = (simulation.platform_rate(times + h) - simulation.platform_rate(times - h)) / (2 * h)
    return np.cross(omega_dot, r) + np.cross(omega, np.cross(omega, r))


def test_the_simulated_accelerometers_sense_the_lever_arms_specific_force(scorsby_run):
    station, run, simulation = scorsby_run
    dt, n = 0.01, 1000
    t0 = run.start_time + 12.0  # inside the motion, past the envelope's ramp
    times = t0 + dt * np.arange(n + 1)
    _, dv = TableMotion(simulation).increments(station.site, t0, n, dt)  # the unit's ideal increments on the station
    _, at_centre = increments_from_attitudes(simulation.body_to_ned(times), station.site, dt)
    sensed = (dv - at_centre) / dt  # body axes
    middle = times[:-1] + 0.5 * dt
    expected = simulation.mount.inv().apply(closed_form(simulation, middle, LEVER_ARM))
    assert np.abs(expected).max() > 0.05  # m/s²: a motion that shows it
    assert np.abs(sensed - expected).max() < 0.01 * np.abs(expected).max()


@pytest.mark.parametrize("stride", [1, 20])  # every 10-ms SYNC, or a sample every 0.2 s as in a campaign
def test_the_analysis_reports_the_horizontal_acceleration_the_motion_imposed(scorsby_run, stride):
    station, run, simulation = scorsby_run
    times, positions = run.times[::stride], run.positions[::stride]
    inside = (times > run.start_time + 2.0) & (times < run.start_time + run.trajectory.duration - 2.0)
    found = horizontal_acceleration(station, times, positions)[inside]  # from the encoders' samples
    fine = run.times[(run.times > times[inside][0] - 0.1) & (run.times < times[inside][-1] + 0.1)]
    truth = simulation.platform_to_ned(fine).apply(closed_form(simulation, fine, LEVER_ARM))[:, :2]
    truth = uniform_filter1d(truth, 11, axis=0)  # over 0.1 s: the motion's, without the servos' jitter
    truth = np.column_stack([np.interp(times[inside], fine, truth[:, k]) for k in range(2)])
    peak = np.hypot(*truth.T).max()
    assert peak > 0.05
    assert np.abs(found - truth).max() < 0.03 * peak
    at_centre = dataclasses.replace(station, mount=dataclasses.replace(station.mount, lever_arm=np.zeros(3)))
    assert not horizontal_acceleration(at_centre, times, positions).any()
