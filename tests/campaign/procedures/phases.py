"""A test procedure that passes through every phase a campaign has, one step each, so that a fault can
be injected in a chosen one: a move, a rate, a settle wait, an alignment, a measurement window.

Each finished phase is one result in the record; a resumed run skips the finished ones.
"""

from __future__ import annotations

import math

from bench.campaign.session import Session
from bench.engine.parameters import Parameter, Parameters

PHASES = ("move", "rate", "settle", "alignment", "window")

PARAMETERS = Parameters(
    Parameter("move_deg", float, 90.0, unit="deg", minimum=-360.0, maximum=360.0, doc="outer-axis move"),
    Parameter("move_rate_deg_s", float, 30.0, unit="deg/s", minimum=0.1, maximum=60.0),
    Parameter("rate_deg_s", float, 20.0, unit="deg/s", minimum=-60.0, maximum=60.0, doc="inner-axis rate"),
    Parameter("rate_s", float, 30.0, unit="s", minimum=1.0),
    Parameter("settle_s", float, 30.0, unit="s", minimum=0.0),
    Parameter("average_s", float, 30.0, unit="s", minimum=1.0),
)


def run(session: Session, p: dict) -> dict:
    ctx, record, table = session.ctx, session.record, session.table
    ctx.plan(len(PHASES))
    for phase in PHASES:
        if phase in record.finished:
            continue
        with ctx.step(phase):
            value = _PHASES[phase](session, p)
            record.add(phase, {"value": value, "unit_time_s": session.now()})
    return {"phases": {"verdict": "PASS", "done": [record.finished[k]["value"] for k in PHASES]}}


def _move(session: Session, p: dict) -> float:
    moved = session.table.move_to(outer=math.radians(p["move_deg"]), middle=0.0, inner=0.0,
                                  rate=math.radians(p["move_rate_deg_s"]))
    return math.degrees(moved.angles[0])


def _rate(session: Session, p: dict) -> float:
    session.table.run_rate("inner", math.radians(p["rate_deg_s"]))
    session.wait(p["rate_s"])
    session.table.stop("inner")
    return p["rate_deg_s"]


def _settle(session: Session, p: dict) -> float:
    session.wait(p["settle_s"])
    return p["settle_s"]


def _align(session: Session, p: dict) -> float:
    session.restart_and_align(1800.0)
    return session.now()


def _window(session: Session, p: dict) -> float:
    return session.average(p["average_s"]).heading_deg


_PHASES = {"move": _move, "rate": _rate, "settle": _settle, "alignment": _align, "window": _window}
