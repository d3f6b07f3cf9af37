"""Coloured noise processes that streams of any length need: flicker (bias instability) and random walk.

Flicker noise has no finite-state generator, so the bias instability is emulated, as is usual
in inertial simulators, by a bank of first-order Gauss-Markov processes with correlation times
spaced two per decade; their variances are fitted (non-negative least squares) so that the
bank's Allan deviation is flat at 0.664 B across the band. The state carries across calls, so
a stream cut into chunks is the same stream.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import nnls

FLICKER_FLOOR = 0.664
"""Allan-deviation minimum of flicker noise per unit bias instability B (IEEE 952)."""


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


class FlickerNoise:
    """Bias instability of three axes as a streaming Gauss-Markov bank."""

    MAX_SPAN = 20.0
    """Longest stretch, in units of the shortest correlation time, filtered in one vector step."""

    def __init__(self, instability: np.ndarray, band: tuple[float, float], dt: float,
                 rng: np.random.Generator) -> None:
        self.rng = rng
        times, unit_variances = flicker_bank(band)
        self.decay = np.exp(-dt / times)
        floor = FLICKER_FLOOR * np.asarray(instability, dtype=float)
        # Stationary start: each process begins at a draw of its steady-state distribution.
        sigma = np.sqrt(unit_variances)[:, None] * floor[None, :]
        self.drive = sigma * np.sqrt(1.0 - self.decay**2)[:, None]
        self.state = sigma * rng.standard_normal(sigma.shape)
        self.active = bool(np.any(floor > 0.0))
        self.max_chunk = max(1, int(self.MAX_SPAN * times.min() / dt))

    def sample(self, n: int) -> np.ndarray:
        """The next ``n`` values (n, 3) of the summed bank."""
        if not self.active:
            return np.zeros((n, 3))
        parts = [self._filter(min(self.max_chunk, n - start)) for start in range(0, n, self.max_chunk)]
        return parts[0] if len(parts) == 1 else np.concatenate(parts)

    def _filter(self, n: int) -> np.ndarray:
        """x_k = a x_(k-1) + w_k for every process at once: x_k = a^k (x_0 + sum_j a^-j w_j)."""
        # drawn sample by sample (time-major), so the stream does not depend on the chunking
        w = self.drive[:, None, :] * self.rng.standard_normal((n, len(self.decay), 3)).transpose(1, 0, 2)
        powers = self.decay[:, None] ** np.arange(1, n + 1)[None, :]
        x = powers[:, :, None] * (self.state[:, None, :] + np.cumsum(w / powers[:, :, None], axis=1))
        self.state = x[:, -1, :].copy()
        return x.sum(axis=0)


class RandomWalk:
    """Integrated white noise of three axes (rate random walk of a bias)."""

    def __init__(self, density: np.ndarray, dt: float, rng: np.random.Generator) -> None:
        self.step = np.asarray(density, dtype=float) * math.sqrt(dt)
        self.rng = rng
        self.value = np.zeros(3)
        self.active = bool(np.any(self.step > 0.0))

    def sample(self, n: int) -> np.ndarray:
        if not self.active:
            return np.zeros((n, 3))
        path = self.value + np.cumsum(self.step * self.rng.standard_normal((n, 3)), axis=0)
        self.value = path[-1].copy()
        return path
