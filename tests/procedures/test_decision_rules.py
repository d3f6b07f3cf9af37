"""The decision rule chosen by a procedure parameter, on scripted units: rule, applied limit, U and risk recorded."""

import numpy as np
import pytest
from scipy.stats import t as student_t

from fake_session import run_procedure

SMALL = {"mode": "realign", "outer_step_deg": "90", "middle_max_deg": "0", "inner_step_deg": "180",
         "dwell_s": "0", "settle_s": "0", "average_s": "1"}
"""Five positions (outer 0, 90, 180, 270; inner 180), realigned at each one so every pass is a new power-on."""
POSITIONS = 5
PASS_OFFSET = (-0.01, 0.0, 0.01)


def marginal_unit(angles, power_ons):  # noqa: ANN001
    """Heading error 0.335° at outer 90° (inside 0.34°, above 0.34° − U), pass-to-pass scatter ±0.01°."""
    offset = PASS_OFFSET[(power_ons - 2) // POSITIONS]
    return (0.335 if angles[0] == 90.0 else 0.05) + offset, 0.0, 0.0


def max_error(run):  # noqa: ANN001
    return next(m for m in run.engine.context.measurements if m.name == "static max |heading error|")


def test_guarded_acceptance_w_equals_u_turns_a_marginal_unit_from_pass_to_fail():
    simple = run_procedure("static_characteristic", SMALL, errors=marginal_unit)
    guarded = run_procedure("static_characteristic", {**SMALL, "decision_rule": "guarded-acceptance"},
                            errors=marginal_unit)
    a, b = max_error(simple), max_error(guarded)
    assert a.value == b.value == pytest.approx(0.335)
    assert a.uncertainty == b.uncertainty and 0.004 < a.uncertainty < 0.008      # pooled s = 0.01 over √3 passes
    assert (a.verdict, a.acceptance_high) == ("PASS", 0.34)
    section = guarded.results["static_characteristic"]["budget"]
    # one position dominates: the Monte Carlo distribution is nearly t (pooled s, 10 degrees of freedom), and the
    # guard solved on it is the upper side of its interval, within Monte Carlo noise of U
    assert b.acceptance_high == pytest.approx(0.34 - (b.interval[1] - b.value))
    assert b.acceptance_high == pytest.approx(0.34 - section["U"], abs=2e-4) and b.acceptance_high < 0.335
    assert (b.verdict, guarded.results["verdict"]) == ("FAIL", "FAIL") and simple.results["verdict"] == "PASS"
    assert a.rule.startswith("simple acceptance")
    assert b.rule.startswith("guarded acceptance (ILAC-G8:2019, w = U, U the result")
    # the PASS may be false: the mean's t distribution (pooled s = 0.01 over 5 × 2 degrees of freedom, / √3)
    assert a.risk == pytest.approx(student_t.sf((0.34 - 0.335) / (0.01 / np.sqrt(3)), 10), rel=0.03)
    assert b.risk == pytest.approx(1.0 - a.risk)                                  # the FAIL may be false
    recorded = next(m for m in guarded.results["measurements"] if m["name"] == "static max |heading error|")
    assert recorded["acceptance_high"] == b.acceptance_high and recorded["risk"] == b.risk
    assert "acceptance limit" in guarded.results["static_characteristic"]["failures"][0]


def test_the_acceptance_takes_one_rule_for_both_parts():
    run = run_procedure("acceptance", {"decision_rule": "max-false-accept", "max_false_accept": "0.05",
                                       **{f"static.{k}": v for k, v in SMALL.items()}, "run_to_run.runs": "6"},
                        errors=lambda angles, n: (0.01 * (n % 3), 0.0, 0.0))
    rules = {m.name: m.rule for m in run.engine.context.measurements}
    assert rules["static max |heading error|"].startswith("maximum specific false-accept risk 5 %")
    assert rules["run-to-run sigma of heading"].startswith("maximum specific false-accept risk 5 %")
    # the spread has its own distribution (the range of n runs): the rule applies to it, with a risk above 0
    assert rules["run-to-run spread of heading"].startswith("maximum specific false-accept risk 5 %")
    spread = next(m for m in run.engine.context.measurements if m.name == "run-to-run spread of heading")
    assert spread.uncertainty > 0 and 0 < spread.risk < 1


def test_run_to_run_headings_straddling_north_are_circular_statistics():
    run = run_procedure("run_to_run", {"runs": "6", "average_s": "1"},
                        errors=lambda angles, n: (0.1 if n % 2 else -0.1, 0.0, 0.0))
    section = run.results["run_to_run"]
    assert sorted({round(h, 6) for h in section["headings_deg"]}) == [0.1, 359.9]
    assert section["mean_heading_deg"] == pytest.approx(0.0, abs=1e-9)
    assert section["sigma_heading_deg"] == pytest.approx(np.std([0.1, -0.1] * 3, ddof=1))
    assert section["spread_heading_deg"] == pytest.approx(0.2)
    assert section["deviations_deg"] == pytest.approx([0.1, -0.1] * 3)
    assert section["budget"]["u"] > 0 and section["budget"]["interval"][0] < section["sigma_heading_deg"]
