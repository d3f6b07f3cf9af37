"""The simulated unit in motion, checked against predictions computed independently of the simulation.

Under a constant turn the unit's heading and horizon errors are what its instrument errors imply:
- a z-gyro scale-factor error S integrates a 360-degree turn into an azimuth error of S * 2 pi
  (0.036 deg for 100 ppm), seen in the heading right after the turn, which the heading loop then
  pulls back (gyrocompassing sees the free frame's new azimuth within its moving average and loop time);
- a misalignment m_xz (the x gyro sensing the z rate) is a body-fixed rate error m_xz * Omega that turns
  with the body: the horizon error it leaves is m_xz [sin Omega t, 1 - cos Omega t], of magnitude
  2 m_xz |sin(Omega t / 2)| (the level loops, with a Schuler period of 84 min, hardly act in 36 s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bench.physics.earth import Site
from bench.sensors.error_model import TriadErrors
from bench.sim.unit.definition import UnitDefinition
from bench.sim.unit.model import SimulatedUnit
from bench.sim.unit.motion import increments_from_attitudes

TURN_START_S = 1500.0
"""Well after the alignment (600 s) and one moving average (300 s): the heading has settled."""
RATE = math.radians(10.0)
LATITUDE = math.radians(55.0)


@dataclass(frozen=True)
class Turn:
    """A level unit at north, then one turn of ``angle`` about down at ``rate``, then at rest."""

    start: float
    rate: float
    angle: float = 2 * math.pi

    def body_to_ned(self, times: np.ndarray) -> Rotation:
        turned = np.clip(np.asarray(times, float) - self.start, 0.0, self.angle / abs(self.rate)) * self.rate
        return Rotation.from_euler("Z", turned[:, None])

    def increments(self, site: Site, t0: float, n: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
        return increments_from_attitudes(self.body_to_ned(t0 + dt * np.arange(n + 1)), site, dt)


def attitude_errors(gyro: TriadErrors, seconds: float) -> tuple[np.ndarray, np.ndarray]:
    """Times and attitude-error rotation vectors (rad, NED: north, east, down) of every output."""
    motion = Turn(TURN_START_S, RATE)
    unit = SimulatedUnit(UnitDefinition(serial="TURN", gyro=gyro, accel=TriadErrors()), Site(LATITUDE), motion)
    outputs = unit.run(seconds)
    times = np.array([o.time for o in outputs])
    truths = motion.body_to_ned(times)
    estimated = Rotation.from_quat([[o.attitude[1], o.attitude[2], o.attitude[3], o.attitude[0]] for o in outputs])
    return times, (estimated * truths.inv()).as_rotvec()


def at(times: np.ndarray, values: np.ndarray, t: float) -> np.ndarray:
    return values[np.argmin(np.abs(times - t))]


def test_a_z_scale_factor_error_turns_a_full_turn_into_its_heading_error_which_the_loops_pull_back():
    scale = 100e-6
    turn_s = 2 * math.pi / RATE
    times, errors = attitude_errors(TriadErrors(scale_factor=np.array([0.0, 0.0, scale])), TURN_START_S + 4000.0)
    azimuth = np.degrees(errors[:, 2])
    before = at(times, azimuth, TURN_START_S - 10.0)
    predicted = math.degrees(scale * 2 * math.pi)  # 0.036 deg
    just_after = at(times, azimuth, TURN_START_S + turn_s + 5.0) - before
    assert just_after == pytest.approx(predicted, rel=0.10)
    pulled_back = at(times, azimuth, TURN_START_S + 3000.0) - before
    assert abs(pulled_back) < 0.25 * predicted  # gyrocompassing finds north again


@pytest.mark.parametrize("fraction", [0.25, 0.5, 0.75])
def test_a_misalignment_leaves_the_horizon_error_its_rotating_rate_error_predicts(fraction):
    m_xz = 1e-3
    misalignment = np.zeros((3, 3))
    misalignment[0, 2] = m_xz
    turned = fraction * 2 * math.pi
    times, errors = attitude_errors(TriadErrors(misalignment=misalignment), TURN_START_S + 40.0)
    before = at(times, errors, TURN_START_S - 1.0)
    tilt = at(times, errors, TURN_START_S + turned / RATE) - before
    predicted = m_xz * np.array([math.sin(turned), 1.0 - math.cos(turned)])
    assert np.hypot(*tilt[:2]) == pytest.approx(2 * m_xz * abs(math.sin(turned / 2)), rel=0.10)
    assert np.abs(np.abs(tilt[:2]) - np.abs(predicted)).max() < 0.10 * 2 * m_xz
