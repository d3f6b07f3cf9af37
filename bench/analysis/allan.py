"""Overlapping Allan deviation of sensor rates, with Greenhall confidence intervals (NIST SP 1065).

The curve is computed by ``allantools`` on rate ("frequency") data, which is linear in its
input, so any rate unit goes in and the deviation comes out in that unit. A record may consist
of several contiguous segments (a resumed campaign restarts the unit, so its turn-on bias jumps
between them): the Allan variance is pooled over the segments, never taken across a gap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import allantools
import numpy as np

ONE_SIGMA = math.erf(1.0 / math.sqrt(2.0))
"""Coverage of a ±1σ interval (0.683): the intervals are standard, as NIST SP 1065 gives them."""

MIN_CLUSTERS = 8
"""Longest τ is the shortest segment / MIN_CLUSTERS: beyond it the estimate has too few degrees of freedom."""

ALPHA = {"white_pm": 2, "white_fm": 0, "flicker_fm": -1, "random_walk_fm": -2}
"""Power-law exponent of the rate's PSD for each noise type (quantization, ARW, bias instability, RRW)."""


@dataclass(frozen=True)
class AllanCurve:
    """Overlapping Allan deviation at averaging times ``tau_s`` (same unit as the rates)."""

    tau_s: np.ndarray
    adev: np.ndarray
    m: np.ndarray
    """Averaging factor: τ = m × sample period."""
    segment_samples: tuple[int, ...]
    """Rate samples in each pooled segment."""

    @property
    def avar(self) -> np.ndarray:
        return self.adev**2


def octave_factors(samples: int) -> np.ndarray:
    """Averaging factors 1, 2, 4, … up to samples / MIN_CLUSTERS (octave spacing keeps neighbours less correlated)."""
    if samples < 2 * MIN_CLUSTERS:
        raise ValueError(f"a record of {samples} samples is too short for an Allan deviation "
                         f"(at least {2 * MIN_CLUSTERS})")
    return 2 ** np.arange(int(math.log2(samples / MIN_CLUSTERS)) + 1)


def oadev(segments: list[np.ndarray], sample_period_s: float, m: np.ndarray | None = None) -> AllanCurve:
    """Overlapping ADEV of rate samples (one 1-D array per contiguous segment), pooled over segments.

    Each segment's Allan variance at τ is weighted by its number of second differences, which
    is the overlapping estimator of one record with the gaps left out. ``m`` defaults to
    :func:`octave_factors` of the longest segment; a segment shorter than 2 m adds nothing at m.
    """
    if sample_period_s <= 0.0:
        raise ValueError(f"sample period must be > 0 s, got {sample_period_s}")
    segments = [np.asarray(s, dtype=float) for s in segments if len(s)]
    if not segments:
        raise ValueError("no rate samples")
    if m is None:
        m = octave_factors(max(len(s) for s in segments))
    m = np.asarray(m, dtype=int)
    rate_hz = 1.0 / sample_period_s
    weighted, terms = np.zeros(len(m)), np.zeros(len(m))
    for segment in segments:
        usable = m[2 * m <= len(segment)]
        if not len(usable):
            continue
        taus, adev, _, ns = allantools.oadev(segment, rate=rate_hz, data_type="freq", taus=usable / rate_hz)
        index = np.searchsorted(m, np.rint(taus * rate_hz).astype(int))
        weighted[index] += adev**2 * ns
        terms[index] += ns
    keep = terms > 0
    if not keep.any():
        raise ValueError("every segment is too short for an Allan deviation")
    return AllanCurve(m[keep] * sample_period_s, np.sqrt(weighted[keep] / terms[keep]), m[keep],
                      tuple(len(s) for s in segments))


def edf(curve: AllanCurve, alpha: np.ndarray) -> np.ndarray:
    """Equivalent degrees of freedom of each point (Greenhall's algorithm), for noise types ``alpha``.

    Segments are independent, so their degrees of freedom add.
    """
    out = np.zeros(len(curve.m))
    for i, (m, a) in enumerate(zip(curve.m, np.asarray(alpha, dtype=int))):
        for n in curve.segment_samples:
            if 2 * m <= n:
                out[i] += _greenhall(int(a), int(m), n + 1)  # n rate samples are n + 1 phase points
    return out


def _greenhall(alpha: int, m: int, phase_points: int) -> float:
    try:
        return float(allantools.edf_greenhall(alpha=alpha, d=2, m=m, N=phase_points, overlapping=True))
    except NotImplementedError:  # white PM with very few clusters: fall back to the simple formula
        return float(allantools.edf_simple(phase_points, m, alpha))


def confidence_interval(adev: np.ndarray, dof: np.ndarray, coverage: float = ONE_SIGMA) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper limits of each deviation for chi-square with ``dof`` degrees of freedom."""
    limits = [allantools.confidence_interval(float(d), float(k), ci=coverage) for d, k in zip(adev, dof)]
    low, high = zip(*limits) if limits else ((), ())
    return np.array(low), np.array(high)
