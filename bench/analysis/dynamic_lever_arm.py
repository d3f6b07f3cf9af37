"""The horizontal acceleration the table's motion imposed on a unit mounted off its centre of rotation.

ISO 22090-1 asks for the dynamic test with horizontal accelerations up to 0.22 m/s²; on a turntable they come
from the mount's lever arm (``[mount] lever_arm_m``). The unit's position relative to the base is
``p_n = C_np r`` (the table's samples, the installation the bench knows); its acceleration the second
derivative, taken by a Savitzky–Golay filter (``scipy.signal.savgol_filter``, quintic over ``WINDOW_S``) on
a uniform grid: a plain second difference at a 10-ms SYNC would turn the encoders' 0.3″ noise into some
0.04 m/s² at a metre (below 1e-4 m/s² filtered, at 10 ms or at a campaign's 0.2-s samples), while the
filter leaves a 6-s oscillation's acceleration within 0.05 %. It is the motion's acceleration below about
1 Hz: the servos' jitter about the set-points (the simulated table's reaches 0.1 m/s² at 1 ms) is above it.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import savgol_filter
from scipy.spatial.transform import Rotation

from bench.station import Station

WINDOW_S = 1.4
"""Length of the filter's window, s."""
ORDER = 5
"""Degree of the filter's polynomial."""
MIN_WINDOW = 7
"""Fewest samples in the window (the track's nodes, the set-points, every 50 ms on the default station)."""


def horizontal_acceleration(station: Station, times: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """(N, 2) north and east acceleration, m/s², of the unit's lever-arm point at the table's ``times``
    (``angles`` (N, 3) outer, middle, inner, rad); zeros for a unit at the centre of rotation."""
    r = station.mount.lever_arm
    if not np.any(r):
        return np.zeros((len(times), 2))
    step = float(np.median(np.diff(times)))
    grid = np.arange(times[0], times[-1] + 0.5 * step, step)
    on_grid = np.column_stack([np.interp(grid, times, angles[:, k]) for k in range(3)])
    position = (Rotation.from_euler("ZYX", station.installation.euler) * Rotation.from_euler("ZYX", on_grid)).apply(r)
    window = max(2 * int(WINDOW_S / step / 2) + 1, MIN_WINDOW)
    if len(grid) < window:
        raise ValueError(f"the table's record ({times[-1] - times[0]:.1f} s) is too short for its acceleration")
    acceleration = savgol_filter(position[:, :2], window, ORDER, deriv=2, delta=step, axis=0)
    return np.column_stack([np.interp(times, grid, acceleration[:, k]) for k in range(2)])


def peak_horizontal_acceleration(station: Station, times: np.ndarray, angles: np.ndarray) -> float:
    """Largest magnitude of :func:`horizontal_acceleration`, m/s²."""
    return float(np.hypot(*horizontal_acceleration(station, times, angles).T).max())
