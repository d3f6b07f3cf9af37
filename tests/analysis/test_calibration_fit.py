"""The calibration estimator against the simulated sensors: exact without noise, efficient with it."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bench.analysis.calibration import coefficients, fit, model, plan
from bench.gyrocompass.calibration import SiTriadCalibration as SiTriad
from bench.physics.earth import DEG_PER_HOUR, MICRO_G, Site
from bench.sgunit.messages import Calibration
from bench.sgunit.si import triad_from_si, triad_to_si
from bench.sim.unit.definition import UnitDefinition, load_unit
from tests.analysis.calibration_windows import sensed_windows
from tests.gyrocompass.units import constant_errors_unit

ROOT = __import__("pathlib").Path(__file__).parents[2]
SITE = Site(math.radians(51.53), 9.8118)
TABLE_ERRORS = np.radians([0.08, 2.0 / 60.0, -1.5 / 60.0])
"""True azimuth offset and level errors of the table (the bench believes zero)."""
GEOMETRY = model.Geometry(SITE, np.zeros(3), Rotation.identity())
FULL_PLAN = ([(o, m, i, 0.0, "outer") for _, o, m, i in plan.static_positions(4)]
             + [(0.0, m, i, r, axis) for _, axis, r, m, i in plan.rate_tests(30.0)])


def truth(unit: UnitDefinition) -> np.ndarray:
    theta = np.zeros(model.SIZE)
    theta[model.SLICES["gyro.bias"]] = unit.gyro.bias
    theta[model.SLICES["gyro.gain"]] = (unit.gyro.gain - np.eye(3)).ravel()
    theta[model.SLICES["gyro.g_sensitivity"]] = unit.gyro.g_sensitivity.ravel()
    theta[model.SLICES["accel.bias"]] = unit.accel.bias
    theta[model.SLICES["accel.gain"]] = (unit.accel.gain - np.eye(3)).ravel()
    for group, value in zip(model.TABLE_GROUPS, TABLE_ERRORS):
        theta[model.SLICES[group]] = value
    return theta


def tolerance(theta: np.ndarray) -> np.ndarray:
    """The issue's bound: 2 % + (0.001 deg/h, 2 ug, 5 ppm, 0.01 mrad) per kind of parameter."""
    floor = np.zeros(model.SIZE)
    floor[model.SLICES["gyro.bias"]] = 0.001 * DEG_PER_HOUR
    floor[model.SLICES["gyro.g_sensitivity"]] = 0.001 * DEG_PER_HOUR / 9.80665
    floor[model.SLICES["accel.bias"]] = 2.0 * MICRO_G
    for sensor in ("gyro", "accel"):
        gain = np.full((3, 3), 0.01e-3)
        np.fill_diagonal(gain, 5e-6)
        floor[model.SLICES[f"{sensor}.gain"]] = gain.ravel()
    floor[model.SLICES["table.azimuth_offset"]] = math.radians(0.001)
    floor[model.SLICES["table.level_pitch"]] = floor[model.SLICES["table.level_roll"]] = math.radians(1 / 3600)
    return 0.02 * np.abs(theta) + floor


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_noise_free_unit_is_recovered_exactly(seed):
    unit = constant_errors_unit(seed)
    windows = sensed_windows(unit, SITE, Rotation.from_euler("ZYX", TABLE_ERRORS), FULL_PLAN, 30.0, 24.0, seed)
    estimate = fit.estimate(windows, GEOMETRY)
    expected = truth(unit)
    error = np.abs(estimate.theta - expected)
    assert np.all(error <= tolerance(expected)), [model.NAMES[k] for k in np.flatnonzero(error > tolerance(expected))]
    # far inside the bound: the model is the sensors' physics, Earth rate and gravity included
    assert error[model.SLICES["gyro.bias"]].max() < 1e-6 * DEG_PER_HOUR
    assert math.degrees(abs(estimate.theta[model.SLICES["table.azimuth_offset"]][0] - TABLE_ERRORS[0])) < 1e-6


def white_noise_unit() -> UnitDefinition:
    """The paper's unit with only white noise: its errors are the same constants in every window."""
    unit = load_unit(ROOT / "fixtures" / "units" / "sim-paper.toml")
    quiet = {"bias_repeatability": np.zeros(3), "bias_instability": np.zeros(3)}
    return dataclasses.replace(unit, gyro=dataclasses.replace(unit.gyro, **quiet),
                               accel=dataclasses.replace(unit.accel, **quiet))


def implied_sigma(unit: UnitDefinition, windows: list, theta: np.ndarray) -> np.ndarray:
    """What the unit's white noise and the windows' durations imply: (J^T W J)^-1 with sigma = N / sqrt(T)."""
    sigma = np.array([np.concatenate([unit.gyro.white_noise, unit.accel.white_noise]) / math.sqrt(w.duration)
                      for w in windows]).ravel()
    jacobian = model.jacobian(theta, windows, GEOMETRY) / sigma[:, None]
    return np.sqrt(np.diag(np.linalg.inv(jacobian.T @ jacobian)))


def test_with_noise_the_estimates_scatter_as_their_uncertainties_say_and_those_are_efficient():
    unit = white_noise_unit()
    expected = truth(unit)
    z, ratios = [], []
    for seed in range(12):
        windows = sensed_windows(unit, SITE, Rotation.from_euler("ZYX", TABLE_ERRORS), FULL_PLAN, 60.0, 24.0, seed)
        estimate = fit.estimate(windows, GEOMETRY)
        z.append((estimate.theta - expected) / estimate.sigma)
        ratios.append(estimate.sigma / implied_sigma(unit, windows, expected))
    z, ratios = np.array(z), np.array(ratios)
    assert np.mean(np.abs(z) > 3.0) < 0.01 and np.abs(z).max() < 4.5
    for group, columns in model.SLICES.items():  # pooled over seeds and axes: about 1, as for a unit normal
        assert 0.6 < math.sqrt(np.mean(z[:, columns] ** 2)) < 1.4, group
    assert np.all((ratios > 1 / 1.5) & (ratios < 1.5)), ratios.min(axis=0).round(2)


def test_positions_that_leave_a_parameter_undetermined_are_named():
    outer_rates = [window for window in FULL_PLAN if window[3] and window[4] == "outer"]
    level_only = [(o, 0.0, 0.0, 0.0, "outer") for o in (0.0, 90.0, 180.0, 270.0)] + outer_rates
    windows = sensed_windows(constant_errors_unit(1), SITE, Rotation.identity(), level_only, 10.0, 24.0, 1)
    with pytest.raises(fit.NotObservable, match=r"accel\.bias\[2\].*accel\.gain\[8\]|accel\.gain\[8\]"):
        fit.estimate(windows, GEOMETRY)


def test_composed_coefficients_cancel_the_errors_of_a_unit_that_already_had_some():
    """Calibrating a calibrated unit: the new coefficients act on the raw data, not on the old output."""
    unit = constant_errors_unit(4)
    rng = np.random.default_rng(0)
    stored_si = {sensor: (rng.normal(0, 1e-6, 3), rng.normal(0, 200e-6, 3), rng.normal(0, 0.3e-3, (3, 3)) * (1 - np.eye(3)))
                 for sensor in ("gyro", "accel")}
    stored = Calibration(triad_from_si(*stored_si["gyro"], "gyro"), triad_from_si(*stored_si["accel"], "accel"))
    true_rate, true_force = rng.normal(0, 0.1, 3), rng.normal(0, 5.0, 3)
    raw = {"gyro": unit.gyro.gain @ true_rate + unit.gyro.bias, "accel": unit.accel.gain @ true_force + unit.accel.bias}
    # the errors of the stored coefficients' output: out = (I + K) true + b
    theta = np.zeros(model.SIZE)
    for sensor, errors in (("gyro", unit.gyro), ("accel", unit.accel)):
        bias0, scale0, misalignment0 = triad_to_si(getattr(stored, sensor), sensor)
        gain0 = np.eye(3) + np.diag(scale0) + misalignment0
        theta[model.SLICES[f"{sensor}.gain"]] = (np.linalg.solve(gain0, errors.gain) - np.eye(3)).ravel()
        theta[model.SLICES[f"{sensor}.bias"]] = np.linalg.solve(gain0, errors.bias - bias0)
    estimate = fit.Estimate(theta, np.zeros((model.SIZE, model.SIZE)), tuple(model.GROUPS), 0.0, 1, np.zeros((1, 6)))
    new = coefficients.corrected(stored, estimate)
    for sensor, true in (("gyro", true_rate), ("accel", true_force)):
        corrected = SiTriad(*triad_to_si(getattr(new, sensor), sensor)).correct(raw[sensor][None, :], 1.0)[0]
        np.testing.assert_allclose(corrected, true, rtol=0, atol=1e-9 * np.abs(true).max())
