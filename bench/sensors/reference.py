"""The reference sensor triad, in numpy a call at a time: kept ONLY as the reference that
``benchmarks/model_speed.py`` and ``tests/sim/test_kernel.py`` compare the compiled sensors of
:mod:`bench.sensors.triad` against. Same models, same random streams, drawn in the same order;
the flicker bank is filtered here in closed form chunk by chunk, there sample by sample.
"""

from __future__ import annotations

import math

import numpy as np

from bench.sensors.error_model import TriadErrors
from bench.sensors.noise import FLICKER_FLOOR, flicker_bank, flicker_holds


class FlickerNoise:
    """Bias instability of three axes as a streaming Gauss-Markov bank, each process held between its updates."""

    MAX_SPAN = 20.0
    """Longest stretch, in units of the shortest correlation time, filtered in one vector step."""

    def __init__(self, instability: np.ndarray, band: tuple[float, float], dt: float,
                 rng: np.random.Generator) -> None:
        self.rng = rng
        times, unit_variances = flicker_bank(band)
        self.hold = flicker_holds(times, dt)
        self.decay = np.exp(-self.hold * dt / times)
        floor = FLICKER_FLOOR * np.asarray(instability, dtype=float)
        # Stationary start: each process begins at a draw of its steady-state distribution.
        sigma = np.sqrt(unit_variances)[:, None] * floor[None, :]
        self.drive = sigma * np.sqrt(1.0 - self.decay**2)[:, None]
        self.state = sigma * rng.standard_normal(sigma.shape)
        self.active = bool(np.any(floor > 0.0))
        self.max_chunk = max(1, int(self.MAX_SPAN * times.min() / dt))
        self.samples = 0

    def sample(self, n: int) -> np.ndarray:
        """The next ``n`` values (n, 3) of the summed bank."""
        if not self.active:
            return np.zeros((n, 3))
        parts = [self._filter(min(self.max_chunk, n - start)) for start in range(0, n, self.max_chunk)]
        return parts[0] if len(parts) == 1 else np.concatenate(parts)

    def _filter(self, n: int) -> np.ndarray:
        """At each process's updates x_l = a x_(l-1) + w_l, i.e. x_l = a^l (x_0 + sum_j a^-j w_j); held between."""
        due = (self.samples + np.arange(n))[:, None] % self.hold[None, :] == 0  # (n, K)
        w = np.zeros((n, len(self.decay), 3))
        w[due] = self.rng.standard_normal((int(due.sum()), 3))  # sample by sample, process by process
        values = np.empty((len(self.decay), n, 3))
        for p, (a, drive) in enumerate(zip(self.decay, self.drive)):
            updates = np.flatnonzero(due[:, p])
            if not len(updates):
                values[p] = self.state[p]
                continue
            powers = a ** np.arange(1, len(updates) + 1)[:, None]
            x = powers * (self.state[p] + np.cumsum(drive * w[updates, p] / powers, axis=0))
            last = np.searchsorted(updates, np.arange(n), side="right") - 1  # the update each sample holds
            values[p] = np.where((last >= 0)[:, None], x[np.maximum(last, 0)], self.state[p])
            self.state[p] = x[-1]
        self.samples += n
        return values.sum(axis=0)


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


class ReferenceSensorTriad:
    """Three sensors of one kind for one power-on: the turn-on bias is drawn at construction."""

    def __init__(self, errors: TriadErrors, dt: float, rng: np.random.Generator) -> None:
        self.errors = errors
        self.dt = dt
        self.turn_on_bias = errors.bias_repeatability * rng.standard_normal(3)
        # One generator per noise process: the stream is then the same however it is chunked.
        flicker_rng, walk_rng, self.rng = rng.spawn(3)
        self.flicker = FlickerNoise(errors.bias_instability, errors.bias_instability_band, dt, flicker_rng)
        self.random_walk = RandomWalk(errors.rate_random_walk, dt, walk_rng)
        self.white_step = errors.white_noise * math.sqrt(dt)
        self.gain_t = errors.gain.T
        self.g_sensitivity_t = errors.g_sensitivity.T
        self.has_g_sensitivity = bool(np.any(errors.g_sensitivity))
        self.residual = np.zeros(3)

    @property
    def total_constant_bias(self) -> np.ndarray:
        """Fixed plus this power-on's turn-on bias, signal units."""
        return self.errors.bias + self.turn_on_bias

    def measure(self, true_increments: np.ndarray, force_increments: np.ndarray | None = None) -> np.ndarray:
        """Sensor output increments (n, 3) for true increments (n, 3) over consecutive samples.

        ``force_increments`` (velocity increments, m/s) feed the g-sensitivity of gyros.
        """
        n = len(true_increments)
        bias = self.total_constant_bias + self.flicker.sample(n) + self.random_walk.sample(n)
        out = true_increments @ self.gain_t + bias * self.dt
        if self.has_g_sensitivity and force_increments is not None:
            out += force_increments @ self.g_sensitivity_t
        if np.any(self.white_step):
            out += self.white_step * self.rng.standard_normal((n, 3))
        return self._quantize(out)

    def _quantize(self, increments: np.ndarray) -> np.ndarray:
        q = self.errors.quantization
        if q <= 0.0:
            return increments
        cumulative = self.residual + np.cumsum(increments, axis=0)
        counts = np.floor(cumulative / q)
        steps = np.diff(counts, axis=0, prepend=np.zeros((1, 3)))
        self.residual = cumulative[-1] - counts[-1] * q
        return steps * q
