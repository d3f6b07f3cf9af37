"""The table/unit clock offset from the one signal both clocks see: the body rate.

The table's samples give the body -> NED rotation at each SYNC, so the body rate the table imposes is the
rotation between consecutive samples, in body axes. The unit's raw increments give the same rate from
its gyros (plus the Earth rate and the gyro biases, removed as their mean at rest before the motion).
The body axis that moves most carries the signal; :func:`estimate_time_relation` finds the offset within
a second of where both clocks first see the motion. The
unit's algorithm is not in this path, so its latency does not bias the relation. The drift is not fitted
per record (over a record of minutes 20 ppm moves the clocks by a millisecond, not separable from the
offset): each record's offset holds at its fit's epoch, and :func:`campaign_clock` fits offset and drift
over a campaign's records and gives the timing term that relation leaves in each record's reference.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from bench.analysis.dynamic_capture import Capture
from bench.analysis.reference_motion import MovingReference, moving_reference
from bench.analysis.timing import TimeRelation, campaign_relation, estimate_time_relation
from bench.engine.measurements import Spec
from bench.station import Station

MAX_LAG_S = 1.0
"""How far from the onset's guess the clock offset is sought, s."""

def on_table_clock(station: Station, data: Capture) -> MovingReference:
    """The reference at the table's own sample times (no clock relation needed)."""
    run = data.run
    return moving_reference(station, *run.track, run.track[0],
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


def clock_summary(relation: TimeRelation, reference: MovingReference) -> dict:
    """What a record keeps of its clock relation for the campaign's fit: the drift-free offset, the epoch it
    holds at, the span of table time the reference covers and its largest heading rate."""
    return {"clock_offset_s": relation.offset_s, "u_clock_offset_s": relation.u_offset_s,
            "clock_epoch_s": relation.epoch_s,
            "table_span_s": [float(reference.table_times.min()), float(reference.table_times.max())],
            "peak_heading_rate_deg_s": float(np.degrees(np.abs(reference.rates[:, 0]).max()))}


def campaign_clock(records: Sequence[dict]) -> dict:
    """Offset and drift over the campaign's records (each with :func:`clock_summary`'s keys), and for each
    record the standard uncertainty of that relation over its span, how far the record's own drift-free
    relation lies from it there, and the timing term both give its reference heading (peak rate x their
    root sum of squares)."""
    own = [TimeRelation(r["clock_offset_s"], 0.0, r["u_clock_offset_s"], 0.0, r["clock_epoch_s"], 0.0)
           for r in records]
    fit = campaign_relation(own)
    rows = []
    for record, relation in zip(records, own):
        span = np.array(record["table_span_s"])
        u_t = float(np.sqrt(fit.u_offset_s ** 2 + ((span - fit.epoch_s) * fit.u_drift) ** 2).max())
        apart = float(np.abs(fit.to_measured(span) - relation.to_measured(span)).max())
        rows.append({"u_time_s": u_t, "own_relation_off_s": apart,
                     "u_timing_deg": record["peak_heading_rate_deg_s"] * math.hypot(u_t, apart)})
    return {"offset_s": fit.offset_s, "u_offset_s": fit.u_offset_s, "drift_ppm": fit.drift * 1e6,
            "u_drift_ppm": fit.u_drift * 1e6, "epoch_s": fit.epoch_s, "chi": fit.rms_residual, "records": rows}


def clock_specs(section: str) -> tuple[Spec, Spec]:
    """The campaign clock's offset and drift as reported measurements (no clause sets a limit) of ``section``."""
    return (Spec("clock offset, unit against table, at the campaign's epoch", "s", section=section,
                 doc="fitted with the drift over every record of the campaign"),
            Spec("clock drift, unit against table", "ppm", section=section,
                 doc="fitted with the offset over every record of the campaign"))


def measure_campaign_clock(session, specs: tuple[Spec, Spec], records: Sequence[dict]) -> dict:
    """:func:`campaign_clock` over ``records``, its offset and drift taken as ``specs`` with their uncertainties."""
    clock = campaign_clock(records)
    session.measure(specs[0], clock["offset_s"], uncertainty=clock["u_offset_s"])
    session.measure(specs[1], clock["drift_ppm"], uncertainty=clock["u_drift_ppm"])
    return clock
