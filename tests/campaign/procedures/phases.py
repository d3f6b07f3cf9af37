"""A test procedure that passes through every phase a campaign has, one step each, so that a fault can
be injected in a chosen one: a move, a rate, a settle wait, an alignment, a measurement window.

Each finished phase is one result in the record; a resumed run skips the finished ones.
"""

from __future__ import annotations

from bench.campaign.session import Session
from bench.engine.measurements import Spec
from bench.parameters import Parameter, Parameters, Values

PHASES = ("move", "rate", "settle", "alignment", "window")

PARAMETERS = Parameters(
    Parameter("move_deg", float, 90.0, unit="deg", minimum=-360.0, maximum=360.0, doc="outer-axis move"),
    Parameter("move_rate_deg_s", float, 30.0, unit="deg/s", minimum=0.1, maximum=60.0),
    Parameter("rate_deg_s", float, 20.0, unit="deg/s", minimum=-60.0, maximum=60.0, doc="inner-axis rate"),
    Parameter("rate_s", float, 30.0, unit="s", minimum=1.0),
    Parameter("settle_s", float, 30.0, unit="s", minimum=0.0),
    Parameter("average_s", float, 30.0, unit="s", minimum=1.0),
)

DONE = Spec("phases passed through", "", low=len(PHASES), section="phases")


def plan(p: Values) -> list[str]:
    return list(PHASES)


def run(session: Session, p: Values) -> dict:
    done = [session.step(phase, lambda: {"value": _PHASES[phase](session, p), "unit_time_s": session.now()})["value"]
            for phase in PHASES]
    session.measure(DONE, len(done))
    return {"phases": {"done": done}}


def _move(session: Session, p: Values) -> float:
    return session.move_to(p.move_deg, 0.0, 0.0, rate_deg_s=p.move_rate_deg_s).angles_deg[0]


def _rate(session: Session, p: Values) -> float:
    session.run_rate("inner", p.rate_deg_s)
    session.wait(p.rate_s)
    session.stop("inner")
    return p.rate_deg_s


def _settle(session: Session, p: Values) -> float:
    session.wait(p.settle_s)
    return p.settle_s


def _align(session: Session, p: Values) -> float:
    session.restart_and_align(1800.0)
    return session.now()


def _window(session: Session, p: Values) -> float:
    return session.average(p.average_s).heading_deg


_PHASES = {"move": _move, "rate": _rate, "settle": _settle, "alignment": _align, "window": _window}
