"""Acceptance: the static characteristic and the run-to-run repeatability in one campaign, one verdict.

Both parts as in their own scripts, each with its own parameters (``static.average_s``,
``run_to_run.average_s``); the campaign passes only when both do."""

from __future__ import annotations

from bench.campaign.session import Session
from bench.parameters import Parameters, Values
from bench.engine.procedure import load_procedure

PARTS = {"static": load_procedure("static_characteristic"), "run_to_run": load_procedure("run_to_run")}
REQUIRES = set().union(*(getattr(part, "REQUIRES", set()) for part in PARTS.values()))
PARAMETERS = Parameters.compose({name: part.PARAMETERS for name, part in PARTS.items()},
                                shared=("decision_rule", "guard_r", "max_false_accept"))


def plan(p: Values) -> list[str]:
    return [key for name, part in PARTS.items() for key in part.plan(getattr(p, name))]


def run(session: Session, p: Values) -> dict:
    return {key: value for name, part in PARTS.items()
            for key, value in part.run(session.part(getattr(p, name)), getattr(p, name)).items()}
