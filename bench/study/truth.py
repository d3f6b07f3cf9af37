"""What a simulated unit truly is, from its definition file: its errors against the acceptance limits.

A study's false accept / false reject needs each unit's true state, which the campaign only
estimates. It comes from the seed paper's first-order error equations (the model the simulation
is checked against, docs/gyrocompass.md), on the ideal simulated table:
- static: the largest |heading error| over the procedure's positions caused by the unit's fixed
  errors (bias, scale factor, misalignment, g-sensitivity), in the procedure's mode;
- run-to-run: the sigma of heading from power-on to power-on at the run-to-run position: the
  turn-on repeatability (the heading error is linear in the turn-on biases), and, in quadrature,
  the gyros' white noise and flicker floor seen through the moving average of the correction
  rates (the east drift averaged over its length T: N_E / sqrt(T) and 0.664 B_E, over U cos phi).
  The noise term is an approximation (the level loop filters further); docs/study.md compares it
  with simulated runs.
A unit is truly good when both are within the limits. The spread limit is a property of a sample
of runs, not of the unit, and is left out of the truth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bench.analysis.error_inversion import ErrorModel, table_attitudes
from bench.gyrocompass import error_equations as ee
from bench.physics.earth import EARTH_RATE, Site
from bench.sensors.noise import FLICKER_FLOOR
from bench.sim.unit.definition import UnitDefinition


@dataclass(frozen=True)
class Truth:
    static_max_abs_heading_error_deg: float
    run_to_run_sigma_heading_deg: float
    good: bool


def heading_error(model: ErrorModel, unit: UnitDefinition, attitude, gyro_turn_on=None, accel_turn_on=None) -> float:
    site = model.site
    drift, bias = ee.effective_errors(unit.gyro, unit.accel, attitude, site.latitude, site.gravity,
                                      gyro_turn_on, accel_turn_on)
    return float(model.errors_ned(attitude, drift, bias)[0])


def truth(unit: UnitDefinition, site: Site, static_positions: list[tuple[float, float, float]], mode: str,
          run_position: tuple[float, float, float], limit_deg: float, limit_sigma_deg: float) -> Truth:
    model = ErrorModel.for_unit(mode, site, unit.algorithm)
    static = max(abs(heading_error(model, unit, a)) for a in table_attitudes(static_positions))
    at_run = table_attitudes([run_position])[0]
    offset = heading_error(model, unit, at_run)
    variance = 0.0
    for axis in range(3):
        unit_vector = np.eye(3)[axis]
        gyro = heading_error(model, unit, at_run, gyro_turn_on=unit_vector) - offset
        accel = heading_error(model, unit, at_run, accel_turn_on=unit_vector) - offset
        variance += (gyro * unit.gyro.bias_repeatability[axis]) ** 2 + (accel * unit.accel.bias_repeatability[axis]) ** 2
    east = at_run.as_matrix()[1]  # body axes' projections on east
    horizontal_rate = EARTH_RATE * math.cos(site.latitude)
    white = np.linalg.norm(east * unit.gyro.white_noise) / math.sqrt(unit.algorithm.moving_average_s)
    flicker = FLICKER_FLOOR * np.linalg.norm(east * unit.gyro.bias_instability)
    variance += (white**2 + flicker**2) / horizontal_rate**2
    static_deg, sigma_deg = math.degrees(static), math.degrees(math.sqrt(variance))
    return Truth(static_deg, sigma_deg, static_deg <= limit_deg and sigma_deg <= limit_sigma_deg)
