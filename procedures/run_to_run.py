"""Run-to-run repeatability of the heading (the seed paper's Fig. 2: 26 runs, sigma 0.054 deg, spread 0.3 deg).

At one position at rest: restart the unit (a power cycle as its sensors see it: new turn-on
biases), wait for its alignment to finish, average its heading; repeat. The sigma of the
headings over the runs, its 95 % confidence interval and the spread go against the limits.
Durations are in unit time, so a simulated station runs this unthrottled.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.stats import chi2

from bench.campaign.session import Session
from bench.engine.measurements import Spec
from bench.parameters import Parameter, Parameters, Values
from bench.metrology import budget, decision, paper
from bench.metrology.circular import heading_statistics

REQUIRES = {"power_cycle"}  # each alignment starts from a power cycle (bench/unit_interface, bench/unit_drivers); refused before the table moves

PARAMETERS = Parameters(
    Parameter("runs", int, 26, minimum=2, maximum=500, doc="power-on runs"),
    Parameter("average_s", float, 60.0, unit="s", minimum=1.0, maximum=3600.0,
              doc="averaging window after the alignment"),
    Parameter("alignment_limit_s", float, 1800.0, unit="s", minimum=60.0,
              doc="longest the unit may take to align"),
    Parameter("settle_s", float, 5.0, unit="s", minimum=0.0, doc="unit time after the table settled"),
    Parameter("outer_deg", float, 0.0, unit="deg", minimum=-360.0, maximum=360.0, doc="table position"),
    Parameter("middle_deg", float, 0.0, unit="deg", minimum=-90.0, maximum=90.0, doc="table position"),
    Parameter("inner_deg", float, 0.0, unit="deg", minimum=-360.0, maximum=360.0, doc="table position"),
    Parameter("limit_sigma_deg", float, 0.054, unit="deg", minimum=0.0, doc="acceptance limit on sigma"),
    Parameter("limit_spread_deg", float, 0.3, unit="deg", minimum=0.0, doc="acceptance limit on max - min"),
    *decision.RULE_PARAMETERS,
)

SIGMA = Spec("run-to-run sigma of heading", "deg", high="limit_sigma_deg", rule=decision.from_parameters,
             section="run_to_run", figure="sigma_heading_deg")
SPREAD = Spec("run-to-run spread of heading", "deg", high="limit_spread_deg", rule=decision.from_parameters,
              section="run_to_run", figure="spread_heading_deg")


def plan(p: Values) -> list[str]:
    return ["position the table", *(f"run {n}" for n in range(1, p.runs + 1)), "statistics"]


def run(session: Session, p: Values) -> dict:
    first, *runs, last = plan(p)
    session.step(first, lambda: (session.move_to(p.outer_deg, p.middle_deg, p.inner_deg), session.wait(p.settle_s)),
                 repeat=True)
    headings = [session.step(key, lambda: _run(session, p))["heading_deg"] for key in runs]
    return session.step(last, lambda: summarize(session, headings, p), repeat=True)


def _run(session: Session, p: Values) -> dict:
    session.restart_and_align(p.alignment_limit_s)
    mean = session.average(p.average_s)
    return {"heading_deg": mean.heading_deg, "pitch_deg": mean.pitch_deg, "roll_deg": mean.roll_deg,
            "samples": mean.samples}


def summarize(session: Session, headings: list[float], p: Values) -> dict:
    """σ and spread of the headings about their circular mean (bench/metrology/circular.py: across 0/360°)."""
    stats = heading_statistics(headings)
    n, sigma, spread = len(headings), stats.sigma_deg, stats.spread_deg
    low = sigma * math.sqrt((n - 1) / chi2.ppf(0.975, n - 1))
    high = sigma * math.sqrt((n - 1) / chi2.ppf(0.025, n - 1))
    uncertainty = budget.run_to_run_sigma(np.array(stats.deviations_deg),
                                          math.degrees(session.station.installation.u_azimuth))
    session.measure(SIGMA, sigma, uncertainty=uncertainty.u, expanded_uncertainty=uncertainty.U,
                    distribution=uncertainty.decision_distribution())
    spread_budget = budget.run_to_run_spread(np.array(stats.deviations_deg))
    session.measure(SPREAD, spread, uncertainty=spread_budget.u, expanded_uncertainty=spread_budget.U,
                    distribution=spread_budget.decision_distribution())
    return {"run_to_run": {
        "n_runs": n, "sigma_heading_deg": sigma, "spread_heading_deg": spread, "sigma_ci95_deg": [low, high],
        "mean_heading_deg": stats.mean_deg, "deviations_deg": list(stats.deviations_deg),
        "limit_sigma_deg": p.limit_sigma_deg, "limit_spread_deg": p.limit_spread_deg, "headings_deg": headings,
        "budget": uncertainty.to_dict(), "spread_budget": spread_budget.to_dict(),
        "method_deviations": paper.run_to_run_deviations(p, PARAMETERS.resolve({}))}}
