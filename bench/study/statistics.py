"""A study's statistics: the distribution of every measurement, verdict rates, false accept / reject.

Rates carry 95 % Wilson score intervals (scipy's ``binomtest``), which keep their coverage for
the few tens of campaigns a study has and for rates near 0 or 1, where the normal interval fails.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.stats import binomtest

from bench.outcome import Outcome

CONFIDENCE = 0.95


@dataclass(frozen=True)
class Rate:
    count: int
    total: int
    low: float
    high: float

    @property
    def value(self) -> float:
        return self.count / self.total if self.total else float("nan")


def rate(count: int, total: int) -> Rate:
    if total == 0:
        return Rate(0, 0, float("nan"), float("nan"))
    interval = binomtest(count, total).proportion_ci(confidence_level=CONFIDENCE, method="wilson")
    return Rate(count, total, float(interval.low), float(interval.high))


@dataclass(frozen=True)
class Distribution:
    name: str
    values: np.ndarray

    @property
    def summary(self) -> dict[str, float]:
        v = self.values
        p5, p50, p95 = np.percentile(v, [5, 50, 95])
        return {"n": len(v), "mean": float(v.mean()), "std": float(v.std(ddof=1)) if len(v) > 1 else float("nan"),
                "min": float(v.min()), "p5": float(p5), "median": float(p50), "p95": float(p95), "max": float(v.max())}


def measurements(results: dict[str, Any]) -> dict[str, float]:
    """Every scalar figure of every judged section of a campaign's results, as 'section.key'."""
    figures = {}
    for section, content in results.items():
        if isinstance(content, dict) and "verdict" in content:
            for key, value in content.items():
                if isinstance(value, (int, float)) and not isinstance(value, bool):
                    figures[f"{section}.{key}"] = float(value)
    return figures


def distributions(summaries: list[dict[str, Any]]) -> list[Distribution]:
    finished = [s for s in summaries if s["results"]]
    names: dict[str, None] = {}
    for s in finished:
        names.update(dict.fromkeys(measurements(s["results"])))
    out = []
    for name in names:
        values = [measurements(s["results"]).get(name) for s in finished]
        values = np.array([v for v in values if v is not None])
        key = name.split(".", 1)[1]
        constant = len(values) > 1 and np.ptp(values) == 0.0  # a parameter or count, not a measurement
        # limits, the paper's figures and the reference's uncertainty are the station's, not measurements
        if len(values) and not key.startswith(("limit_", "paper_", "u_reference")) and not constant:
            out.append(Distribution(name, values))
    return out


def verdict_rates(summaries: list[dict[str, Any]]) -> dict[str, Rate]:
    """Pass rates of the campaign and of each judged section, over the finished campaigns."""
    finished = [s for s in summaries if s["results"]]
    rates = {"campaign": rate(sum(s["verdict"] == Outcome.PASS for s in finished), len(finished))}
    sections = {k for s in finished for k, v in s["results"].items() if isinstance(v, dict) and "verdict" in v}
    for section in sorted(sections):
        judged = [s["results"][section]["verdict"] for s in finished if section in s["results"]]
        rates[section] = rate(sum(v == Outcome.PASS for v in judged), len(judged))
    return rates


def decision_rates(summaries: list[dict[str, Any]]) -> dict[str, Rate] | None:
    """False accept / false reject against each unit's truth (population studies), None without truths."""
    judged = [s for s in summaries if s["results"] and s.get("truth")]
    if not judged:
        return None
    good = [s for s in judged if s["truth"]["good"]]
    bad = [s for s in judged if not s["truth"]["good"]]
    false_accepts = sum(s["verdict"] == Outcome.PASS for s in bad)
    false_rejects = sum(s["verdict"] != Outcome.PASS for s in good)
    return {
        "truly good units": rate(len(good), len(judged)),
        "false accept (of all units)": rate(false_accepts, len(judged)),
        "false reject (of all units)": rate(false_rejects, len(judged)),
        "accepted when bad": rate(false_accepts, len(bad)),
        "rejected when good": rate(false_rejects, len(good)),
        "truth uncertain (its σ interval holds the limit)": rate(
            sum(not s["truth"].get("certain", True) for s in judged), len(judged)),
    }
