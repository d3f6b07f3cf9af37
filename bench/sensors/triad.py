"""A sensor triad that turns true increments into what the unit's sensors output.

Inputs and outputs are increments per sample period (rad for gyros, m/s for accelerometers),
as a FOG's pulse output and a quartz accelerometer's V/F converter deliver them. Quantization
keeps its remainder from sample to sample, so it adds noise but never drift.
"""

from __future__ import annotations

import math

import numpy as np

from bench.sensors.error_model import TriadErrors
from bench.sensors.noise import FlickerNoise, RandomWalk


class SensorTriad:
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
