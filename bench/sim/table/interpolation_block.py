"""Interpolated position mode (mode 7) over a block of integration steps, compiled (numba).

While a drive runs a trajectory nothing but the clock changes between two SYNCs: the set-points are in
its FIFO, the controlword stands, the jerk filter is off. Each 1 ms step is then the same few lines of
arithmetic (take the points due, interpolate linearly between them, the servo loop, the monitors), which
in Python cost most of a moving table's time. This kernel runs those lines over the whole block, operation
for operation as :meth:`SimulatedDrive.step` and :class:`ServoAxis` do them, so the results are the
per-step path's own (``tests/turntable/test_interpolation_block.py``). It stops after the step whose
following-error monitor trips: the fault changes what the next step does, which is the per-step path's.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

P, V, CMD, CMD_V, A, WINDOW_SUM, WINDOW, X, XD, E, ED = range(11)
"""The state vector the kernel updates in place: :meth:`ServoAxis.block_state`'s fields."""


@njit(cache=True, nogil=True)
def interpolate_block(times: np.ndarray, dt: float, state: np.ndarray, buffer: np.ndarray, start: float,
                      period: float, taken: int, last: float, steady: int, omega: float, position_window: float,
                      fe_window: float, fe_timeout: float, in_window_since: float, fe_since: float,
                      x_out: np.ndarray, xd_out: np.ndarray) -> tuple:
    """Steps ending at ``times`` (``dt`` each) from ``state`` (a one-sample jerk window); ``buffer``: the FIFO's
    points, ``taken`` of them already taken since ``start``, ``last`` the latest. ``in_window_since`` and
    ``fe_since`` are NaN for None. Writes the platform's x and xd after each step; returns (steps done, points
    taken from the buffer, taken, last, steady, in_window_since, fe_since, following error tripped)."""
    head = 0
    p, v, cmd, cmd_v, a = state[P], state[V], state[CMD], state[CMD_V], state[A]
    window_sum, window, x, xd, e, ed = state[WINDOW_SUM], state[WINDOW], state[X], state[XD], state[E], state[ED]
    tripped = False
    done = 0
    for k in range(len(times)):
        now = times[k]
        # SimulatedDrive._interpolate
        elapsed = now - start
        while head < len(buffer) and elapsed >= (taken + 1) * period - 1e-9:
            last = buffer[head]
            head += 1
            taken += 1
        if head < len(buffer):
            fraction = (elapsed - taken * period) / period
            position = last + (buffer[head] - last) * fraction
        else:
            position = last
        demand_done = head == len(buffer)
        v = (position - p) / dt
        p = position
        if demand_done:
            v = 0.0
        target = position
        # ServoAxis.follow: the jerk filter of one sample, then the loop on the tracking error
        steady = steady + 1 if p == window else 0
        window_sum += p - window
        window = p
        new_cmd = p if steady >= 1 else window_sum  # the window's mean (of one sample), drained to p exactly
        new_cmd_v = (new_cmd - cmd) / dt
        a = (new_cmd_v - cmd_v) / dt
        cmd, cmd_v = new_cmd, new_cmd_v
        ed += (a - 2.0 * omega * ed - omega * omega * e) * dt
        e += ed * dt
        x, xd = cmd - e, cmd_v - ed
        x_out[k], xd_out[k] = x, xd
        done = k + 1
        # SimulatedDrive._monitor
        if demand_done and v == 0.0 and cmd_v == 0.0 and cmd == p and abs(x - target) <= position_window:
            if math.isnan(in_window_since):
                in_window_since = now
        else:
            in_window_since = math.nan
        if fe_window != 0.0 and abs(cmd - x) > fe_window:
            if math.isnan(fe_since):
                fe_since = now
            if now - fe_since > fe_timeout / 1000.0:
                tripped = True
                break
        else:
            fe_since = math.nan
    state[P], state[V], state[CMD], state[CMD_V], state[A] = p, v, cmd, cmd_v, a
    state[WINDOW_SUM], state[WINDOW], state[X], state[XD], state[E], state[ED] = window_sum, window, x, xd, e, ed
    return done, head, taken, last, steady, in_window_since, fe_since, tripped


_compiled = False


def compile_kernel() -> None:
    """Compile (or load from numba's cache) the kernel once per process, as a table is built: compiling in a
    trajectory's first advance would hold the table for seconds, past the drives' supervision of the master."""
    global _compiled
    if not _compiled:
        _compiled = True
        interpolate_block(np.array([1e-3]), 1e-3, np.zeros(ED + 1), np.zeros(1), 0.0, 1e-2, 0, 0.0, 0,
                          1.0, 0.0, 0.0, 0.0, math.nan, math.nan, np.empty(1), np.empty(1))
