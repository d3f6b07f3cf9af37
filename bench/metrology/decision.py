"""Decision rules for a result with its standard uncertainty (ILAC-G8:2019, JCGM 106:2012).

A rule turns the tolerance limits of a specification into the acceptance limits actually applied,
decides the verdict, and states the specific risk of that decision for that result: the probability
that an accepted result's true value lies outside the tolerance (false accept), or that a rejected
one's lies inside (false reject), for a normal distribution of the true value about the result.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from scipy.optimize import brentq
from scipy.stats import norm

from bench.engine.parameters import Parameter
from bench.outcome import Outcome

SIMPLE, GUARDED_ACCEPTANCE, GUARDED_REJECTION, MAX_FALSE_ACCEPT = (
    "simple", "guarded-acceptance", "guarded-rejection", "max-false-accept")
KINDS = (SIMPLE, GUARDED_ACCEPTANCE, GUARDED_REJECTION, MAX_FALSE_ACCEPT)


@dataclass(frozen=True)
class Rule:
    kind: str = SIMPLE
    r: float = 1.0
    """Guard band w = r·U for the guarded rules."""
    k: float = 2.0
    """Coverage factor of U = k·u for a result that states u alone."""
    max_false_accept: float = 0.025
    """The largest specific false-accept risk an accepted result may carry (MAX_FALSE_ACCEPT)."""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"decision rule {self.kind!r}: expected one of {', '.join(KINDS)}")
        if not (self.r >= 0.0 and self.k > 0.0 and 0.0 < self.max_false_accept < 0.5):
            raise ValueError(f"decision rule {self.kind!r}: r >= 0, k > 0 and 0 < max false accept < 0.5 expected")

    def text(self) -> str:
        """The rule as the report states it."""
        if self.kind == SIMPLE:
            return "simple acceptance (ILAC-G8:2019, guard band w = 0): PASS when the result is within its limits"
        w = "w = U" if self.r == 1.0 else f"w = {self.r:g}·U"
        if self.kind == GUARDED_ACCEPTANCE:
            return (f"guarded acceptance (ILAC-G8:2019, {w}, U the result's expanded uncertainty): PASS only when the "
                    "result is within its limits narrowed by w")
        if self.kind == GUARDED_REJECTION:
            return (f"guarded rejection (ILAC-G8:2019, {w}, U the result's expanded uncertainty): FAIL only when the "
                    "result is outside its limits widened by w")
        return (f"maximum specific false-accept risk {100 * self.max_false_accept:g} % (JCGM 106:2012, normal "
                "distribution): PASS only when the probability that the true value is outside the limits is at "
                "most that")


@dataclass(frozen=True)
class Decision:
    verdict: str
    """PASS or FAIL."""
    acceptance_low: float | None
    acceptance_high: float | None
    """The acceptance limits actually applied (None: no limit on that side; an empty interval has low > high)."""
    risk: float | None
    """Specific risk of this decision: false accept for a PASS, false reject for a FAIL (None: u not stated)."""
    rule: str
    """The rule's text, with a note when it could not be applied as chosen."""


def decide(rule: Rule, value: float, u: float | None, low: float | None, high: float | None,
           expanded: float | None = None) -> Decision:
    """The verdict of ``value`` (standard uncertainty ``u``; expanded uncertainty ``expanded``, default k·u)
    against tolerance limits ``low``/``high`` under ``rule``.

    A rule that needs the uncertainty, given a result without one, is applied as simple acceptance and says so.
    """
    text = rule.text()
    if u is None and rule.kind != SIMPLE:
        text = f"{Rule().text()}; the rule chosen ({rule.kind}) needs the result's uncertainty, which is not stated"
        rule = Rule()
    a_low, a_high = _acceptance_limits(rule, u or 0.0, low, high, expanded)
    passed = (a_low is None or value >= a_low) and (a_high is None or value <= a_high)
    if rule.kind == MAX_FALSE_ACCEPT:
        passed = false_accept(value, u, low, high) <= rule.max_false_accept
    outside = false_accept(value, u, low, high) if u is not None else None
    risk = None if outside is None else (outside if passed else 1.0 - outside)
    return Decision(Outcome.PASS if passed else Outcome.FAIL, a_low, a_high, risk, text)


def false_accept(value: float, u: float | None, low: float | None, high: float | None) -> float:
    """Probability that the true value lies outside [low, high] for a normal N(value, u²); u = 0: 0 or 1."""
    if not u:
        inside = (low is None or value >= low) and (high is None or value <= high)
        return 0.0 if inside else 1.0
    below = norm.cdf((low - value) / u) if low is not None else 0.0
    above = norm.sf((high - value) / u) if high is not None else 0.0
    return float(below + above)


def _acceptance_limits(rule: Rule, u: float, low: float | None, high: float | None, expanded: float | None
                       ) -> tuple[float | None, float | None]:
    if rule.kind == SIMPLE:
        return low, high
    if rule.kind in (GUARDED_ACCEPTANCE, GUARDED_REJECTION):
        U = rule.k * u if expanded is None else expanded  # noqa: N806 - the GUM's symbol
        w = rule.r * U * (1.0 if rule.kind == GUARDED_ACCEPTANCE else -1.0)
        return (None if low is None else low + w), (None if high is None else high - w)
    return _risk_limits(rule.max_false_accept, u, low, high)


def _risk_limits(pfa: float, u: float, low: float | None, high: float | None) -> tuple[float | None, float | None]:
    """The results whose false-accept risk equals ``pfa`` on each side (both limits: solved, the tails together)."""
    if u == 0.0:
        return low, high
    z = float(norm.isf(pfa)) * u
    if low is None or high is None:
        return (None if low is None else low + z), (None if high is None else high - z)
    middle = 0.5 * (low + high)
    if false_accept(middle, u, low, high) > pfa:  # no result can pass: the interval shrinks to its middle
        return middle, middle
    a_high = brentq(lambda y: false_accept(y, u, low, high) - pfa, middle, high)
    return low + (high - a_high), float(a_high)


RULE_PARAMETERS = (
    Parameter("decision_rule", str, SIMPLE, choices=KINDS,
              doc="ILAC-G8 / JCGM 106 decision rule applied to the results with their uncertainty"),
    Parameter("guard_r", float, 1.0, minimum=0.0, maximum=10.0, doc="guard band w = r·U of the guarded rules"),
    Parameter("max_false_accept", float, 0.025, minimum=1e-6, maximum=0.49,
              doc="largest specific false-accept risk of an accepted result (max-false-accept rule)"),
)
"""Declared by a procedure whose measurements take their rule from its parameters (``rule=from_parameters``)."""


def from_parameters(p: Any) -> Rule:
    """The rule a procedure's parameters choose (RULE_PARAMETERS)."""
    return Rule(p.decision_rule, r=p.guard_r, max_false_accept=p.max_false_accept)
