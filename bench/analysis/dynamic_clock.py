"""The table/unit clock offset from the one signal both clocks see: the body rate.

The table's samples give the body -> NED rotation at each SYNC, so the body rate the table imposes is the
rotation between consecutive samples, in body axes. The unit's raw increments give the same rate from
its gyros (plus the Earth rate and the gyro biases, removed as their mean at rest before the motion).
The body axis that moves most carries the signal; :func:`estimate_time_relation` finds the offset within
a second of where both clocks first see the motion. The
unit's algorithm is not in this path, so its latency does not bias the relation. The drift is not fitted:
over a record of minutes 20 ppm moves the clocks by a millisecond and is not separable from the offset.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from bench.analysis.dynamic_capture import Capture
from bench.analysis.reference_motion import MovingReference, moving_reference
from bench.analysis.timing import TimeRelation, estimate_time_relation
from bench.station import Station

MAX_LAG_S = 1.0
"""How far from the onset's guess the clock offset is sought, s."""

def on_table_clock(station: Station, data: Capture) -> MovingReference:
    """The reference at the table's own sample times (no clock relation needed)."""
    run = data.run
    return moving_reference(station, run.times, run.positions, run.times,
                            TimeRelation(0.0, 0.0, 0.0, 0.0, float(run.times[0]), 0.0))


def body_rates(reference: MovingReference) -> tuple[np.ndarray, np.ndarray]:
    """Mid-interval times and (N-1, 3) body rates, rad/s, between consecutive reference samples."""
    times = reference.table_times
    step = (reference.rotation[:-1].inv() * reference.rotation[1:]).as_rotvec()
    return 0.5 * (times[1:] + times[:-1]), step / np.diff(times)[:, None]


def clock_relation(station: Station, data: Capture, rest_s: float) -> TimeRelation:
    """The unit clock against the table's (``rest_s``: unit seconds at rest at the start of the raw record)."""
    mid, rates = body_rates(on_table_clock(station, data))
    axis = int(np.argmax(np.ptp(rates, axis=0)))
    rest = data.raw_times < data.raw_times[0] + rest_s
    if rest.sum() < 2:
        raise ValueError(f"the raw record holds no {rest_s:g} s at rest before the motion")
    gyro = data.gyro_rates[:, axis] - data.gyro_rates[rest, axis].mean()
    guess = _onset(data.raw_times, gyro, mid, rates[:, axis])  # the search runs within ±MAX_LAG_S of it
    found = estimate_time_relation(mid, rates[:, axis], data.raw_times - guess, gyro, max_lag_s=MAX_LAG_S,
                                   fit_drift=False)
    return dataclasses.replace(found, offset_s=found.offset_s + guess)


def _onset(raw_times: np.ndarray, gyro: np.ndarray, table_times: np.ndarray, table_rate: np.ndarray) -> float:
    """Unit minus table time of the motion's onset: where each clock first sees the rate pass a fifth of its
    peak (the same physical threshold on both: within a raw period of each other, whatever the host's load;
    an oscillation's correlation has a peak every period, so the fine search must start near the right one)."""
    threshold = 0.2 * np.abs(table_rate).max()
    if threshold == 0.0 or not (np.abs(gyro) > threshold).any():
        raise ValueError("no motion in the record to find the clock relation from")
    return float(raw_times[np.argmax(np.abs(gyro) > threshold)] - table_times[np.argmax(np.abs(table_rate) > threshold)])
