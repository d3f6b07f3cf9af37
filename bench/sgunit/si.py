"""Calibration coefficients between protocol units (deg/h, micro-g, ppm, mrad) and SI (rad/s, m/s^2, 1, rad).

The protocol speaks datasheet units; models and estimators work in SI. Converting in one
place keeps the two from drifting apart.
"""

from __future__ import annotations

import numpy as np

from bench.physics.earth import DEG_PER_HOUR, MICRO_G
from bench.sgunit.messages import TriadCalibration

BIAS_UNIT = {"gyro": DEG_PER_HOUR, "accel": MICRO_G}
"""SI value of one protocol bias unit per sensor kind."""


def triad_to_si(triad: TriadCalibration, sensor: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(bias, scale factor, misalignment) in SI: bias rad/s or m/s^2, S dimensionless, M rad (3x3)."""
    return (np.asarray(triad.bias) * BIAS_UNIT[sensor], np.asarray(triad.scale_ppm) * 1e-6,
            np.asarray(triad.misalignment_mrad) * 1e-3)


def triad_from_si(bias: np.ndarray, scale_factor: np.ndarray, misalignment: np.ndarray,
                  sensor: str) -> TriadCalibration:
    b = np.asarray(bias, dtype=float) / BIAS_UNIT[sensor]
    s = np.asarray(scale_factor, dtype=float) * 1e6
    m = np.asarray(misalignment, dtype=float) * 1e3
    np.fill_diagonal(m, 0.0)  # the diagonal belongs to the scale factors
    return TriadCalibration((b[0], b[1], b[2]), (s[0], s[1], s[2]),
                            tuple(tuple(float(v) for v in row) for row in m))  # type: ignore[arg-type]
