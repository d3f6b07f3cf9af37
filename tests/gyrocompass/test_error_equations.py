"""The paper's error equations against the simulated unit: constant errors, no noise, base at rest.

Tolerance as the issue sets it: 3 % of the error plus 0.002 deg, over attitudes with pitch up
to +-80 deg and every heading and roll.
"""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bench.gyrocompass import error_equations as ee
from bench.gyrocompass.loop_gains import operational_gains
from bench.gyrocompass.output import Status
from bench.physics.attitude import wrap_pi
from bench.physics.earth import EARTH_RATE, STANDARD_GRAVITY, Site, schuler_frequency
from bench.sensors.error_model import TriadErrors
from bench.sim.unit.definition import UnitDefinition
from bench.sim.unit.model import SimulatedUnit
from bench.sim.unit.motion import Static
from tests.gyrocompass.units import constant_errors_unit

LATITUDE = math.radians(51.53)
G = STANDARD_GRAVITY
SITE = Site(LATITUDE, G)
ATTITUDES = [(30, 5, -3), (200, 80, 40), (100, -80, 170), (300, -30, -120), (135, 60, 90), (250, -60, -45),
             (0, 0, 180), (90, 45, -90), (315, -80, 10), (170, 20, 135), (60, 80, -170), (225, -15, 60)]


def tolerance(predicted_rad: float) -> float:
    return 0.03 * abs(predicted_rad) + math.radians(0.002)


def errors_of(output, heading, pitch, roll):
    return (wrap_pi(output.heading - heading), output.pitch - pitch, wrap_pi(output.roll - roll))


def coarse_output(unit: SimulatedUnit):
    return next(o for o in unit.run(unit.definition.algorithm.coarse_alignment_s + 1.0)
                if o.status & Status.ATTITUDE_VALID)


@pytest.mark.parametrize("attitude", ATTITUDES)
@pytest.mark.parametrize("seed", [1, 2])
def test_initial_alignment_errors_and_latitude(attitude, seed):
    definition = constant_errors_unit(seed)
    heading, pitch, roll = np.radians(attitude)
    truth = Rotation.from_euler("ZYX", [heading, pitch, roll])
    output = coarse_output(SimulatedUnit(definition, SITE, Static(truth)))
    drift, bias = ee.effective_errors(definition.gyro, definition.accel, truth, LATITUDE, G)
    predicted = ee.initial_alignment(heading, pitch, drift, bias, LATITUDE, G)
    for got, want in zip(errors_of(output, heading, pitch, roll), (predicted.heading, predicted.pitch, predicted.roll)):
        assert abs(got - want) < tolerance(want)
    predicted_latitude = ee.latitude_error(drift, bias, LATITUDE, G)
    assert abs(output.latitude - LATITUDE - predicted_latitude) < tolerance(predicted_latitude)


@pytest.mark.parametrize("attitude", ATTITUDES)
def test_operational_steady_state_errors(attitude):
    definition = constant_errors_unit(3)
    heading, pitch, roll = np.radians(attitude)
    truth = Rotation.from_euler("ZYX", [heading, pitch, roll])
    unit = SimulatedUnit(definition, SITE, Static(truth))
    output = unit.run(16_000.0, chunk_seconds=10.0)[-1]
    drift, bias = ee.effective_errors(definition.gyro, definition.accel, truth, LATITUDE, G)
    gains = operational_gains(schuler_frequency(G))
    predicted = ee.operational_steady_state(heading, pitch, drift, bias, LATITUDE, G, gains.k1 / gains.k3,
                                            definition.algorithm.moving_average_s)
    for got, want in zip(errors_of(output, heading, pitch, roll), (predicted.heading, predicted.pitch, predicted.roll)):
        assert abs(got - want) < tolerance(want)


def printed_heading_error(heading, pitch, drift, bias, latitude):
    """The paper's printed Delta Psi, mapped to project conventions (Psi_paper = -heading)."""
    psi = -heading
    d_psi = (drift[1] / (EARTH_RATE * math.cos(latitude)) + bias[1] * math.cos(psi) * math.tan(pitch) / G
             + bias[0] * math.sin(psi) * math.tan(pitch) / G * math.tan(latitude) - bias[1] / G * math.tan(latitude))
    return -d_psi


def test_printed_tan_phi_on_the_north_bias_term_is_refuted():
    """A north accelerometer bias at high pitch: the simulation follows the corrected formula."""
    heading, pitch, roll = np.radians([90.0, 80.0, 0.0])
    truth = Rotation.from_euler("ZYX", [heading, pitch, roll])
    bias_ned = np.array([2000e-6 * G, 0.0, 0.0])
    definition = UnitDefinition(serial="NORTH-BIAS", accel=TriadErrors(bias=truth.inv().apply(bias_ned)))
    output = coarse_output(SimulatedUnit(definition, SITE, Static(truth)))
    simulated = wrap_pi(output.heading - heading)
    drift, bias = ee.effective_errors(definition.gyro, definition.accel, truth, LATITUDE, G)
    corrected = ee.initial_alignment(heading, pitch, drift, bias, LATITUDE, G).heading
    printed = printed_heading_error(heading, pitch, drift, bias, LATITUDE)
    assert abs(simulated - corrected) < tolerance(corrected)
    assert abs(simulated - printed) > 5 * tolerance(corrected)
