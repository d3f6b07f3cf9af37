"""Tumbling: the unit through every attitude on the table (the seed paper's unlimited turning angles).

The unit aligns on the level table; then the outer and inner axes turn continuously at ``rate_deg_s``
while the middle axis sweeps ±``middle_deg`` (pitch through ±90 deg), a trajectory in interpolated
position mode whose soft limits are checked before it starts. The heading, pitch and roll errors
against the moving reference (from the error rotation vector: defined through pitch ±90 deg) are mapped
over the reference's pitch and roll; their maxima and where they occur are reported, the heading error's
maximum judged against its limit (x sec φ).
"""

from __future__ import annotations

import math

from bench.campaign.capture import capture, precheck
from bench.analysis.dynamic_map import NAMES, analyse_tumbling
from bench.campaign.session import Session
from bench.engine.measurements import Spec
from bench.parameters import Parameter, Parameters, Values
from bench.turntable.trajectory import tumble

REQUIRES = {"power_cycle"}  # the unit aligns from a power cycle (bench/unit_interface, bench/unit_drivers); refused before the table moves

PARAMETERS = Parameters(
    Parameter("rate_deg_s", float, 10.0, unit="deg/s", minimum=0.1, maximum=60.0,
              doc="outer and inner rates, and the middle axis's peak rate"),
    Parameter("middle_deg", float, 92.0, unit="deg", minimum=1.0, maximum=95.0,
              doc="middle sweep amplitude (beyond 90: the pitch passes ±90 deg)"),
    Parameter("sweeps", int, 2, minimum=1, maximum=50, doc="middle sweeps (periods)"),
    Parameter("accel_deg_s2", float, 20.0, unit="deg/s^2", minimum=0.1, doc="the outer and inner axes' acceleration to and from their rates"),
    Parameter("rest_s", float, 15.0, unit="s", minimum=5.0, doc="rest recorded before the tumble"),
    Parameter("alignment_limit_s", float, 1800.0, unit="s", minimum=60.0, doc="longest the unit may take to align"),
    Parameter("limit_heading_deg", float, 1.0, unit="deg", minimum=0.0,
              doc="max |heading error| while tumbling, x sec(latitude): ISO 22090-1 5.3 dynamic error "
                  "(±1.0 deg sec φ, class A), applied to every attitude"),
)

HEADING = Spec("max |heading error| while tumbling", "deg", high="limit_heading_deg", section="tumbling",
               figure="worst_tumbling_heading_error_deg", doc="the error vector's down component, every attitude")
OTHERS = {name: Spec(f"max |{name} error| while tumbling", "deg", section="tumbling") for name in NAMES[1:]}


def plan(p: Values) -> list[str]:
    return ["align at the start", "tumble", "summary"]


def run(session: Session, p: Values) -> dict:
    first, key, last = plan(p)
    session.step(first, lambda: (session.move_to(0.0, 0.0, 0.0), precheck(session, _trajectory(session, p)),
                                 session.wait(5.0), session.restart_and_align(p.alignment_limit_s)), repeat=True)
    result = session.step(key, lambda: _tumble(session, p))
    sec = 1.0 / math.cos(session.station.site.latitude)
    return session.step(last, lambda: {"tumbling": {
        **result, "latitude_deg": math.degrees(session.station.site.latitude),
        "limit_heading_deg": p.limit_heading_deg * sec, "rate_deg_s": p.rate_deg_s,
        "middle_deg": p.middle_deg}}, repeat=True)


def _trajectory(session: Session, p: Values):
    rate, amplitude = math.radians(p.rate_deg_s), math.radians(p.middle_deg)
    period = 2.0 * math.pi * amplitude / rate  # the middle's peak rate = rate (more while its envelope ramps)
    jerk = session.station.turntable.axes["middle"].max_jerk
    return tumble(rate, rate, amplitude, period, p.sweeps * period, math.radians(p.accel_deg_s2), jerk, rest=p.rest_s)


def _tumble(session: Session, p: Values) -> dict:
    data = capture(session, _trajectory(session, p), 1.0, 5.0)
    result = analyse_tumbling(session.station, data, p.rest_s)
    sec = 1.0 / math.cos(session.station.site.latitude)
    session.measure(HEADING, abs(result.maxima["heading"]["error_deg"]), uncertainty=result.u_reference_max_deg,
                    high=p.limit_heading_deg * sec)
    for name, spec in OTHERS.items():
        session.measure(spec, abs(result.maxima[name]["error_deg"]))
    return result.to_dict()
