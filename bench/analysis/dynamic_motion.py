"""The unit under oscillation (a Scorsby table) against the moving reference: its dynamic heading error.

The clock offset comes from the body rate both clocks see (:mod:`bench.analysis.dynamic_clock`); the
reference is taken at each output instant with the timing term in its uncertainty; the error is judged
after the unit has settled in motion (``settle_s`` from the start of the motion): its mean and its peak
(largest magnitude), as ISO 22090-1 asks of a compass on a rolling and pitching base.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bench.analysis.dynamic_capture import Capture
from bench.analysis.dynamic_clock import clock_relation
from bench.analysis.reference_motion import moving_reference
from bench.analysis.timing import TimeRelation
from bench.station import Station

SERIES_POINTS = 400
"""Points of each time series kept for the report (every output is in the raw record)."""


@dataclass(frozen=True)
class MotionResult:
    relation: TimeRelation
    error_before_deg: float
    """Mean heading error at rest before the motion (over the rest the record holds)."""
    mean_deg: float
    peak_deg: float
    """Signed error of largest magnitude, after settling in motion."""
    rms_deg: float
    pitch_peak_deg: float
    roll_peak_deg: float
    u_reference_max_deg: float
    series: dict

    def to_dict(self) -> dict:
        return {"clock_offset_s": self.relation.offset_s, "u_clock_offset_s": self.relation.u_offset_s,
                "error_before_deg": self.error_before_deg, "mean_deg": self.mean_deg, "peak_deg": self.peak_deg,
                "rms_deg": self.rms_deg, "pitch_peak_deg": self.pitch_peak_deg, "roll_peak_deg": self.roll_peak_deg,
                "u_reference_max_deg": self.u_reference_max_deg, "series": self.series}


def analyse_motion(station: Station, data: Capture, rest_s: float, settle_s: float) -> MotionResult:
    """``rest_s``: seconds the trajectory rests before its motion; ``settle_s``: from the motion's start."""
    run = data.run
    relation = clock_relation(station, data, rest_s)
    back = relation.to_reference(data.attitude_times)
    inside = (back >= run.times[0]) & (back <= run.times[-1])
    times = data.attitude_times[inside]
    reference = moving_reference(station, run.times, run.positions, times, relation)
    euler, _ = reference.errors(data.quaternions[inside])
    error = np.degrees(euler)
    start = relation.to_measured(np.array([run.start_time + rest_s]))[0]
    end = relation.to_measured(np.array([run.start_time + run.trajectory.duration]))[0]
    settled = (times >= start + settle_s) & (times <= end)
    before = (times < start) & (times >= start - rest_s + 1.0)
    if settled.sum() < 10:
        raise ValueError(f"the record holds too few outputs after settling {settle_s:g} s in motion")
    heading = error[settled, 0]
    stride = max(1, len(times) // SERIES_POINTS)
    series = {"time_s": (times[::stride] - start).round(3).tolist(),
              "heading_error_deg": error[::stride, 0].round(5).tolist(),
              "reference_rate_deg_s": np.degrees(reference.rates[::stride, 0]).round(4).tolist(),
              "u_reference_deg": np.degrees(reference.u[::stride, 0]).round(5).tolist()}
    if not before.any():
        raise ValueError("the record holds no output at rest before the motion")
    return MotionResult(relation, float(error[before, 0].mean()),
                        float(heading.mean()), float(heading[np.argmax(np.abs(heading))]),
                        float(np.sqrt(np.mean(heading ** 2))), float(np.abs(error[settled, 1]).max()),
                        float(np.abs(error[settled, 2]).max()), float(np.degrees(reference.u[settled, 0].max())), series)
