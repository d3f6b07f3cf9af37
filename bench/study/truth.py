"""What a simulated unit truly is, from its definition file: its errors against the acceptance limits.

A study's false accept / false reject needs each unit's true state, which the campaign only
estimates. It comes from the seed paper's first-order error equations (the model the simulation
is checked against, docs/gyrocompass.md), on the ideal simulated table:
- static: the largest |heading error| over the procedure's positions caused by the unit's fixed
  errors (bias, scale factor, misalignment, g-sensitivity), in the procedure's mode;
- run-to-run: the sigma of heading from power-on to power-on at the run-to-run position: the
  turn-on repeatability (the heading error is linear in the turn-on biases) and, in quadrature,
  the noise of the averaged heading, which no closed form gives well (the stage-2 loop passes the
  accelerometer noise through its high gains): that part is measured on the unit model itself,
  the same unit without turn-on repeatability, over ``noise_runs`` power-ons of its own
  (seeds apart from the campaign's), aligned and averaged as the procedure does; that part is known to
  its χ² over those power-ons, so the true σ has its own uncertainty and interval.
A unit is truly good when both are within the limits; its truth is certain when the true σ's interval
does not straddle the σ limit. The spread limit is a property of a sample
of runs, not of the unit, and is left out of the truth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial.transform import Rotation
from scipy.stats import chi2

from bench.analysis.error_inversion import ErrorModel, table_attitudes
from bench.gyrocompass import error_equations as ee
from bench.physics.earth import Site
from bench.sim.unit.definition import UnitDefinition
from bench.sim.unit.static_run import alignment_seconds, simulate


@dataclass(frozen=True)
class Truth:
    static_max_abs_heading_error_deg: float
    run_to_run_sigma_heading_deg: float
    good: bool
    run_to_run_sigma_u_deg: float = 0.0
    """Standard uncertainty of the true σ: its noise part is measured over a finite number of power-ons."""
    run_to_run_sigma_interval_deg: tuple[float, float] = (0.0, 0.0)
    """95 % interval of the true σ (the noise part's χ² over its power-ons, the turn-on part exact)."""
    certain: bool = True
    """Whether that interval lies on one side of the σ limit: the unit's good or bad is known, not a coin toss."""


def heading_error(model: ErrorModel, unit: UnitDefinition, attitude, gyro_turn_on=None, accel_turn_on=None) -> float:
    site = model.site
    drift, bias = ee.effective_errors(unit.gyro, unit.accel, attitude, site.latitude, site.gravity,
                                      gyro_turn_on, accel_turn_on)
    return float(model.errors_ned(attitude, drift, bias)[0])


NOISE_POWER_ONS = 100_000
"""First power-on count of the noise runs: far from any power-on a campaign of the seed makes."""


def noise_sigma_deg(unit: UnitDefinition, site: Site, attitude: Rotation, settle_s: float, average_s: float,
                    runs: int, seed: int) -> float:
    """Sigma of the averaged heading over ``runs`` power-ons of the unit without turn-on repeatability."""
    quiet = replace(unit, gyro=replace(unit.gyro, bias_repeatability=np.zeros(3)),
                    accel=replace(unit.accel, bias_repeatability=np.zeros(3)))
    heading, pitch, roll = attitude.as_euler("ZYX")
    duration = alignment_seconds(unit) + settle_s + average_s
    errors = [simulate(quiet, heading, pitch, roll, site.latitude, duration=duration, average=average_s, seed=seed,
                       gravity=site.gravity, power_on=NOISE_POWER_ONS + k).heading_error_deg for k in range(runs)]
    return float(np.std(errors, ddof=1))


def truth(unit: UnitDefinition, site: Site, static_positions: list[tuple[float, float, float]], mode: str,
          run_position: tuple[float, float, float], limit_deg: float, limit_sigma_deg: float, *,
          settle_s: float = 5.0, average_s: float = 60.0, noise_runs: int = 0, seed: int = 0) -> Truth:
    """``noise_runs`` 0 leaves the noise out (the turn-on part alone)."""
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
    turn_on_deg = math.degrees(math.sqrt(variance))
    noise, (low, high) = 0.0, (0.0, 0.0)
    if noise_runs >= 2:
        noise = noise_sigma_deg(unit, site, at_run, settle_s, average_s, noise_runs, seed)
        low, high = noise * np.sqrt((noise_runs - 1) / chi2.ppf([0.975, 0.025], noise_runs - 1))
    sigma_deg = math.hypot(turn_on_deg, noise)
    u = noise ** 2 / sigma_deg / math.sqrt(2 * (noise_runs - 1)) if noise and sigma_deg else 0.0
    interval = (math.hypot(turn_on_deg, low), math.hypot(turn_on_deg, high)) if noise else (sigma_deg, sigma_deg)
    static_deg = math.degrees(static)
    certain = not (interval[0] <= limit_sigma_deg < interval[1])
    return Truth(static_deg, sigma_deg, static_deg <= limit_deg and sigma_deg <= limit_sigma_deg, u, interval, certain)
