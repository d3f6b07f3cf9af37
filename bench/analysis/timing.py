"""The time relation between two clocks that see the same motion: the table's and the unit's.

In motion the reference attitude must be taken at the instant the unit's output describes, so the bench
needs ``t_unit = t_ref + offset + drift * (t_ref - t0)`` between the table's clock (its samples of the axis
rates) and the unit's (its own time stamps). Both see the same rate signal: the table from its encoders,
the unit from its gyros. The relation is found in two steps:

1. a coarse offset from the cross-correlation of the two rate signals on a common grid (any lag within
   ``max_lag_s``);
2. offset and drift refined by least squares (``scipy.optimize.least_squares``) on the unit's samples
   against the reference interpolated at the mapped times, with standard uncertainties from the
   Jacobian scaled by the residual scatter.

The same estimator with the drift fixed gives a unit's latency: its attitude output against the
reference attitude mapped through the known clock relation, and a record's offset where one record is too
short to separate a drift (20 ppm over a minute is 1.2 ms): that offset is the relation's at the fit's
information-weighted mean instant, whatever the drift, so :func:`campaign_relation` fits offset and drift
over a campaign's records from them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares


@dataclass(frozen=True)
class TimeRelation:
    """``t_measured = t_reference + offset_s + drift * (t_reference - epoch_s)``."""

    offset_s: float
    drift: float
    """Dimensionless rate difference (20e-6 is 20 ppm)."""
    u_offset_s: float
    u_drift: float
    epoch_s: float
    """Reference time the offset holds at; for a fit with the drift fixed, the fit's information-weighted mean
    instant (where the offset it found is the relation's, whatever the drift)."""
    rms_residual: float

    def to_measured(self, t_reference: np.ndarray) -> np.ndarray:
        return t_reference + self.offset_s + self.drift * (t_reference - self.epoch_s)

    def to_reference(self, t_measured: np.ndarray) -> np.ndarray:
        return self.epoch_s + (t_measured - self.offset_s - self.epoch_s) / (1.0 + self.drift)


def estimate_time_relation(t_reference: np.ndarray, reference: np.ndarray, t_measured: np.ndarray,
                           measured: np.ndarray, *, max_lag_s: float = 1.0, fit_drift: bool = True) -> TimeRelation:
    """The relation of the measured signal's clock to the reference's (see the module docstring).

    ``reference`` and ``measured`` are the same physical quantity (a rate, an angle) sampled on their own
    clocks; the signal must vary (a turn, an oscillation) or the time relation is undetermined.
    """
    t_reference, reference = _sorted(t_reference, reference)
    t_measured, measured = _sorted(t_measured, measured)
    if np.ptp(reference) == 0.0:
        raise ValueError("the reference signal does not vary: no time relation can be found from it")
    epoch = float(t_reference[0])
    coarse = _coarse_offset(t_reference, reference, t_measured, measured, max_lag_s)
    inside = _inside(t_measured, t_reference, coarse, max_lag_s)
    t_fit, y_fit = t_measured[inside], measured[inside]

    def residuals(p: np.ndarray) -> np.ndarray:
        offset, drift = p[0], (p[1] * 1e-6 if fit_drift else 0.0)
        back = epoch + (t_fit - offset - epoch) / (1.0 + drift)
        return np.interp(back, t_reference, reference) - y_fit

    start = np.array([coarse, 0.0]) if fit_drift else np.array([coarse])
    fit = least_squares(residuals, start, x_scale=np.array([1e-3, 1.0])[: len(start)], method="lm")
    dof = max(len(t_fit) - len(start), 1)
    scatter = float(np.sqrt(np.sum(fit.fun ** 2) / dof))
    covariance = np.linalg.pinv(fit.jac.T @ fit.jac) * scatter ** 2
    u = np.sqrt(np.diag(covariance))
    if not fit_drift:  # the offset describes the instants the signal's slope weighs most
        weight = fit.jac[:, 0] ** 2
        epoch = float(np.sum(weight * (t_fit - fit.x[0])) / np.sum(weight)) if weight.sum() > 0 else epoch
    return TimeRelation(float(fit.x[0]), float(fit.x[1]) * 1e-6 if fit_drift else 0.0, float(u[0]),
                        float(u[1]) * 1e-6 if fit_drift else 0.0, epoch, scatter)


def campaign_relation(records: Sequence[TimeRelation]) -> TimeRelation:
    """Offset and drift over a campaign's records, from each record's drift-free offset at its epoch.

    A weighted straight line through (epoch, offset) with weights 1/u²; the epoch of the result is the
    weighted mean of the records' epochs, where offset and drift are uncorrelated (so u(t) of
    :func:`bench.analysis.reference_motion.moving_reference` is exact). With three records or more a
    scatter beyond the records' uncertainties (reduced chi² above 1) widens both uncertainties;
    ``rms_residual`` is the root of the reduced chi² (0 with two records: none is left to judge it).
    """
    if len(records) < 2 or any(r.drift != 0.0 for r in records):
        raise ValueError("a campaign's clock drift needs the drift-free offsets of two records or more")
    times = np.array([r.epoch_s for r in records])
    offsets = np.array([r.offset_s for r in records])
    u = np.array([r.u_offset_s for r in records])
    if not np.all(u > 0.0) or np.ptp(times) == 0.0:
        raise ValueError("a campaign's clock drift needs records at distinct instants with uncertain offsets")
    weight = 1.0 / u ** 2
    epoch = float(np.sum(weight * times) / weight.sum())
    dt = times - epoch
    drift = float(np.sum(weight * dt * offsets) / np.sum(weight * dt ** 2))
    offset = float(np.sum(weight * offsets) / weight.sum())
    dof = len(records) - 2
    chi2 = float(np.sum(weight * (offsets - offset - drift * dt) ** 2))
    birge = max(1.0, np.sqrt(chi2 / dof)) if dof else 1.0
    return TimeRelation(offset, drift, float(birge / np.sqrt(weight.sum())),
                        float(birge / np.sqrt(np.sum(weight * dt ** 2))), epoch, float(np.sqrt(chi2 / dof)) if dof else 0.0)


def _coarse_offset(t_reference: np.ndarray, reference: np.ndarray, t_measured: np.ndarray, measured: np.ndarray,
                   max_lag_s: float) -> float:
    """The lag of the cross-correlation's peak on a common grid, refined by a parabola through it."""
    step = min(np.median(np.diff(t_reference)), np.median(np.diff(t_measured)))
    lo, hi = max(t_reference[0], t_measured[0]), min(t_reference[-1], t_measured[-1])
    if hi - lo <= 2 * max_lag_s:
        raise ValueError("the two records overlap too little to find their time relation")
    grid = np.arange(lo, hi, step)
    a = np.interp(grid, t_reference, reference)
    b = np.interp(grid, t_measured, measured)
    a, b = a - a.mean(), b - b.mean()
    lags = np.arange(-int(max_lag_s / step), int(max_lag_s / step) + 1)
    n = len(grid)
    scores = np.array([np.dot(a[max(0, -k): n - max(0, k)], b[max(0, k): n - max(0, -k)]) for k in lags])
    best = int(np.argmax(scores))
    shift = 0.0
    if 0 < best < len(lags) - 1:
        left, mid, right = scores[best - 1: best + 2]
        curvature = left - 2 * mid + right
        shift = 0.5 * (left - right) / curvature if curvature else 0.0
    return float((lags[best] + shift) * step)


def _inside(t_measured: np.ndarray, t_reference: np.ndarray, offset: float, margin: float) -> np.ndarray:
    """The measured samples whose reference instants lie inside the reference record."""
    back = t_measured - offset
    return (back > t_reference[0] + margin) & (back < t_reference[-1] - margin)


def _sorted(times: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    times, values = np.asarray(times, float), np.asarray(values, float)
    if times.shape != values.shape or times.ndim != 1 or len(times) < 4:
        raise ValueError("a signal needs matching 1-D time and value arrays of at least 4 samples")
    order = np.argsort(times)
    return times[order], values[order]
