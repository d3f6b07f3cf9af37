"""Acceptance: the static characteristic and the run-to-run repeatability in one campaign, one verdict.

Both parts as in their own scripts (static_characteristic.py, run_to_run.py), with their
parameters; the campaign passes only when both do.
"""

from __future__ import annotations

from bench.campaign.runner import load_procedure
from bench.campaign.session import Session
from bench.engine.parameters import Parameters

STATIC = load_procedure("static_characteristic")
RUN_TO_RUN = load_procedure("run_to_run")

PARAMETERS = Parameters(*{p.name: p for part in (STATIC, RUN_TO_RUN) for p in part.PARAMETERS}.values())


def run(session: Session, p: dict) -> dict:
    def own(part) -> dict:  # noqa: ANN001
        return {name: p[name] for name in part.PARAMETERS.declared}

    return {**STATIC.run(session, own(STATIC)), **RUN_TO_RUN.run(session, own(RUN_TO_RUN))}
