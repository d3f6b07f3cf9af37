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
    assert section["fit"]["p_value"] < 1e-3 and section["fit"]["dof"] == section["dof"]


def test_one_pass_cannot_judge_the_fit_and_says_so():
    run = run_procedure("static_characteristic", {**PLAN, "passes": "1"}, errors=lambda angles, n: (0.01, 0.0, 0.0))
    section = run.results["error_inversion"]
    assert section["withheld"] is None and section["fit"]["chi_square"] is None
    assert "not judged: no a-priori σ of the errors (one pass)" in section["fit"]["statement"]
