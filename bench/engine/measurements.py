"""Declared measurements: name, unit, limits, decision rule and description, once.

A procedure declares each of its measurements at module level and takes it with
``session.measure(SPEC, value)``; the engine decides its verdict there and records it with the
step it belongs to. A limit may name one of the procedure's parameters (``high="limit_sigma_deg"``),
read when the measurement is taken; a limit computed from the data (a residual bound that
depends on the estimate's uncertainty) is given at the take as ``high=``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from bench.engine.events import Measurement
from bench.errors import ProcedureError
from bench.metrology.decision import Rule, decide
from bench.metrology.distribution import Distribution
from bench.outcome import Outcome

SIMPLE_ACCEPTANCE = Rule()

Limit = float | str | Callable[[Any], float] | None
"""A number, the name of a parameter holding it, a function of the parameters (``lambda p: -p.limit_deg``),
or None (no limit on that side)."""


@dataclass(frozen=True)
class Spec:
    name: str
    """May hold ``{placeholders}`` filled at the take (``"gyro {axis} sigma at 1 s"``)."""
    unit: str
    low: Limit = None
    high: Limit = None
    rule: Rule | Callable[[Any], Rule] = SIMPLE_ACCEPTANCE
    """The decision rule (bench/metrology/decision.py), or a function of the parameters that picks it
    (``decision.from_parameters``: the procedure's ``decision_rule`` parameters)."""
    doc: str = ""
    section: str | None = None
    """The results section whose verdict it counts in."""
    figure: str | None = None
    """Its key among the history's key figures."""

    def take(self, value: float, parameters: Any, *, step: str | None = None, uncertainty: float | None = None,
             expanded_uncertainty: float | None = None, distribution: Distribution | None = None,
             low: float | None = None, high: float | None = None, **names: Any) -> Measurement:
        """The measurement of ``value``, judged now (``low``/``high``: limits computed from the data;
        ``uncertainty``: its standard uncertainty, ``expanded_uncertainty``: its U, default 2·u;
        ``distribution``: its true value's, on which the rule and the risk are computed, default normal)."""
        value = float(value)
        if not math.isfinite(value):
            raise ProcedureError(f"measurement {self.name.format(**names)!r}: the value is not a finite number "
                                 f"({value})")
        low = low if low is not None else _limit(self.low, parameters)
        high = high if high is not None else _limit(self.high, parameters)
        uncertainty = None if uncertainty is None else float(uncertainty)
        rule = self.rule if isinstance(self.rule, Rule) else self.rule(parameters)
        verdict, text, applied, risk, decision = "", rule.text(), (low, high), None, None
        if low is not None or high is not None:
            decision = decide(rule, value, uncertainty, low, high, expanded_uncertainty, distribution)
            verdict, text, risk = decision.verdict, decision.rule, decision.risk
            applied = (decision.acceptance_low, decision.acceptance_high)
        judged = decision is not None and decision.statement is not None
        return Measurement(self.name.format(**names), value, self.unit, low, high, verdict, step, uncertainty, text,
                           self.doc, self.section, self.figure.format(**names) if self.figure else None,
                           acceptance_low=applied[0], acceptance_high=applied[1], risk=risk,
                           expanded_uncertainty=expanded_uncertainty,
                           risk_kind=(("false accept" if verdict == Outcome.PASS else "false reject") if risk is not None
                                      else None),
                           statement=decision.statement if judged else None,
                           interval=list(decision.interval) if judged else None,
                           distribution=(distribution.to_dict()["kind"] if distribution is not None
                                         else "normal" if judged else None))


def _limit(limit: Limit, parameters: Any) -> float | None:
    if isinstance(limit, str):
        return float(getattr(parameters, limit))
    if callable(limit):
        return float(limit(parameters))
    return None if limit is None else float(limit)
