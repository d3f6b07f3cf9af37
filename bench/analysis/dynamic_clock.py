"""The table/unit clock offset from the one signal both clocks see: the body rate.

The table's samples give the body -> NED rotation at each SYNC, so the body rate the table imposes is the
rotation between consecutive samples, in body axes. The unit's raw increments give the same rate from
its gyros (plus the Earth rate and the gyro biases, removed as their mean at rest before the motion).
The body axis that moves most carries the signal; :func:`estimate_time_relation` finds the offset within
a second of the capture's guess (the two clocks read side by side at the start). The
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
"""How far from the capture's guess (unit time - station time at the start) the clock offset is sought, s."""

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
    guess = data.clock_guess_s  # the search runs within ±MAX_LAG_S of it: an oscillation has many peaks
    found = estimate_time_relation(mid, rates[:, axis], data.raw_times - guess, gyro, max_lag_s=MAX_LAG_S,
                                   fit_drift=False)
    return dataclasses.replace(found, offset_s=found.offset_s + guess)
