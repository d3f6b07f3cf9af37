"""Budgets of the static maximum, the run-to-run σ and spread, each on its own distribution (JCGM 101)."""

import math

import numpy as np
import pytest
from scipy.stats import chi2

from bench.metrology.budget import run_to_run_sigma, run_to_run_spread, static_max, tur
from bench.metrology.components import Component


def _common(u, sensitivities, name="azimuth offset"):
    return Component(name, u, np.asarray(sensitivities, float), True)


def test_the_static_maximum_combines_the_reference_components_and_the_repeatability():
    passes = np.array([[0.10, 0.11, 0.12], [0.30, 0.31, 0.32], [-0.05, -0.04, -0.03]])
    step = Component("outer angle", 0.001 / math.sqrt(12), np.ones(3), False)
    b = static_max(passes, [_common(0.02, [1, 1, 1]), step])
    assert b.value == pytest.approx(0.31)
    repeat = next(i for i in b.inputs if "repeatability" in i.name)
    assert repeat.u == pytest.approx(0.01 / math.sqrt(3)) and repeat.dof == 6     # alike: pooled
    assert b.u_analytic == pytest.approx(math.sqrt(0.02 ** 2 + 0.01 ** 2 / 3 + 0.001 ** 2 / 12))
    # one position dominates: the maximum is nearly linear, Monte Carlo agrees with the GUM to a few per cent
    assert b.monte_carlo.u == pytest.approx(b.u_analytic, rel=0.05)
    assert b.interval == pytest.approx((0.31 - 2 * b.u_analytic, 0.31 + 2 * b.u_analytic), rel=0.01)
    assert tur(b, 0.34) == pytest.approx(0.34 / b.U)
    assert b.to_dict()["reference_components"][0]["sensitivities"] == [1.0, 1.0, 1.0]


def test_a_maximum_over_many_equal_positions_is_asymmetric_and_states_no_k():
    passes = np.zeros((19, 3)) + np.array([-0.01, 0.0, 0.01])     # every position at 0: the max of |noise|
    b = static_max(passes, [_common(1e-5, np.ones(19))])
    assert not b.adequate and b.method.startswith("Monte Carlo") and b.k is None
    assert b.interval[0] > b.value                                   # the max of noisy means is biased upward
    assert b.U == pytest.approx(0.5 * (b.monte_carlo.high - b.monte_carlo.low))
    assert b.to_dict()["k"] is None and b.to_dict()["symmetric"] is False


def test_a_level_term_whose_sign_changes_between_positions_is_not_fully_correlated():
    """Two positions at +0.2 and -0.2: an azimuth error moves both alike (one of them always grows), a level
    error moves them oppositely (both grow or both shrink together): the maximum's distributions differ."""
    passes = np.array([[0.2, 0.2], [-0.2, -0.2]]) + np.array([-1e-4, 1e-4])
    azimuth = static_max(passes, [_common(0.05, [1, 1])]).decision_distribution()
    level = static_max(passes, [_common(0.05, [1.7, -1.7], "level roll")]).decision_distribution()
    # with the level term the maximum is 0.2 + 1.7 x |z|·0.05 half the time and 0.2 - ... the other half
    assert level.cdf(0.2) == pytest.approx(0.5, abs=0.01) and azimuth.cdf(0.2) < 0.01


def test_each_position_keeps_its_own_repeatability_when_the_variances_differ():
    rng = np.random.default_rng(3)
    passes = rng.normal(0.0, 0.01, (8, 3))
    passes[1] = [0.3, 0.05, 0.06]                      # a pass that had not settled
    passes[5] += 0.2                                   # the worst position, repeatable
    b = static_max(passes, [_common(1e-4, np.ones(8))])
    repeat = next(i for i in b.inputs if "repeatability" in i.name)
    assert "its own" in repeat.name and repeat.u == pytest.approx(np.std(passes[5], ddof=1) / math.sqrt(3))
    assert any("Bartlett" in n for n in b.notes)


def test_one_pass_has_no_repeatability_and_says_so():
    b = static_max(np.array([[0.1], [0.2]]), [_common(0.01, [1, 1])])
    assert b.notes and "One pass" in b.notes[0]


def test_the_sigma_over_runs_is_scaled_chi_square_with_its_own_interval_and_the_reference_cancels():
    deviations = np.random.default_rng(2).normal(0.0, 0.05, 26)
    b = run_to_run_sigma(deviations, u_reference=0.06)
    s = np.std(deviations, ddof=1)
    low, high = s * np.sqrt(25 / chi2.ppf([1 - 0.02275, 0.02275], 25))
    assert b.interval == pytest.approx((low, high), rel=1e-9) and b.k is None
    assert next(i for i in b.inputs if "reference" in i.name).contribution == 0.0
    assert b.to_dict()["inputs"][1]["dof"] is None
    d = b.decision_distribution()
    assert d.sf(0.054) == pytest.approx(chi2.cdf(25 * s ** 2 / 0.054 ** 2, 25))


def test_the_spread_has_an_uncertainty_and_a_risk_that_is_never_zero_at_the_limit():
    deviations = np.random.default_rng(4).normal(0.0, 0.05, 26)
    b = run_to_run_spread(deviations)
    assert b.value == pytest.approx(np.ptp(deviations)) and b.u > 0.1 * b.value
    d = b.decision_distribution()
    assert 0.3 < d.cdf(b.value) < 0.7 and 0.0 < d.sf(b.value + 2 * b.u) < 0.1


def test_a_result_linear_in_normal_inputs_keeps_u_equals_k_times_u():
    passes = np.array([[0.30, 0.30 + 1e-5], [0.0, 1e-5]])
    b = static_max(passes, [_common(0.05, [1, 1])])
    assert b.adequate and b.k == pytest.approx(2.0, rel=1e-4) and b.U == pytest.approx(b.k * b.u)
