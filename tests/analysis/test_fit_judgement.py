"""The error inversion judged by χ² against a-priori σ: valid when the model explains the data, withheld when not."""

import math

import numpy as np
import pytest

from bench.analysis import error_inversion as ei
from bench.analysis.error_inversion_section import section
from bench.physics.earth import DEG_PER_HOUR, MICRO_G, Site

SITE = Site(math.radians(51.53), 9.8118)
TRUE = np.array([0.03, -0.04, 0.02, 80.0, -60.0, 50.0]) * np.array([DEG_PER_HOUR] * 3 + [MICRO_G] * 3)
ANGLES = [(a, 0.0, 0.0) for a in range(0, 360, 45)] + [(0.0, m, 0.0) for m in (-60, -30, 30, 60)] + \
         [(0.0, 0.0, r) for r in range(45, 360, 45)]
ATTITUDES = ei.table_attitudes(ANGLES)
NOISE = np.radians([0.02, 0.002, 0.003])


def measured(model, seed, extra=0.0):  # noqa: ANN001
    clean = np.array([model.errors(a, TRUE) for a in ATTITUDES])
    unmodelled = extra * np.sin(np.arange(len(ATTITUDES)))[:, None] * np.array([1.0, 0.0, 0.0])
    return clean + unmodelled + np.random.default_rng(seed).normal(0.0, NOISE, clean.shape)


@pytest.mark.parametrize("mode", ["realign", "tracking"])
def test_data_the_model_explains_to_its_a_priori_sigma_give_valid_estimates_within_3_sigma(mode):
    model = ei.ErrorModel.for_unit(mode, SITE)
    sigma = np.broadcast_to(NOISE, (len(ATTITUDES), 3))
    for seed in range(6):
        inversion = ei.invert(model, ATTITUDES, measured(model, seed))
        judgement = ei.judge(model, inversion, sigma)
        assert judgement.withheld is None and judgement.p_value >= ei.FIT_P_MIN, judgement
        assert np.all(np.abs(inversion.estimate - TRUE) < 3.0 * inversion.sigma()), seed


def test_residuals_far_above_the_a_priori_sigma_withhold_the_estimates_with_the_reason():
    model = ei.ErrorModel.for_unit("tracking", SITE)
    inversion = ei.invert(model, ATTITUDES, measured(model, 0, extra=math.radians(0.1)))
    # the residual-variance σ makes χ² its degrees of freedom by construction: no judgement from it
    assert inversion.chi_square == pytest.approx(inversion.dof, rel=0.05)
    judgement = ei.judge(model, inversion, np.broadcast_to(NOISE, (len(ATTITUDES), 3)))
    assert judgement.withheld.startswith("not valid for this campaign: χ² = ")
    assert "tracking mode" in judgement.withheld and judgement.p_value < ei.FIT_P_MIN
    data = section(model, inversion, [{"outer_deg": o, "middle_deg": m, "inner_deg": i} for o, m, i in ANGLES],
                   600.0, judgement)
    assert data["withheld"] == judgement.withheld and data["fit"]["statement"].startswith("The estimates are withheld")
    assert "gyro_drift_dph" not in data and "predicted_heading_error_deg" not in data["positions"][0]


def test_without_a_priori_sigma_the_fit_is_not_judged_and_says_why():
    model = ei.ErrorModel.for_unit("realign", SITE)
    judgement = ei.judge(model, ei.invert(model, ATTITUDES, measured(model, 1)), None)
    assert judgement.withheld is None and judgement.chi_square is None
    assert "not judged: no a-priori σ of the errors (one pass)" in judgement.statement
