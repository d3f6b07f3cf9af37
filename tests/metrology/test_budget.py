"""GUM budgets of the static maximum and the run-to-run sigma, validated by Monte Carlo (JCGM 101)."""

import math

import numpy as np
import pytest
from scipy.stats import chi2

from bench.metrology.budget import run_to_run_sigma, static_max, tur


def test_the_static_maximum_combines_reference_repeatability_and_resolution():
    passes = np.array([[0.10, 0.11, 0.12], [0.30, 0.31, 0.32], [-0.05, -0.04, -0.03]])
    b = static_max(passes, u_reference=0.02, resolution=0.001)
    assert b.value == pytest.approx(0.31)
    names = [i.name for i in b.inputs]
    assert any("reference" in n for n in names) and any("repeatability" in n for n in names)
    repeat = next(i for i in b.inputs if "repeatability" in i.name)
    assert repeat.u == pytest.approx(0.01 / math.sqrt(3)) and repeat.dof == 6
    assert b.u_analytic == pytest.approx(math.sqrt(0.02 ** 2 + 0.01 ** 2 / 3 + 0.001 ** 2 / 12))
    # one position dominates: the maximum is nearly linear, Monte Carlo agrees with the analytic u
    assert b.monte_carlo.u == pytest.approx(b.u_analytic, rel=0.05)
    assert tur(b, 0.34) == pytest.approx(0.34 / b.U)


def test_a_maximum_over_many_equal_positions_is_not_linear_and_monte_carlo_is_stated():
    passes = np.zeros((19, 3)) + np.array([-0.01, 0.0, 0.01])     # every position at 0: the max of |noise|
    b = static_max(passes, u_reference=1e-5, resolution=1e-4)
    assert not b.monte_carlo.adequate and b.method.startswith("Monte Carlo")
    assert b.interval[0] > b.value                                   # the max of noisy means is biased upward
    assert b.U == pytest.approx(0.5 * (b.monte_carlo.high - b.monte_carlo.low))


def test_one_pass_has_no_repeatability_and_says_so():
    b = static_max(np.array([[0.1], [0.2]]), u_reference=0.01, resolution=0.001)
    assert b.notes and "One pass" in b.notes[0]


def test_the_sigma_over_runs_has_the_chi_square_interval_and_the_reference_cancels():
    deviations = np.random.default_rng(2).normal(0.0, 0.05, 26)
    b = run_to_run_sigma(deviations, u_reference=0.06)
    s = np.std(deviations, ddof=1)
    low, high = s * np.sqrt(25 / chi2.ppf([1 - 0.02275, 0.02275], 25))
    assert b.interval == pytest.approx((low, high), rel=0.01)
    assert next(i for i in b.inputs if "reference" in i.name).contribution == 0.0
    assert b.to_dict()["inputs"][1]["dof"] is None
