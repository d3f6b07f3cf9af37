"""The verdict banner's decision text: each measurement's own rule, from its event, never one fixed text."""

from bench.engine.events import Measurement
from bench.gui.procedure_panel import decision_text

GUARDED = "guarded acceptance (ILAC-G8:2019, w = U, U the result's expanded uncertainty): PASS only when …"
SIMPLE = "simple acceptance (ILAC-G8:2019, guard band w = 0): PASS when the result is within its limits"


def test_each_judged_measurement_states_its_own_rule():
    text = decision_text([Measurement("run-to-run sigma of heading", 0.05, "deg", high=0.054, verdict="PASS",
                                      rule=GUARDED),
                          Measurement("run-to-run spread of heading", 0.2, "deg", high=0.3, verdict="PASS",
                                      rule=SIMPLE),
                          Measurement("mean heading", 12.0, "deg", verdict="INFO")])
    assert "run-to-run sigma of heading 0.05 deg ≤ 0.054 deg: PASS. Decision rule: guarded acceptance" in text
    assert "run-to-run spread of heading 0.2 deg ≤ 0.3 deg: PASS. Decision rule: simple acceptance" in text
    assert "mean heading" not in text and text.startswith("The campaign passes only when every judged")


def test_a_measurement_without_a_rule_says_so():
    assert "Decision rule: not stated." in decision_text([Measurement("x", 1.0, "deg", high=2.0, verdict="PASS")])
    assert decision_text([]).endswith("No judged measurement.")
