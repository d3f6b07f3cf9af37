"""Gyro drift and accelerometer bias from attitude errors: synthetic data from the error equations.

The equations themselves are checked against the simulation in tests/gyrocompass/test_error_equations.py;
here the inversion is checked against them: exact recovery, honest covariance, the rank check.
"""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from bench.analysis import error_inversion as ei
from bench.analysis.error_inversion_section import section
from bench.physics.earth import DEG_PER_HOUR, MICRO_G, Site

ROOT = Path(__file__).parents[2]
SITE = Site(math.radians(51.53), 9.8118)
UNITS = np.array([DEG_PER_HOUR] * 3 + [MICRO_G] * 3)
TRUE = np.array([0.03, -0.04, 0.02, 80.0, -60.0, 50.0]) * UNITS
NOISE = np.radians([0.02, 0.002, 0.003])
"""σ of heading, pitch, roll errors: heading noise an order of magnitude above the level noise, as on the bench."""


def default_plan() -> list[tuple[float, float, float]]:
    spec = importlib.util.spec_from_file_location("static_characteristic", ROOT / "procedures/static_characteristic.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.positions(module.PARAMETERS.resolve({}))


PLAN = default_plan()
ATTITUDES = ei.table_attitudes(PLAN)


def errors(model: ei.ErrorModel, x: np.ndarray, attitudes=ATTITUDES) -> np.ndarray:
    return np.array([model.errors(a, x) for a in attitudes])


@pytest.mark.parametrize("mode", ["realign", "tracking"])
def test_exact_errors_are_recovered_exactly(mode):
    model = ei.ErrorModel.for_unit(mode, SITE)
    inversion = ei.invert(model, ATTITUDES, errors(model, TRUE))
    assert inversion.rank == 6 and inversion.unobservable == []
    np.testing.assert_allclose(inversion.estimate, TRUE, rtol=1e-9)
    assert np.max(np.abs(inversion.residuals)) < 1e-12
    heading_e = np.array([a.as_matrix()[1] @ TRUE[:3] for a in ATTITUDES])
    np.testing.assert_allclose(inversion.east_drift, heading_e, rtol=1e-9, atol=1e-18)
    np.testing.assert_allclose(inversion.east_drift_measured, heading_e, rtol=1e-9, atol=1e-18)


@pytest.mark.parametrize("given_sigma", [True, False])
def test_covariance_matches_the_spread_of_noisy_estimates(given_sigma):
    model = ei.ErrorModel.for_unit("realign", SITE)
    clean = errors(model, TRUE)
    estimates, sigmas = [], []
    for seed in range(300):
        noisy = clean + np.random.default_rng(seed).normal(0.0, NOISE, clean.shape)
        inversion = ei.invert(model, ATTITUDES, noisy, sigma=NOISE if given_sigma else None)
        estimates.append(inversion.estimate)
        sigmas.append(inversion.sigma())
    estimates, sigmas = np.array(estimates), np.array(sigmas)
    normalised = (estimates - TRUE) / sigmas
    assert np.mean(np.abs(normalised) < 3.0) > 0.99
    ratio = np.std(estimates, axis=0, ddof=1) / np.sqrt(np.mean(sigmas**2, axis=0))
    assert np.all(np.abs(ratio - 1.0) < 0.2), ratio
    if not given_sigma:  # the per-channel variances are found from the residuals
        assert abs(inversion.channel_sigma[0] / NOISE[0] - 1.0) < 0.5


def test_a_priori_chi_square_follows_its_distribution():
    model = ei.ErrorModel.for_unit("realign", SITE)
    clean = errors(model, TRUE)
    p_values = [ei.invert(model, ATTITUDES, clean + np.random.default_rng(s).normal(0.0, NOISE, clean.shape),
                          sigma=NOISE).p_value for s in range(200)]
    assert 0.4 < np.mean(p_values) < 0.6  # uniform under the model
    wrong = ei.invert(model, ATTITUDES, clean + np.random.default_rng(1).normal(0.0, 3 * NOISE, clean.shape),
                      sigma=NOISE)
    assert wrong.p_value < 1e-6


def test_level_positions_cannot_see_the_vertical_axis():
    level = ei.table_attitudes([(a, 0.0, 0.0) for a in range(0, 360, 45)])
    realign = ei.invert(ei.ErrorModel.for_unit("realign", SITE), level, errors(ei.ErrorModel.for_unit("realign", SITE),
                                                                              TRUE, level))
    assert realign.rank == 4 and realign.unobservable == ["gyro z", "accel z"]
    assert np.isnan(realign.estimate[[2, 5]]).all() and np.isnan(realign.sigma()[[2, 5]]).all()
    np.testing.assert_allclose(realign.estimate[[0, 1, 3, 4]], TRUE[[0, 1, 3, 4]], rtol=1e-9)
    assert np.isfinite(realign.east_drift).all()  # the east projection never involves the vertical axis
    # tracking: the vertical drift turns the free frame (-r T/2 of heading), so it is seen at level too
    tracking = ei.ErrorModel.for_unit("tracking", SITE)
    assert ei.invert(tracking, level, errors(tracking, TRUE, level)).unobservable == ["accel z"]


def test_a_single_position_names_its_blind_combinations():
    one = ei.table_attitudes([(30.0, 0.0, 0.0)])
    model = ei.ErrorModel.for_unit("realign", SITE)
    inversion = ei.invert(model, one, errors(model, TRUE, one))
    assert inversion.rank == 3 and len(inversion.unobservable) == 3
    assert "gyro z" in inversion.unobservable and "accel z" in inversion.unobservable
    mixed = next(text for text in inversion.unobservable if text not in ("gyro z", "accel z"))
    assert mixed.startswith("gyro x") and "gyro y" in mixed  # drift along the north of heading 30°


def test_the_results_section_is_in_interface_units_with_nulls_for_what_is_not_seen():
    level = [(a, 0.0, 0.0) for a in range(0, 360, 90)]
    model = ei.ErrorModel.for_unit("realign", SITE)
    attitudes = ei.table_attitudes(level)
    inversion = ei.invert(model, attitudes, errors(model, TRUE, attitudes))
    data = section(model, inversion, [{"outer_deg": o, "middle_deg": m, "inner_deg": i} for o, m, i in level])
    assert "verdict" not in data
    assert data["gyro_drift_dph"][2] is None and data["accel_bias_u_ug"][2] is None
    assert data["gyro_drift_dph"][0] == pytest.approx(0.03, rel=1e-9)
    assert data["accel_bias_ug"][1] == pytest.approx(-60.0, rel=1e-9)
    assert "not observable" in data["observability"] and "gyro z" in data["observability"]
    row = data["positions"][1]
    assert row["heading_error_deg"] == pytest.approx(row["predicted_heading_error_deg"] + row["heading_residual_deg"])
