"""Coloured noise processes that streams of any length need: flicker (bias instability) and random walk.

Flicker noise has no finite-state generator, so the bias instability is emulated, as is usual
in inertial simulators, by a bank of first-order Gauss-Markov processes with correlation times
spaced two per decade; their variances are fitted (non-negative least squares) so that the
bank's Allan deviation is flat at 0.664 B across the band. The bank is run by the sensor
kernel (:mod:`bench.sensors.kernel`), its state carried from call to call.

A slow process is updated only every few samples and held in between (:func:`flicker_holds`): drawing
every process at every sample cost three quarters of the sensors' time (eleven processes, three axes, at
100 Hz), while the hold changes the bank's Allan deviation by 1.03e-4 of itself at most, from 0.1 s to
3000 s (``tests/sensors/test_flicker_hold.py`` computes it exactly from the held processes' covariance).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import nnls

FLICKER_FLOOR = 0.664
"""Allan-deviation minimum of flicker noise per unit bias instability B (IEEE 952)."""

HOLD_FRACTION = 0.03
"""Longest hold of a bank process between its updates, as a fraction of its correlation time."""


def gauss_markov_avar(tau: np.ndarray, variance: float, correlation_time: float) -> np.ndarray:
    """Allan variance of a first-order Gauss-Markov process of the given variance and correlation time."""
    x = np.asarray(tau) / correlation_time
    return variance / x**2 * (2.0 * x - 3.0 + 4.0 * np.exp(-x) - np.exp(-2.0 * x))


def flicker_bank(band: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Correlation times and variances of a Gauss-Markov bank whose ADEV is flat at 1 over ``band``.

    Returns the times (s) and the variances for a unit floor; scale the variances by (0.664 B)^2.
    """
    low, high = band
    times = np.logspace(math.log10(low) - 0.5, math.log10(high) + 0.5,
                        int(round(2 * math.log10(high / low))) + 3)
    taus = np.logspace(math.log10(low), math.log10(high), 60)
    design = np.column_stack([gauss_markov_avar(taus, 1.0, t) for t in times])
    variances, _ = nnls(design, np.ones_like(taus))
    keep = variances > 0.0
    return times[keep], variances[keep]


def flicker_holds(times: np.ndarray, dt: float) -> np.ndarray:
    """Samples between the updates of each process of correlation times ``times`` (s) at sample period ``dt``:
    as many as fit in ``HOLD_FRACTION`` of its correlation time, at least one (a fast process every sample).

    A process updated every M samples by its exact discretization, x <- a^M x + sigma sqrt(1 - a^2M) w,
    has the right variance and correlation at its updates; the hold between them is what it changes."""
    return np.maximum(1, np.floor(HOLD_FRACTION * np.asarray(times) / dt)).astype(np.int64)
