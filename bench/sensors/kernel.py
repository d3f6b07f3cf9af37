"""The sensor triad's per-sample arithmetic compiled with numba: errors, noise and quantization.

A chunk of samples costs one call instead of some twenty numpy calls (whose fixed cost, not
their arithmetic, bounded the simulated unit at the station's 10-sample steps). The random
numbers are still drawn by numpy, from the same generators in the same order as the reference
(:mod:`bench.sensors.reference`); the flicker bank is filtered by its recursion
x_k = a x_(k-1) + w_k, which the reference evaluates in closed form.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def measure(true: np.ndarray, force: np.ndarray, gain_t: np.ndarray, g_sensitivity_t: np.ndarray,
            use_force: bool, constant_bias: np.ndarray, dt: float,
            flicker_decay: np.ndarray, flicker_drive: np.ndarray, flicker_state: np.ndarray,
            flicker_normals: np.ndarray, walk_step: np.ndarray, walk_value: np.ndarray, walk_normals: np.ndarray,
            white_step: np.ndarray, white_normals: np.ndarray, quantum: float, residual: np.ndarray) -> np.ndarray:
    """Sensor output increments (n, 3); flicker, walk and quantization state updated in place.

    ``flicker_normals`` (n, K, 3), ``walk_normals`` and ``white_normals`` (n, 3) may have no rows
    when the process is off.
    """
    n = true.shape[0]
    processes = flicker_decay.shape[0]
    out = np.empty((n, 3))
    for i in range(n):
        for j in range(3):
            bias = constant_bias[j]
            if flicker_normals.shape[0]:
                total = 0.0
                for p in range(processes):
                    x = flicker_decay[p] * flicker_state[p, j] + flicker_drive[p, j] * flicker_normals[i, p, j]
                    flicker_state[p, j] = x
                    total += x
                bias += total
            if walk_normals.shape[0]:
                walk_value[j] += walk_step[j] * walk_normals[i, j]
                bias += walk_value[j]
            value = (true[i, 0] * gain_t[0, j] + true[i, 1] * gain_t[1, j]) + true[i, 2] * gain_t[2, j]
            value += bias * dt
            if use_force:
                value += (force[i, 0] * g_sensitivity_t[0, j] + force[i, 1] * g_sensitivity_t[1, j]) \
                    + force[i, 2] * g_sensitivity_t[2, j]
            if white_normals.shape[0]:
                value += white_step[j] * white_normals[i, j]
            out[i, j] = value
    if quantum > 0.0:
        quantize(out, quantum, residual)
    return out


@njit(cache=True)
def quantize(increments: np.ndarray, quantum: float, residual: np.ndarray) -> None:
    """Whole output counts, the remainder kept for the next sample (in place)."""
    for j in range(3):
        running = 0.0
        previous = 0.0
        cumulative = residual[j]
        counts = 0.0
        for i in range(increments.shape[0]):
            running += increments[i, j]
            cumulative = residual[j] + running
            counts = math.floor(cumulative / quantum)
            increments[i, j] = (counts - previous) * quantum
            previous = counts
        if increments.shape[0]:
            residual[j] = cumulative - counts * quantum
