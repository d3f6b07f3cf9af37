"""The calibration coefficients a unit stores and applies to its raw sensor data."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from bench.sensors.error_model import zero_matrix, zero_vector


@dataclass(frozen=True)
class TriadCalibration:
    """Estimated errors of a triad in the model raw = (I + S + M) true + b (SI units)."""

    bias: np.ndarray = field(default_factory=zero_vector)
    scale_factor: np.ndarray = field(default_factory=zero_vector)
    misalignment: np.ndarray = field(default_factory=zero_matrix)

    def correct(self, raw_increments: np.ndarray, dt: float) -> np.ndarray:
        """true = (I + S + M)^-1 (raw - b dt), per sample row."""
        gain = np.eye(3) + np.diag(self.scale_factor) + self.misalignment
        return np.linalg.solve(gain, (raw_increments - self.bias * dt).T).T

    @property
    def is_identity(self) -> bool:
        return not (np.any(self.bias) or np.any(self.scale_factor) or np.any(self.misalignment))


@dataclass(frozen=True)
class Calibration:
    gyro: TriadCalibration = field(default_factory=TriadCalibration)
    accel: TriadCalibration = field(default_factory=TriadCalibration)
    version: int = 0
