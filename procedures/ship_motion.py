"""Ship motion: the unit's heading on a Scorsby table (simultaneous roll, pitch and yaw), at north and intercardinal.

The unit aligns on the level table at heading 0; the table then rolls (inner), pitches (middle) and
yaws (outer) in simple harmonic motion at once (a trajectory in interpolated position mode, its soft
limits checked before it starts), first at heading 0, then at heading 45° (intercardinal motion: the
roll and pitch axes at 45° to the meridian). For each, the unit's settling in motion is detected (ISO
22090-1's three readings within a band, a reading the mean heading error over an interval of motion) and
its settling time judged; the heading error against the moving reference is judged after it: its mean and
its peak. A unit that does not settle within the motion fails its settling time, and has no dynamic error
to judge. The unit's clock against the table's: offset and drift fitted over both motions in the
summary. Periods and amplitudes are
parameters; the defaults lie in ISO 22090-1's ranges (simple harmonic motion of any period 6–15 s,
amplitude up to 5°); the limits are scaled by sec φ as the standard states them (docs/dynamic-tests.md).
"""

from __future__ import annotations

import math

from bench.campaign.capture import capture, precheck
from bench.analysis.dynamic_clock import clock_specs, measure_campaign_clock
from bench.analysis.dynamic_motion import SETTLED_READINGS, analyse_motion
from bench.campaign.session import Session
from bench.checked_toml import ConfigError
from bench.engine.measurements import Spec
from bench.parameters import Parameter, Parameters, Values
from bench.turntable.trajectory import scorsby

REQUIRES = {"power_cycle"}  # the unit aligns from a power cycle (bench/unit_interface, bench/unit_drivers); refused before the table moves

HEADINGS = (("at north", 0.0), ("intercardinal", 45.0))


def _check(p: Values) -> None:
    """The settling limit must leave at least one reading of settled motion to judge, and allow three readings."""
    if not SETTLED_READINGS * p.interval_s <= p.settling_limit_s <= p.motion_s - p.interval_s:
        raise ConfigError("--param", "settling_limit_s", f"between {SETTLED_READINGS} x interval_s "
                          f"({SETTLED_READINGS * p.interval_s:g} s) and motion_s - interval_s "
                          f"({p.motion_s - p.interval_s:g} s)", p.settling_limit_s)


PARAMETERS = Parameters(
    Parameter("roll_deg", float, 5.0, unit="deg", minimum=0.0, maximum=45.0,
              doc="roll amplitude (ISO 22090-1: up to 5 deg)"),
    Parameter("roll_period_s", float, 10.0, unit="s", minimum=1.0, maximum=60.0, doc="ISO 22090-1: 6-15 s"),
    Parameter("pitch_deg", float, 5.0, unit="deg", minimum=0.0, maximum=45.0, doc="pitch amplitude (up to 5 deg)"),
    Parameter("pitch_period_s", float, 7.0, unit="s", minimum=1.0, maximum=60.0, doc="ISO 22090-1: 6-15 s"),
    Parameter("yaw_deg", float, 2.0, unit="deg", minimum=0.0, maximum=45.0, doc="yaw amplitude (bench default)"),
    Parameter("yaw_period_s", float, 15.0, unit="s", minimum=1.0, maximum=60.0, doc="period of the yaw oscillation"),
    Parameter("motion_s", float, 180.0, unit="s", minimum=20.0, maximum=7200.0, doc="length of each motion"),
    Parameter("interval_s", float, 15.0, unit="s", minimum=1.0,
              doc="one settling reading: the mean heading error over this much motion (ISO 22090-1: readings "
                  "30 min apart, scaled to the bench's unit; the default, the longest default period, averages "
                  "whole oscillations)"),
    Parameter("band_deg", float, 0.7, unit="deg", minimum=0.0,
              doc="settled in motion once three readings in a row lie within it (ISO 22090-1: 0.7 deg)"),
    Parameter("settling_limit_s", float, 120.0, unit="s", minimum=3.0,
              doc="longest settling time in motion, from the motion's start (bench default: ISO 22090-1's 6 h "
                  "is a marine compass's; 180 s of motion then leave 60 s settled to judge)"),
    Parameter("rest_s", float, 15.0, unit="s", minimum=5.0, doc="rest recorded before each motion"),
    Parameter("alignment_limit_s", float, 1800.0, unit="s", minimum=60.0, doc="longest the unit may take to align"),
    Parameter("limit_mean_deg", float, 0.75, unit="deg", minimum=0.0,
              doc="|mean heading error| in motion, x sec(latitude): ISO 22090-1 settle point error (±0.75 deg sec φ)"),
    Parameter("limit_peak_deg", float, 1.0, unit="deg", minimum=0.0,
              doc="|peak heading error| in motion, x sec(latitude): ISO 22090-1 5.3 dynamic error at rates of turn "
                  "below 5 deg/s (±1.0 deg sec φ, class A)"),
    check=_check,
)


SETTLING = Spec("settling time in motion {where}", "s", high="settling_limit_s", section="ship_motion",
                doc="from the motion's start to the end of the third of three readings in a row within band_deg; "
                    "a unit that did not settle: the motion's length, a lower bound")
MEAN = Spec("mean heading error in motion {where}", "deg", low=lambda p: -p.limit_mean_deg, high="limit_mean_deg",
            section="ship_motion", doc="from the settling in motion to the motion's end, against the moving reference")
PEAK = Spec("peak |heading error| in motion {where}", "deg", high="limit_peak_deg", section="ship_motion",
            figure="worst_peak_error_deg", doc="largest |error| from the settling in motion to the motion's end")
RMS = Spec("RMS heading error in motion {where}", "deg", section="ship_motion")
CLOCK = clock_specs("ship_motion")


def plan(p: Values) -> list[str]:
    return ["align at the start", *(f"ship motion {where}" for where, _ in HEADINGS), "summary"]


def run(session: Session, p: Values) -> dict:
    first, *keys, last = plan(p)
    session.step(first, lambda: (session.move_to(0.0, 0.0, 0.0), precheck(session, _trajectory(p)),
                                 session.wait(5.0), session.restart_and_align(p.alignment_limit_s)), repeat=True)
    motions = [session.step(key, lambda: _motion(session, where, heading, p))
               for key, (where, heading) in zip(keys, HEADINGS)]
    sec = 1.0 / math.cos(session.station.site.latitude)
    return session.step(last, lambda: {"ship_motion": {
        "motions": motions, "clock": measure_campaign_clock(session, CLOCK, motions),
        "latitude_deg": math.degrees(session.station.site.latitude), "band_deg": p.band_deg,
        "interval_s": p.interval_s, "settling_limit_s": p.settling_limit_s,
        "limit_mean_deg": p.limit_mean_deg * sec, "limit_peak_deg": p.limit_peak_deg * sec}}, repeat=True)


def _trajectory(p: Values):
    return scorsby(roll=(math.radians(p.roll_deg), p.roll_period_s), pitch=(math.radians(p.pitch_deg), p.pitch_period_s),
                   yaw=(math.radians(p.yaw_deg), p.yaw_period_s), duration=p.motion_s, rest=p.rest_s)


def _motion(session: Session, where: str, heading: float, p: Values) -> dict:
    session.move_to(heading, 0.0, 0.0)
    data = capture(session, _trajectory(p), 1.0, 5.0)
    result = analyse_motion(session.station, data, p.rest_s, p.interval_s, p.band_deg)
    settled = result.settled.settling_s
    session.measure(SETTLING, result.motion_s if settled is None else settled, where=where)
    if result.mean_deg is None:  # not settled within the motion: no dynamic error to judge
        return {"where": where, "heading_deg": heading, **result.to_dict()}
    sec, u = 1.0 / math.cos(session.station.site.latitude), result.u_reference_max_deg
    session.measure(MEAN, result.mean_deg, where=where, uncertainty=u, low=-p.limit_mean_deg * sec,
                    high=p.limit_mean_deg * sec)
    session.measure(PEAK, abs(result.peak_deg), where=where, uncertainty=u, high=p.limit_peak_deg * sec)
    session.measure(RMS, result.rms_deg, where=where)
    return {"where": where, "heading_deg": heading, **result.to_dict()}
