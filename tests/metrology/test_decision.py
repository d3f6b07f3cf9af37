"""Decision rules (ILAC-G8:2019, JCGM 106:2012): applied limits, verdicts and specific risks."""

import math

import pytest
from scipy.stats import chi2, norm

from bench.metrology.decision import Rule, decide, false_accept
from bench.metrology.distribution import ScaledChi2


def test_simple_acceptance_applies_the_limit_and_states_the_false_accept_risk():
    d = decide(Rule(), 0.30, 0.03, None, 0.34)
    assert (d.verdict, d.acceptance_high) == ("PASS", 0.34)
    assert d.risk == pytest.approx(norm.sf(0.04 / 0.03))
    at_limit = decide(Rule(), 0.34, 0.03, None, 0.34)
    assert at_limit.verdict == "PASS" and at_limit.risk == pytest.approx(0.5)


def test_guarded_acceptance_w_equals_u_fails_a_result_between_the_guarded_limit_and_the_limit():
    d = decide(Rule("guarded-acceptance"), 0.30, 0.03, None, 0.34)
    assert d.acceptance_high == pytest.approx(0.28) and d.verdict == "FAIL"
    assert d.risk == pytest.approx(1 - norm.sf(0.04 / 0.03))   # the probability that the FAIL is false
    below = decide(Rule("guarded-acceptance"), 0.27, 0.03, None, 0.34)
    assert below.verdict == "PASS" and below.risk <= 0.025
    stated = decide(Rule("guarded-acceptance"), 0.30, 0.03, None, 0.34, expanded=0.065)  # a result's own U
    assert stated.acceptance_high == pytest.approx(0.275)


def test_guard_band_r_times_u_and_guarded_rejection_widen_or_narrow_by_r_u():
    assert decide(Rule("guarded-acceptance", r=0.5), 0.0, 0.03, -0.34, 0.34).acceptance_high == pytest.approx(0.31)
    assert decide(Rule("guarded-acceptance", r=0.5), 0.0, 0.03, -0.34, 0.34).acceptance_low == pytest.approx(-0.31)
    rejection = decide(Rule("guarded-rejection"), 0.37, 0.03, None, 0.34)
    assert rejection.acceptance_high == pytest.approx(0.40) and rejection.verdict == "PASS"
    assert decide(Rule("guarded-rejection"), 0.41, 0.03, None, 0.34).verdict == "FAIL"


def test_maximum_false_accept_risk_accepts_exactly_the_results_at_or_below_that_risk():
    rule = Rule("max-false-accept", max_false_accept=0.05)
    d = decide(rule, 0.30, 0.03, None, 0.34)
    assert d.acceptance_high == pytest.approx(0.34 - norm.isf(0.05) * 0.03)
    assert d.verdict == "FAIL"
    two_sided = decide(rule, 0.0, 0.03, -0.1, 0.1)
    assert false_accept(two_sided.acceptance_high, 0.03, -0.1, 0.1) == pytest.approx(0.05)
    assert two_sided.acceptance_low == pytest.approx(-two_sided.acceptance_high)
    assert decide(rule, 0.0, 1.0, -0.1, 0.1).verdict == "FAIL"    # nothing can pass with u far above the tolerance


def test_a_rule_that_needs_u_on_a_result_without_one_is_simple_acceptance_and_says_so():
    d = decide(Rule("guarded-acceptance"), 0.33, None, None, 0.34)
    assert d.verdict == "PASS" and d.risk is None and d.acceptance_high == 0.34
    assert "needs the result's uncertainty" in d.rule and d.rule.startswith("simple acceptance")


def test_a_rule_out_of_range_is_refused():
    with pytest.raises(ValueError, match="decision rule"):
        Rule("guarded")
    with pytest.raises(ValueError):
        Rule("max-false-accept", max_false_accept=0.6)
    assert math.isclose(false_accept(0.5, 0.0, None, 0.34), 1.0)


def test_the_risk_and_the_guarded_limit_of_a_sigma_are_solved_on_chi_square():
    """σ over 26 runs against 0.054°: P(true σ > limit) from χ² with 25 degrees of freedom, not a normal."""
    d = decide(Rule("guarded-acceptance"), 0.05, 0.007, None, 0.054, distribution=ScaledChi2(0.05, 25))
    assert d.risk == pytest.approx(1.0 - chi2.cdf(25 * 0.05 ** 2 / 0.054 ** 2, 25))
    assert d.risk != pytest.approx(1.0 - norm.sf(0.004 / 0.007), rel=0.05)
    # the guarded limit: the σ whose 95.45 % interval just reaches the limit (0.0388°, not L − U = 0.036°)
    assert d.acceptance_high == pytest.approx(0.054 * math.sqrt(chi2.ppf(0.02275, 25) / 25))
    assert d.acceptance_high == pytest.approx(0.0388, abs=1e-4)
    pfa = decide(Rule("max-false-accept", max_false_accept=0.05), 0.04, None, None, 0.054,
                 distribution=ScaledChi2(0.04, 25))
    assert ScaledChi2(pfa.acceptance_high, 25).sf(0.054) == pytest.approx(0.05)


def test_the_ilac_non_binary_statement_reads_the_coverage_interval_against_the_limit():
    statements = [decide(Rule("non-binary"), y, 0.01, None, 0.34).statement for y in (0.30, 0.33, 0.35, 0.38)]
    assert statements == ["pass", "conditional pass", "conditional fail", "fail"]
    verdicts = [decide(Rule("non-binary"), y, 0.01, None, 0.34).verdict for y in (0.30, 0.33, 0.35, 0.38)]
    assert verdicts == ["PASS", "PASS", "FAIL", "FAIL"]
    assert decide(Rule(), 0.33, 0.01, None, 0.34).statement == "conditional pass"   # beside every rule
    assert decide(Rule(), 0.33, None, None, 0.34).statement is None                 # no u, no statement
