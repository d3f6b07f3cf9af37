"""The sensor triad's per-sample arithmetic compiled with numba: errors, noise and quantization.

A chunk of samples costs one call instead of some twenty numpy calls (whose fixed cost, not
their arithmetic, bounded the simulated unit at the station's 10-sample steps). The random
numbers are drawn in the loop (:mod:`bench.sensors.normals`), numpy's own draws from the same
generators in the same order as the reference (:mod:`bench.sensors.reference`); the flicker bank is filtered by its recursion
x_k = a x_(k-1) + w_k at each process's updates (:func:`bench.sensors.noise.flicker_holds`), which the reference
evaluates in closed form.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from bench.sensors import normals


@njit(cache=True, nogil=True)
def measure(true: np.ndarray, force: np.ndarray, gain_t: np.ndarray, g_sensitivity_t: np.ndarray,
            use_force: bool, constant_bias: np.ndarray, dt: float,
            flicker: bool, flicker_decay: np.ndarray, flicker_drive: np.ndarray, flicker_state: np.ndarray,
            flicker_hold: np.ndarray, first: int, flicker_rng: np.ndarray,
            walk: bool, walk_step: np.ndarray, walk_value: np.ndarray, walk_rng: np.ndarray,
            white: bool, white_step: np.ndarray, white_rng: np.ndarray, quantum: float, residual: np.ndarray) -> np.ndarray:
    """Sensor output increments (n, 3); flicker, walk and quantization state updated in place.

    ``flicker_rng``, ``walk_rng`` and ``white_rng`` are the :func:`normals.pointers` of each
    process's generator; a process that is off (``flicker``, ``walk``, ``white`` false) draws
    nothing. Flicker process p is updated at the samples whose index since power-on (``first`` is
    the chunk's first) is a multiple of ``flicker_hold[p]``, and held in between (its decay and drive
    are those of its hold). The draws are taken sample by sample, process by process, axis by axis.
    """
    n = true.shape[0]
    processes = flicker_decay.shape[0]
    flicker_bits = normals.bit_generator(flicker_rng)
    walk_bits = normals.bit_generator(walk_rng)
    white_bits = normals.bit_generator(white_rng)
    out = np.empty((n, 3))
    bias = np.empty(3)
    total = np.empty(3)
    for i in range(n):
        for j in range(3):
            bias[j] = constant_bias[j]
        if flicker:
            total[:] = 0.0
            for p in range(processes):
                if (first + i) % flicker_hold[p] == 0:
                    for j in range(3):
                        flicker_state[p, j] = flicker_decay[p] * flicker_state[p, j] \
                            + flicker_drive[p, j] * normals.standard_normal(flicker_bits)
                for j in range(3):
                    total[j] += flicker_state[p, j]
            for j in range(3):
                bias[j] += total[j]
        if walk:
            for j in range(3):
                walk_value[j] += walk_step[j] * normals.standard_normal(walk_bits)
                bias[j] += walk_value[j]
        for j in range(3):
            value = (true[i, 0] * gain_t[0, j] + true[i, 1] * gain_t[1, j]) + true[i, 2] * gain_t[2, j]
            value += bias[j] * dt
            if use_force:
                value += (force[i, 0] * g_sensitivity_t[0, j] + force[i, 1] * g_sensitivity_t[1, j]) \
                    + force[i, 2] * g_sensitivity_t[2, j]
            if white:
                value += white_step[j] * normals.standard_normal(white_bits)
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
