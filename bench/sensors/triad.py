"""A sensor triad that turns true increments into what the unit's sensors output.

Inputs and outputs are increments per sample period (rad for gyros, m/s for accelerometers),
as a FOG's pulse output and a quartz accelerometer's V/F converter deliver them. Quantization
keeps its remainder from sample to sample, so it adds noise but never drift. The arithmetic is
compiled (:mod:`bench.sensors.kernel`), the random numbers drawn in its loop, one generator per
noise process, so the streams are the same however the samples are chunked.
"""

from __future__ import annotations

import math

import numpy as np

from bench.sensors import kernel, normals
from bench.sensors.error_model import TriadErrors
from bench.sensors.noise import FLICKER_FLOOR, flicker_bank, flicker_holds


class SensorTriad:
    """Three sensors of one kind for one power-on: the turn-on bias is drawn at construction."""

    def __init__(self, errors: TriadErrors, dt: float, rng: np.random.Generator) -> None:
        self.errors = errors
        self.dt = dt
        self.turn_on_bias = errors.bias_repeatability * rng.standard_normal(3)
        # One generator per noise process: the stream is then the same however it is chunked.
        flicker_rng, walk_rng, white_rng = rng.spawn(3)
        times, unit_variances = flicker_bank(errors.bias_instability_band)
        self.flicker_hold = flicker_holds(times, dt)
        self.flicker_decay = np.exp(-self.flicker_hold * dt / times)
        floor = FLICKER_FLOOR * np.asarray(errors.bias_instability, dtype=float)
        # Stationary start: each process begins at a draw of its steady-state distribution.
        sigma = np.sqrt(unit_variances)[:, None] * floor[None, :]
        self.flicker_drive = sigma * np.sqrt(1.0 - self.flicker_decay**2)[:, None]
        self.flicker_state = sigma * flicker_rng.standard_normal(sigma.shape)
        self.flicker = bool(np.any(floor > 0.0))
        self.walk_step = np.asarray(errors.rate_random_walk, dtype=float) * math.sqrt(dt)
        self.walk_value = np.zeros(3)
        self.walk = bool(np.any(self.walk_step > 0.0))
        self.white_step = np.asarray(errors.white_noise, dtype=float) * math.sqrt(dt)
        self.white = bool(np.any(self.white_step))
        self.generators = (flicker_rng, walk_rng, white_rng)
        """Kept alive while the kernel draws from them through their pointers."""
        self.flicker_rng, self.walk_rng, self.white_rng = (normals.pointers(g) for g in self.generators)
        self.gain_t = np.ascontiguousarray(errors.gain.T)
        self.g_sensitivity_t = np.ascontiguousarray(errors.g_sensitivity.T, dtype=float)
        self.has_g_sensitivity = bool(np.any(errors.g_sensitivity))
        self.residual = np.zeros(3)
        self.samples = 0
        """Samples measured since power-on: the flicker processes' updates fall on multiples of their holds."""
        self.constant_bias = np.asarray(self.total_constant_bias, dtype=float)
        """The same, as the kernel takes it (computed once: neither part changes within a power-on)."""
        self.quantum = float(errors.quantization)

    def __getstate__(self) -> dict:
        """A copy or a pickle keeps the generators, never the addresses of this one's (they are re-read)."""
        return {k: v for k, v in self.__dict__.items() if k not in ("flicker_rng", "walk_rng", "white_rng")}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self.flicker_rng, self.walk_rng, self.white_rng = (normals.pointers(g) for g in self.generators)

    @property
    def total_constant_bias(self) -> np.ndarray:
        """Fixed plus this power-on's turn-on bias, signal units."""
        return self.errors.bias + self.turn_on_bias

    def measure(self, true_increments: np.ndarray, force_increments: np.ndarray | None = None) -> np.ndarray:
        """Sensor output increments (n, 3) for true increments (n, 3) over consecutive samples.

        ``force_increments`` (velocity increments, m/s) feed the g-sensitivity of gyros.
        """
        use_force = self.has_g_sensitivity and force_increments is not None
        true = np.ascontiguousarray(true_increments, dtype=float)
        force = np.ascontiguousarray(force_increments, dtype=float) if use_force else true
        out = kernel.measure(true, force, self.gain_t, self.g_sensitivity_t, use_force, self.constant_bias, self.dt,
                             self.flicker, self.flicker_decay, self.flicker_drive, self.flicker_state, self.flicker_hold,
                             self.samples, self.flicker_rng, self.walk, self.walk_step, self.walk_value, self.walk_rng,
                             self.white, self.white_step, self.white_rng, self.quantum, self.residual)
        self.samples += len(true)
        return out
