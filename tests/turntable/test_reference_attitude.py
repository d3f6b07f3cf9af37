"""The reference attitude from table angles, installation and mount, with its uncertainty."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bench.station import load_station
from bench.backends import open_table
from bench.turntable import reference_attitude

from turntable_helpers import STATIONS


def test_ideal_station_reference_equals_the_table_angles():
    station = load_station(STATIONS / "sim.toml")
    angles = np.radians([30.0, 5.0, -3.0])
    ref = reference_attitude(station, angles)
    assert np.allclose(ref.attitude, angles, atol=1e-12)
    assert np.all(ref.u < math.radians(0.1 / 3600))  # only the encoder resolution is left


def test_kpa5_uncertainty_follows_the_certificate():
    station = load_station(STATIONS / "sim-kpa5.toml")
    ref = reference_attitude(station, np.radians([30.0, 0.0, 0.0]))
    heading_budget = {line.name: math.degrees(line.contribution[0]) for line in ref.budget}
    assert heading_budget["azimuth offset"] == pytest.approx(0.1 / math.sqrt(3), rel=1e-6)
    assert heading_budget["level pitch"] < 1e-4  # a level error enters heading at second order only
    assert math.degrees(ref.u[1]) * 60 == pytest.approx(6 / math.sqrt(3), rel=0.05)  # pitch: level error
    assert ref.as_degrees()["heading_deg"] == pytest.approx(30.0)


def test_sim_truth_lies_within_the_reference_uncertainty(tmp_path):
    """On the paper-like station the true attitude (unknown to the bench) is inside 3 u of the reference."""
    station = load_station(STATIONS / "sim-kpa5.toml")
    with open_table(station, tmp_path / "can.asc") as table:
        result = table.move_to(math.radians(30), math.radians(5), math.radians(-3))
        ref = table.reference(result.angles)
        truth = table.simulation.body_to_ned(np.array([result.time]))[0]
    heading, pitch, roll = truth.as_euler("ZYX")
    error = np.array([math.remainder(heading - ref.attitude[0], 2 * math.pi), pitch - ref.attitude[1],
                      roll - ref.attitude[2]])
    assert np.all(np.abs(error) <= 3 * ref.u)
    assert abs(math.degrees(error[0])) == pytest.approx(0.07, abs=0.01)  # the true azimuth offset shows


def test_platform_rate_is_the_derivative_of_platform_attitude(table):
    """The simulator's angular rate agrees with differencing its orientation (during a 3-axis move)."""
    sim = table.simulation
    start = table.time
    table.move_to(math.radians(40), math.radians(20), math.radians(-30))
    times = np.linspace(start + 0.3, start + 0.6, 31) + 0.00037  # inside integration steps
    dt = 1e-4
    r0, r1 = sim.platform_to_ned(times - dt / 2), sim.platform_to_ned(times + dt / 2)
    numeric = (r0.inv() * r1).as_rotvec() / dt  # body-frame increment: rate in platform axes
    assert np.abs(sim.platform_rate(times)).max() > math.radians(5)
    assert np.allclose(sim.platform_rate(times), numeric, atol=1e-6)


def test_sim_clock_is_station_time(table):
    table.move_to(outer=math.radians(3))
    reading = table.read()
    assert table.simulation.clock.now >= reading.time
    truth, _ = table.simulation.axis_motion(np.array([reading.time]))
    assert truth[0, 0] == pytest.approx(reading.axes["outer"].position, abs=math.radians(2 / 3600))
    assert Rotation.from_euler("ZYX", truth[0]).approx_equal(table.simulation.platform_to_ned(reading.time)[0])


def test_gimbal_conventions_point_the_unit_where_the_brief_says():
    """Outer 90 deg: nose east. Middle +10 deg: nose up (negative down). Inner +10 deg: right side down."""
    from bench.turntable.reference import body_to_ned
    level, aligned = np.zeros(3), Rotation.identity()
    east = body_to_ned(level, np.radians([90, 0, 0]), aligned).apply([1, 0, 0])
    assert np.allclose(east, [0, 1, 0], atol=1e-12)
    nose = body_to_ned(level, np.radians([0, 10, 0]), aligned).apply([1, 0, 0])
    assert nose[2] == pytest.approx(-math.sin(math.radians(10)))
    right_wing = body_to_ned(level, np.radians([0, 0, 10]), aligned).apply([0, 1, 0])
    assert right_wing[2] == pytest.approx(math.sin(math.radians(10)))
