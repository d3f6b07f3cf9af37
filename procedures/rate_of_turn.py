"""Rate of turn: the unit's heading during and after turns at a set of rates, both ways, against the moving reference.

The unit aligns on the level table; then, for each rate and direction, the outer axis turns
``turn_deg`` (a rate profile run in interpolated position mode, limits checked before it starts, the
table resting ``before_s`` before it), the unit's attitude and raw outputs recorded throughout and
``after_s`` of unit time after it. For each turn: the table/unit clock relation from the body rate the
table imposes and the unit's gyros see, the heading
error against the moving reference during the turn (its largest magnitude) and just after it, the
change the turn left (a z scale-factor error S leaves S x angle), the unit's rate of turn against the
table's, its latency and the follow-up error that latency makes. Limits as in marine type tests
(defaults and their sources in docs/dynamic-tests.md); sec φ scaling as ISO 22090-1 states it.
"""

from __future__ import annotations

import math

from bench.campaign.capture import capture, precheck
from bench.analysis.dynamic_clock import clock_specs, measure_campaign_clock
from bench.analysis.dynamic_turn import analyse_turn
from bench.campaign.session import Session
from bench.checked_toml import ConfigError
from bench.engine.measurements import Spec
from bench.parameters import Parameter, Parameters, Values
from bench.turntable.trajectory import RateProfile, Trajectory

REQUIRES = {"power_cycle"}  # the unit aligns from a power cycle (bench/unit_interface, bench/unit_drivers); refused before the table moves


def rates(p: Values) -> list[float]:
    """The signed rates of the turns, deg/s: each given rate clockwise, then anticlockwise."""
    try:
        given = [float(text) for text in p.rates_deg_s.split(",")]
    except ValueError:
        given = []
    if not given or any(not 0.0 < r <= 60.0 for r in given):
        raise ConfigError("--param", "rates_deg_s", "comma-separated rates in (0, 60] deg/s", p.rates_deg_s)
    return [signed for rate in given for signed in (rate, -rate)]


PARAMETERS = Parameters(
    Parameter("rates_deg_s", str, "5,10,20", unit="deg/s",
              doc="turn rates, each run both ways (IMO A.821, high-speed craft: turns up to 20 deg/s)"),
    Parameter("turn_deg", float, 360.0, unit="deg", minimum=10.0, maximum=3600.0, doc="angle of each turn"),
    Parameter("accel_deg_s2", float, 20.0, unit="deg/s^2", minimum=0.1, doc="the turns' acceleration"),
    Parameter("before_s", float, 20.0, unit="s", minimum=5.0, doc="rest recorded before each turn (table time)"),
    Parameter("after_s", float, 60.0, unit="s", minimum=10.0, doc="unit time recorded at rest after each turn"),
    Parameter("window_s", float, 10.0, unit="s", minimum=1.0,
              doc="averaging window just before the turn and just after it (from window_s/2 after the end)"),
    Parameter("settle_s", float, 5.0, unit="s", minimum=0.0, doc="unit time after the table settled"),
    Parameter("alignment_limit_s", float, 1800.0, unit="s", minimum=60.0, doc="longest the unit may take to align"),
    Parameter("limit_during_deg", float, 3.0, unit="deg", minimum=0.0,
              doc="|heading error| during a turn (not scaled by latitude): IMO A.821(19) 4.2.3, error due to a "
                  "rapid alteration of course of 180 deg at up to 20 deg/s, ±3 deg"),
    Parameter("limit_after_deg", float, 0.75, unit="deg", minimum=0.0,
              doc="|heading error| just after a turn, x sec(latitude): ISO 22090-1 settle point error "
                  "(±0.75 deg sec φ)"),
    check=lambda p: rates(p) and None,
)


def sec_latitude(session: Session) -> float:
    """The secant of the station's latitude, by which the standards scale heading limits."""
    return 1.0 / math.cos(session.station.site.latitude)


DURING = Spec("max |heading error| during the turn at {rate:+g} deg/s", "deg",
              high="limit_during_deg", section="rate_of_turn", figure="worst_error_during_deg",
              doc="largest |unit heading - moving reference heading| while the table turns above half the rate")
AFTER = Spec("heading error after the turn at {rate:+g} deg/s", "deg", low=lambda p: -p.limit_after_deg,
             high="limit_after_deg", section="rate_of_turn",
             doc="mean heading error over window_s, from window_s/2 after the turn")
CHANGE = Spec("heading error change by the turn at {rate:+g} deg/s", "deg", section="rate_of_turn",
              doc="after minus before (S x angle for a z-gyro scale-factor error S)")
ROT = Spec("rate-of-turn error at {rate:+g} deg/s", "deg/s", section="rate_of_turn",
           doc="the unit's heading rate minus the table's over the constant-rate part")
LATENCY = Spec("latency at {rate:+g} deg/s", "s", section="rate_of_turn",
               doc="the unit's heading against the reference through the clock relation")
FOLLOW_UP = Spec("follow-up error at {rate:+g} deg/s", "deg", section="rate_of_turn",
                 doc="table rate x latency at its largest")
CLOCK = clock_specs("rate_of_turn")


def plan(p: Values) -> list[str]:
    return ["align at the start", *(f"turn at {rate:+g} deg/s" for rate in rates(p)), "summary"]


def run(session: Session, p: Values) -> dict:
    first, *keys, last = plan(p)
    session.step(first, lambda: (session.move_to(0.0, 0.0, 0.0),
                                 precheck(session, *(_trajectory(session, rate, p) for rate in rates(p))),
                                 session.wait(p.settle_s), session.restart_and_align(p.alignment_limit_s)), repeat=True)
    turns = [session.step(key, lambda: _turn(session, rate, p)) for key, rate in zip(keys, rates(p))]
    return session.step(last, lambda: {"rate_of_turn": {
        "turns": turns, "clock": measure_campaign_clock(session, CLOCK, turns),
        "latitude_deg": math.degrees(session.station.site.latitude),
        "limit_during_deg": p.limit_during_deg,
        "limit_after_deg": p.limit_after_deg * sec_latitude(session)}},
        repeat=True)


def _trajectory(session: Session, rate_deg_s: float, p: Values) -> Trajectory:
    """The turn at ``rate_deg_s``, the rest before and just after it included (the table's record covers them)."""
    axis = session.station.turntable.axes["outer"]
    rate, accel = math.radians(rate_deg_s), math.radians(p.accel_deg_s2)
    hold = math.radians(p.turn_deg) / abs(rate) - RateProfile.transition(rate, accel, axis.max_jerk)
    if hold < 0.0:
        raise ConfigError("--param", "turn_deg", f"a turn long enough to reach {rate_deg_s:g} deg/s at "
                          f"{p.accel_deg_s2:g} deg/s^2", p.turn_deg)
    segments = ((0.0, p.before_s), (rate, hold), (0.0, 1.5 * p.window_s + 1.0))
    return Trajectory(outer=RateProfile(segments, accel, axis.max_jerk), name=f"turn {rate_deg_s:+g}")


def _turn(session: Session, rate_deg_s: float, p: Values) -> dict:
    rate = math.radians(rate_deg_s)
    trajectory = _trajectory(session, rate_deg_s, p)
    data = capture(session, trajectory, 1.0, p.after_s)
    result = analyse_turn(session.station, data, rate, p.window_s)
    u_ref, sec = result.u_reference_max_deg, sec_latitude(session)  # the limits as the standards state them
    session.measure(DURING, abs(result.error_during_max_deg), rate=rate_deg_s, uncertainty=u_ref,
                    high=p.limit_during_deg)
    session.measure(AFTER, result.error_after_deg, rate=rate_deg_s, uncertainty=u_ref,
                    low=-p.limit_after_deg * sec, high=p.limit_after_deg * sec)
    session.measure(CHANGE, result.change_deg, rate=rate_deg_s)
    if math.isfinite(result.rot_error_deg_s):  # a turn too short to hold its rate has none
        session.measure(ROT, result.rot_error_deg_s, rate=rate_deg_s)
    session.measure(LATENCY, result.latency_s, rate=rate_deg_s, uncertainty=result.u_latency_s)
    session.measure(FOLLOW_UP, result.follow_up_deg, rate=rate_deg_s)
    return result.to_dict()
