"""The noise report warns when σ_min lies at the record's longest τ, and says how long the record would have to be."""

from __future__ import annotations

import numpy as np

from bench.analysis.noise_resolution import BEYOND, model_adev, resolution_warnings


def _section(arw: float, bias: float, rrw: float, duration_s: float, tau_last: float) -> dict:
    """A gyro noise section with the same terms on every axis; σ_min at the model's lowest point on the record's τ."""
    tau = np.logspace(-1, np.log10(tau_last), 20)
    section = {"duration_s": duration_s, "allan": {"tau_s": tau.tolist()},
               "gyro_arw_deg_rth": [arw] * 3, "gyro_bias_instability_dph": [bias] * 3, "gyro_rrw_dph_rth": [rrw] * 3,
               "gyro_quantization_arcsec": [0.0] * 3, "gyro_bias_instability_u_dph": [0.009] * 3}
    curve = model_adev(section, "gyro", 0, tau)
    section["gyro_allan_min_tau_s"] = [float(tau[int(np.argmin(curve))])] * 3
    return section


def test_a_record_that_reaches_the_minimum_and_the_rise_is_not_warned_of():
    # N = 0.001 deg/rt-h, K = 0.01 deg/h/rt-h: the minimum near tau = sqrt(3) N / K = 620 s, well inside 36 000 s
    assert resolution_warnings(_section(0.001, 0.0, 0.01, 360_000.0, 36_000.0)) == []


def test_a_short_record_names_its_longest_tau_and_the_length_needed_to_see_the_minimum():
    section = _section(0.001, 0.0, 0.01, 3600.0, 360.0)  # 1 h, longest tau 360 s: sigma still falling there
    warnings = resolution_warnings(section)
    assert len(warnings) == 3 and warnings[0].startswith("gyro x: σ_min lies at the longest τ (360 s) of this 1 h")
    assert "B = 0 ± 0.009 °/h" in warnings[0] and "not resolved" in warnings[0]
    minimum = np.sqrt(3.0) * 0.06 / (0.01 / 60.0)  # the model's minimum, s
    needed_h = BEYOND * minimum * 10.0 / 3600.0    # this record's length / longest tau is 10
    assert "minimum is near τ = 6" in warnings[0]
    assert f"at least {needed_h:.3g} h long" in warnings[0]


def test_white_noise_alone_has_no_minimum_and_asks_for_a_longer_record_than_three_times():
    warnings = resolution_warnings(_section(0.001, 0.0, 0.0, 3600.0, 360.0))
    assert "no minimum within 4 decades" in warnings[0] and "at least 3 h long (3× this one)" in warnings[0]
