"""Decision rules for a result with the distribution of its true value (ILAC-G8:2019, JCGM 106:2012).

A rule turns the tolerance limits of a specification into the acceptance limits actually applied,
decides the verdict, and states the specific risk of that decision for that result: the probability
that an accepted result's true value lies outside the tolerance (false accept), or that a rejected
one's lies inside (false reject). Both are computed on the result's own distribution
(bench/metrology/distribution.py: normal, scaled χ² for a σ, Monte Carlo for a maximum or a spread), and
the acceptance limits are solved on it (the result at which the guard or the risk reaches its bound).
Beside the binary verdict every decision states ILAC-G8's non-binary statement (pass, conditional pass,
conditional fail, fail) from the result's coverage interval; the ``non-binary`` rule makes it the
lab's statement of conformity.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from scipy.optimize import brentq

from bench.parameters import Parameter
from bench.metrology.distribution import Distribution, Normal
from bench.outcome import Outcome

SIMPLE, GUARDED_ACCEPTANCE, GUARDED_REJECTION, MAX_FALSE_ACCEPT, NON_BINARY = (
    "simple", "guarded-acceptance", "guarded-rejection", "max-false-accept", "non-binary")
KINDS = (SIMPLE, GUARDED_ACCEPTANCE, GUARDED_REJECTION, MAX_FALSE_ACCEPT, NON_BINARY)
STATEMENTS = ("pass", "conditional pass", "conditional fail", "fail")
"""ILAC-G8:2019 4.2.3: the coverage interval inside the limits, the result inside but the interval not,
the result outside but the interval not, the interval outside."""


@dataclass(frozen=True)
class Rule:
    kind: str = SIMPLE
    r: float = 1.0
    """Guard band w = r·U for the guarded rules (U the side of the coverage interval toward the limit)."""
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
        if self.kind == NON_BINARY:
            return ("non-binary statement (ILAC-G8:2019 4.2.3, w = U): pass when the coverage interval is within the "
                    "limits, conditional pass when only the result is, conditional fail when the result is outside "
                    "but the interval is not, fail when the interval is outside; PASS for pass and conditional pass")
        w = "w = U" if self.r == 1.0 else f"w = {self.r:g}·U"
        if self.kind == GUARDED_ACCEPTANCE:
            return (f"guarded acceptance (ILAC-G8:2019, {w}, U the result's expanded uncertainty toward the limit, "
                    "solved on the result's distribution): PASS only when the result is within its limits narrowed "
                    "by w")
        if self.kind == GUARDED_REJECTION:
            return (f"guarded rejection (ILAC-G8:2019, {w}, U the result's expanded uncertainty toward the limit, "
                    "solved on the result's distribution): FAIL only when the result is outside its limits widened "
                    "by w")
        return (f"maximum specific false-accept risk {100 * self.max_false_accept:g} % (JCGM 106:2012, on the "
                "result's own distribution): PASS only when the probability that the true value is outside the "
                "limits is at most that")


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
    statement: str | None = None
    """ILAC-G8's non-binary statement (STATEMENTS) from the coverage interval (None: no distribution)."""
    interval: tuple[float, float] | None = None
    """The result's coverage interval the statement and the guards are read from."""


def decide(rule: Rule, value: float, u: float | None, low: float | None, high: float | None,
           expanded: float | None = None, distribution: Distribution | None = None) -> Decision:
    """The verdict of ``value`` against tolerance limits ``low``/``high`` under ``rule``.

    ``distribution``: that of the true value given the result; absent, a normal one with standard uncertainty
    ``u`` and U = ``expanded`` (default k·u). A rule that needs the uncertainty, given a result without one,
    is applied as simple acceptance and says so.
    """
    text = rule.text()
    if distribution is None and u is not None:
        distribution = Normal(value, u, (expanded / u) if expanded and u else rule.k)
    if distribution is None and rule.kind != SIMPLE:
        text = f"{Rule().text()}; the rule chosen ({rule.kind}) needs the result's uncertainty, which is not stated"
        rule = Rule()
    a_low, a_high = acceptance_limits(rule, distribution, low, high)
    passed = (a_low is None or value >= a_low) and (a_high is None or value <= a_high)
    if distribution is None:
        return Decision(Outcome.PASS if passed else Outcome.FAIL, a_low, a_high, None, text)
    outside = outside_probability(distribution, low, high)
    if rule.kind == MAX_FALSE_ACCEPT:
        passed = outside <= rule.max_false_accept
    interval = distribution.interval()
    return Decision(Outcome.PASS if passed else Outcome.FAIL, a_low, a_high, outside if passed else 1.0 - outside, text,
                    non_binary(value, interval, low, high), interval)


def outside_probability(d: Distribution, low: float | None, high: float | None) -> float:
    """P(true value outside [low, high]) for the distribution ``d``."""
    return (d.cdf(low) if low is not None else 0.0) + (d.sf(high) if high is not None else 0.0)


def false_accept(value: float, u: float | None, low: float | None, high: float | None) -> float:
    """Probability that the true value lies outside [low, high] for a normal N(value, u²); u = 0: 0 or 1."""
    return outside_probability(Normal(value, u or 0.0), low, high)


def non_binary(value: float, interval: tuple[float, float], low: float | None, high: float | None) -> str:
    """ILAC-G8's statement of ``value`` with its coverage ``interval`` against the limits."""
    def inside(x: float) -> bool:
        return (low is None or x >= low) and (high is None or x <= high)
    if inside(value):
        return "pass" if inside(interval[0]) and inside(interval[1]) else "conditional pass"
    crosses = (high is not None and interval[0] <= high < value) or (low is not None and value < low <= interval[1])
    return "conditional fail" if crosses else "fail"


def acceptance_limits(rule: Rule, d: Distribution | None, low: float | None, high: float | None
                      ) -> tuple[float | None, float | None]:
    """The acceptance limits of ``rule`` solved on the distribution ``d`` moved to each candidate result."""
    if rule.kind in (SIMPLE, NON_BINARY) or d is None:
        return low, high
    if rule.kind == MAX_FALSE_ACCEPT:
        return _risk_limits(rule.max_false_accept, d, low, high)
    sign = 1.0 if rule.kind == GUARDED_ACCEPTANCE else -1.0

    def guard_high(y: float) -> float:  # the guard's upper end: y + r·U₊ (acceptance), y − r·U₋ (rejection)
        lo, hi = d.at(y).interval()
        return y + rule.r * ((hi - y) if sign > 0 else -(y - lo)) - high

    def guard_low(y: float) -> float:
        lo, hi = d.at(y).interval()
        return y - rule.r * ((y - lo) if sign > 0 else -(hi - y)) - low

    return (None if low is None else _solve(guard_low, low, d, +sign)), \
        (None if high is None else _solve(guard_high, high, d, -sign))


def _risk_limits(pfa: float, d: Distribution, low: float | None, high: float | None
                 ) -> tuple[float | None, float | None]:
    """The results whose false-accept risk equals ``pfa`` (both limits: the tails together)."""
    if d.u == 0.0:
        return low, high

    def risk(y: float) -> float:
        return outside_probability(d.at(y), low, high) - pfa
    if low is None or high is None:
        limit = high if low is None else low
        return (None if low is None else _solve(risk, limit, d, +1.0)), \
            (None if high is None else _solve(risk, limit, d, -1.0))
    middle = 0.5 * (low + high)
    if risk(middle) > 0.0:  # no result can pass: the interval shrinks to its middle
        return middle, middle
    return float(brentq(risk, low, middle)), float(brentq(risk, middle, high))


def _solve(f: Callable[[float], float], limit: float, d: Distribution, direction: float) -> float:
    """The root of ``f`` nearest ``limit`` toward ``direction`` (+1: above it, −1: below), bracketed by doubling
    steps of the distribution's interval (a scale family's results stay positive); a root that does not exist
    (the guard never reaches the limit) stays at the farthest bracket, beyond any result."""
    lo, hi = d.at(limit).interval()
    step, near = max(hi - lo, abs(limit) * 1e-9, 1e-12), limit
    for _ in range(60):
        far = near + direction * step
        if getattr(d, "positive", False) and far <= 0.0:
            far = 0.5 * near
        if f(near) * f(far) <= 0.0:
            return float(brentq(f, min(near, far), max(near, far)))
        near, step = far, 2.0 * step
    return float(near)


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
