"""A turn on the table against the unit's output: heading error during and after, rate of turn, latency.

1. The clock offset from the body rate both clocks see (:mod:`bench.analysis.dynamic_clock`).
2. The reference heading at each output instant (:mod:`bench.analysis.reference_motion`) with the timing
   term in its uncertainty; the heading error during the turn (max |e| while the table turns faster
   than half the commanded rate), just before and after it (means over the windows).
3. The latency: the unit's heading against the reference heading through the clock relation, drift
   fixed (the pre-turn error removed first: a constant error and a delay cannot be told apart in a
   constant-rate turn); its uncertainty adds the relation's offset uncertainty.
4. The rate of turn: the unit's heading differentiated over the constant-rate part against the table's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bench.analysis.dynamic_capture import Capture
from bench.analysis.dynamic_clock import clock_relation, clock_summary, on_table_clock
from bench.analysis.dynamic_lever_arm import peak_horizontal_acceleration
from bench.analysis.reference_motion import moving_reference
from bench.analysis.timing import TimeRelation, estimate_time_relation
from bench.station import Station

SERIES_POINTS = 400
"""Points of each time series kept for the report (every output is in the raw record)."""


@dataclass(frozen=True)
class TurnResult:
    rate_deg_s: float
    relation: TimeRelation
    latency_s: float
    u_latency_s: float
    error_before_deg: float
    error_during_max_deg: float
    """Signed error of largest magnitude while turning."""
    error_after_deg: float
    change_deg: float
    """After minus before: what the turn left in the heading (a z scale-factor error: S x angle)."""
    rot_error_deg_s: float
    """Unit rate of turn minus the table's, mean over the constant-rate part."""
    follow_up_deg: float
    """Largest |table rate x latency| during the turn: the heading error the latency alone makes."""
    u_reference_max_deg: float
    """Largest standard uncertainty of the moving reference heading (static and timing terms)."""
    horizontal_accel_m_s2: float
    """Peak horizontal acceleration the turn imposed through the mount's lever arm (centripetal, and tangential
    in the ramps)."""
    clock: dict
    """:func:`bench.analysis.dynamic_clock.clock_summary`: the record's part in the campaign's clock fit."""
    series: dict

    def to_dict(self) -> dict:
        return {"rate_deg_s": self.rate_deg_s, **self.clock, "latency_s": self.latency_s, "u_latency_s": self.u_latency_s,
                "error_before_deg": self.error_before_deg, "error_during_max_deg": self.error_during_max_deg,
                "error_after_deg": self.error_after_deg, "change_deg": self.change_deg,
                "rot_error_deg_s": self.rot_error_deg_s, "follow_up_deg": self.follow_up_deg,
                "u_reference_max_deg": self.u_reference_max_deg,
                "horizontal_accel_m_s2": self.horizontal_accel_m_s2, "series": self.series}


def analyse_turn(station: Station, data: Capture, rate: float, window_s: float) -> TurnResult:
    """``rate``: the commanded rate, rad/s; ``window_s``: unit seconds averaged just before and after."""
    run = data.run
    relation = clock_relation(station, data, window_s)
    inside = (relation.to_reference(data.attitude_times) >= run.times[0]) & \
             (relation.to_reference(data.attitude_times) <= run.times[-1])
    times, headings, quaternions = data.attitude_times[inside], data.headings[inside], data.quaternions[inside]
    reference = moving_reference(station, *run.track, times, relation, run.track_sag)
    euler, _ = reference.errors(quaternions)
    error = np.degrees(euler[:, 0])
    table_rate = reference.rates[:, 0]
    turning = np.abs(table_rate) > 0.5 * abs(rate)
    if not turning.any():
        raise ValueError("the table never turned faster than half the commanded rate during the record")
    start, end = times[turning][0], times[turning][-1]
    before = (times < start) & (times >= start - window_s)
    after = (times > end + 0.5 * window_s) & (times <= end + 1.5 * window_s)
    if not before.any() or not after.any():
        raise ValueError(f"the record holds no output within {window_s:g} s before and after the turn")
    e_before, e_after = float(error[before].mean()), float(error[after].mean())
    during = float(error[turning][np.argmax(np.abs(error[turning]))])

    # latency: the unit heading (its pre-turn error removed) against the reference heading on the table clock
    on_table = on_table_clock(station, data)
    reference_heading = np.unwrap(on_table.attitude[:, 0])
    unit_heading = headings - math.radians(e_before)
    unit_heading += 2.0 * math.pi * np.round((np.interp(relation.to_reference(times[0]), run.track[0],
                                                        reference_heading) - unit_heading[0]) / (2.0 * math.pi))
    delay = estimate_time_relation(run.track[0], reference_heading, relation.to_reference(times), unit_heading,
                                   fit_drift=False, max_lag_s=1.0)
    latency, u_latency = delay.offset_s, math.hypot(delay.u_offset_s, relation.u_offset_s)

    steady = turning & (np.abs(table_rate - rate) < 0.02 * abs(rate))
    unit_rate = np.gradient(headings, times)
    rot_error = float(np.degrees(np.mean(unit_rate[steady] - table_rate[steady]))) if steady.sum() > 2 else math.nan
    stride = max(1, len(times) // SERIES_POINTS)
    series = {"time_s": (times[::stride] - start).round(3).tolist(),
              "heading_error_deg": error[::stride].round(5).tolist(),
              "reference_rate_deg_s": np.degrees(table_rate[::stride]).round(4).tolist(),
              "u_reference_deg": np.degrees(reference.u[::stride, 0]).round(5).tolist()}
    return TurnResult(math.degrees(rate), relation, latency, u_latency, e_before, during, e_after,
                      e_after - e_before, rot_error, float(np.degrees(np.max(np.abs(table_rate)) * abs(latency))),
                      float(np.degrees(reference.u[:, 0].max())), peak_horizontal_acceleration(station, *run.track),
                      clock_summary(relation, reference), series)
