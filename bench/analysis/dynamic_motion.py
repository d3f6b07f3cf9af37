"""The unit under oscillation (a Scorsby table) against the moving reference: settling in motion, then its
dynamic heading error.

The clock offset comes from the body rate both clocks see (:mod:`bench.analysis.dynamic_clock`); the
reference is taken at each output instant with the timing term in its uncertainty. ISO 22090-1's notion of
*settled* (three readings in a row within a band) is applied in motion: a reading is the mean heading error
over one ``interval_s`` of the motion (whole oscillations averaged, so it reads the error the unit settles
to, not the swing the dynamic error then judges), the intervals counted from the motion's start in unit
time. The settling time in motion runs from the motion's start to the end of the third reading; the
dynamic error (mean, peak, RMS) is taken from there to the motion's end. A unit that does not settle within
the record has no dynamic error to judge: the result says so (``settling_s`` None).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bench.analysis.dynamic_capture import Capture
from bench.analysis.dynamic_clock import clock_relation, clock_summary
from bench.analysis.dynamic_lever_arm import peak_horizontal_acceleration
from bench.analysis.reference_motion import moving_reference
from bench.analysis.timing import TimeRelation
from bench.station import Station

SERIES_POINTS = 400
"""Points of each time series kept for the report (every output is in the raw record)."""

SETTLED_READINGS = 3
"""ISO 22090-1: settled once three readings in a row lie within the band."""


@dataclass(frozen=True)
class Settled:
    """The unit settled ``settling_s`` after the motion's start (None: not within the record)."""

    settling_s: float | None
    readings_deg: list[float]
    """The mean heading error of each whole interval of the motion, in order."""


@dataclass(frozen=True)
class MotionResult:
    relation: TimeRelation
    settled: Settled
    error_before_deg: float
    """Mean heading error at rest before the motion (over the rest the record holds)."""
    mean_deg: float | None
    peak_deg: float | None
    """Signed error of largest magnitude, after settling in motion (None when it did not settle)."""
    rms_deg: float | None
    pitch_peak_deg: float | None
    roll_peak_deg: float | None
    u_reference_max_deg: float
    motion_s: float
    """Unit seconds of motion the record holds (the span settling was looked for in)."""
    horizontal_accel_m_s2: float
    """Peak horizontal acceleration the motion imposed on the unit through the mount's lever arm."""
    clock: dict
    series: dict

    def to_dict(self) -> dict:
        return {**self.clock, "settling_s": self.settled.settling_s, "readings_deg": self.settled.readings_deg,
                "motion_s": self.motion_s, "horizontal_accel_m_s2": self.horizontal_accel_m_s2,
                "error_before_deg": self.error_before_deg, "mean_deg": self.mean_deg,
                "peak_deg": self.peak_deg, "rms_deg": self.rms_deg, "pitch_peak_deg": self.pitch_peak_deg,
                "roll_peak_deg": self.roll_peak_deg, "u_reference_max_deg": self.u_reference_max_deg,
                "series": self.series}


def settling_in_motion(times: np.ndarray, error_deg: np.ndarray, start: float, end: float, interval_s: float,
                       band_deg: float) -> Settled:
    """Readings over the whole intervals of [start, end] (unit time); settled at the end of the first reading
    that closes ``SETTLED_READINGS`` in a row spanning at most ``band_deg``."""
    edges = start + interval_s * np.arange(int((end - start) / interval_s + 1e-6) + 1)  # whole intervals, to a µs
    index = np.searchsorted(edges, times, side="right") - 1
    readings = [float(error_deg[index == k].mean()) for k in range(len(edges) - 1) if (index == k).any()]
    if len(readings) < len(edges) - 1:
        raise ValueError(f"an interval of {interval_s:g} s in motion holds no output of the unit")
    for k in range(SETTLED_READINGS - 1, len(readings)):
        last = readings[k - SETTLED_READINGS + 1: k + 1]
        if max(last) - min(last) <= band_deg:
            return Settled(float(edges[k + 1] - start), readings)
    return Settled(None, readings)


def analyse_motion(station: Station, data: Capture, rest_s: float, interval_s: float, band_deg: float) -> MotionResult:
    """``rest_s``: seconds the trajectory rests before its motion; ``interval_s``, ``band_deg``: the settling
    readings' length and band (see the module docstring)."""
    run = data.run
    relation = clock_relation(station, data, rest_s)
    back = relation.to_reference(data.attitude_times)
    inside = (back >= run.times[0]) & (back <= run.times[-1])
    times = data.attitude_times[inside]
    reference = moving_reference(station, *run.track, times, relation, run.track_sag)
    euler, _ = reference.errors(data.quaternions[inside])
    error = np.degrees(euler)
    start = relation.to_measured(np.array([run.start_time + rest_s]))[0]
    end = relation.to_measured(np.array([run.start_time + run.trajectory.duration]))[0]
    before = (times < start) & (times >= start - rest_s + 1.0)
    if not before.any():
        raise ValueError("the record holds no output at rest before the motion")
    settled = settling_in_motion(times, error[:, 0], start, end, interval_s, band_deg)
    stride = max(1, len(times) // SERIES_POINTS)
    series = {"time_s": (times[::stride] - start).round(3).tolist(),
              "heading_error_deg": error[::stride, 0].round(5).tolist(),
              "reference_rate_deg_s": np.degrees(reference.rates[::stride, 0]).round(4).tolist(),
              "u_reference_deg": np.degrees(reference.u[::stride, 0]).round(5).tolist()}
    clock = clock_summary(relation, reference)
    imposed = peak_horizontal_acceleration(station, *run.track)
    judged = (times >= start + (settled.settling_s or 0.0)) & (times <= end)
    if settled.settling_s is None or judged.sum() < 2:  # nothing settled left to judge
        return MotionResult(relation, settled, float(error[before, 0].mean()), None, None, None, None, None,
                            float(np.degrees(reference.u[:, 0].max())), float(end - start), imposed, clock,
                            series)
    heading = error[judged, 0]
    return MotionResult(relation, settled, float(error[before, 0].mean()),
                        float(heading.mean()), float(heading[np.argmax(np.abs(heading))]),
                        float(np.sqrt(np.mean(heading ** 2))), float(np.abs(error[judged, 1]).max()),
                        float(np.abs(error[judged, 2]).max()), float(np.degrees(reference.u[judged, 0].max())),
                        float(end - start), imposed, clock, series)
