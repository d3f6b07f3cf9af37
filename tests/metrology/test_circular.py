"""Circular statistics of headings across 0/360°."""

import numpy as np
import pytest

from bench.metrology.circular import heading_statistics, wrap180


def test_headings_at_359_9_and_0_1_have_mean_0_spread_0_2_and_the_linear_sigma_of_their_deviations():
    stats = heading_statistics([359.9, 0.1, 359.9, 0.1])
    assert stats.mean_deg == pytest.approx(0.0, abs=1e-9)
    assert stats.deviations_deg == pytest.approx((-0.1, 0.1, -0.1, 0.1))
    assert stats.spread_deg == pytest.approx(0.2)
    assert stats.sigma_deg == pytest.approx(np.std([-0.1, 0.1, -0.1, 0.1], ddof=1))
    assert stats.circular_sigma_deg == pytest.approx(0.1, rel=1e-3)


def test_the_statistics_do_not_depend_on_where_the_circle_is_cut():
    rng = np.random.default_rng(3)
    errors = rng.normal(0.0, 0.05, 26)
    for true in (0.0, 0.02, 90.0, 359.98, 180.0):
        stats = heading_statistics((true + errors) % 360.0)
        assert wrap180(stats.mean_deg - true - errors.mean()) == pytest.approx(0.0, abs=1e-6)  # third order
        assert stats.sigma_deg == pytest.approx(np.std(errors, ddof=1))
        assert stats.spread_deg == pytest.approx(np.ptp(errors))


def test_headings_with_no_mean_direction_are_an_error():
    with pytest.raises(ValueError, match="no circular mean"):
        heading_statistics([0.0, 90.0, 180.0, 270.0])
