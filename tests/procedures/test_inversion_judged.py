"""The static characteristic's error inversion judged against the a-priori σ of its positions (scripted units)."""

from fake_session import run_procedure

PLAN = {"outer_step_deg": "90", "middle_max_deg": "30", "inner_step_deg": "180", "dwell_s": "0", "settle_s": "0",
        "average_s": "1"}


def test_heading_errors_no_constant_drift_and_bias_can_explain_are_withheld_in_tracking_mode():
    run = run_procedure("static_characteristic", {**PLAN, "passes": "2"},
                        errors=lambda angles, n: (0.2 if angles[0] == 90.0 else 0.0, 0.0, 0.0))
    section = run.results["error_inversion"]
    assert section["withheld"].startswith("not valid for this campaign: χ² = ")
    assert "tracking mode the level and azimuth loops have not settled" in section["withheld"]
    assert section["fit"]["p_value"] < 1e-3 and section["fit"]["dof"] == section["diagnosis"]["dof"]


def test_one_pass_in_tracking_mode_cannot_show_the_fit_valid_and_withholds_it():
    run = run_procedure("static_characteristic", {**PLAN, "passes": "1"}, errors=lambda angles, n: (0.01, 0.0, 0.0))
    section = run.results["error_inversion"]
    assert section["fit"]["chi_square"] is None
    assert "not judged: no a-priori σ of the errors (one pass)" in section["fit"]["statement"]
    assert section["withheld"].startswith("not valid for this campaign: the fit cannot be judged")
    _nothing_from_the_estimates(section)


def test_one_pass_in_realign_mode_is_stated_not_judged():
    run = run_procedure("static_characteristic", {**PLAN, "passes": "1", "mode": "realign"},
                        errors=lambda angles, n: (0.01, 0.0, 0.0))
    section = run.results["error_inversion"]
    assert section["withheld"] is None and section["fit"]["chi_square"] is None
    assert section["gyro_drift_dph"] is not None


def test_a_withheld_fit_leaves_nothing_computed_from_its_estimates():
    run = run_procedure("static_characteristic", {**PLAN, "passes": "2"},
                        errors=lambda angles, n: (0.2 if angles[0] == 90.0 else 0.0, 0.0, 0.0))
    _nothing_from_the_estimates(run.results["error_inversion"])


def _nothing_from_the_estimates(section: dict) -> None:
    """Only the measured errors per position and the judged fit's statement; the estimates under diagnosis."""
    for key in ("gyro_drift_dph", "accel_bias_ug", "chi_square", "rms_residual_deg", "channel_sigma_deg"):
        assert key not in section, key
    assert "χ²" not in section["observability"]
    for row in section["positions"]:
        assert set(row) == {"outer_deg", "middle_deg", "inner_deg", "heading_error_deg", "pitch_error_deg",
                            "roll_error_deg"}
    assert "gyro_drift_dph" in section["diagnosis"]
