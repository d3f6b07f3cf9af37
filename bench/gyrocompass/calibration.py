"""The calibration coefficients a unit stores and applies to its raw sensor data."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from bench.sensors.error_model import zero_matrix, zero_vector

MAX_CONDITION = 10.0
"""Largest condition number of I + S + M accepted. A real triad's S and M are parts per thousand
(condition about 1.00x); a gain near singular is a wrong coefficient file, and its inverse would
amplify the sensors' noise and every rounding error of the correction."""


def check_gain(gain: np.ndarray, what: str) -> None:
    """Raise ValueError unless ``gain`` (I + S + M) is finite and well conditioned."""
    if not np.all(np.isfinite(gain)):
        raise ValueError(f"{what}: calibration coefficients must be finite")
    condition = np.linalg.cond(gain)
    if not condition <= MAX_CONDITION:  # also catches inf/nan for an exactly singular gain
        raise ValueError(f"{what}: I + S + M is singular or ill-conditioned (condition number {condition:.3g}, "
                         f"at most {MAX_CONDITION:g} accepted)")


@dataclass(frozen=True)
class SiTriadCalibration:
    """Estimated errors of a triad in the model raw = (I + S + M) true + b (SI units)."""

    bias: np.ndarray = field(default_factory=zero_vector)
    scale_factor: np.ndarray = field(default_factory=zero_vector)
    misalignment: np.ndarray = field(default_factory=zero_matrix)

    @property
    def gain(self) -> np.ndarray:
        """I + S + M."""
        return np.eye(3) + np.diag(self.scale_factor) + self.misalignment

    def check(self, what: str = "triad") -> None:
        """Raise ValueError for a non-finite bias, a non-zero misalignment diagonal, or a singular or
        ill-conditioned I + S + M (the correction inverts it)."""
        if not np.all(np.isfinite(self.bias)):
            raise ValueError(f"{what}: calibration coefficients must be finite")
        if np.any(np.diag(self.misalignment) != 0.0):
            raise ValueError(f"{what}: misalignment diagonal must be zero (scale factors carry the diagonal)")
        check_gain(self.gain, what)

    def correct(self, raw_increments: np.ndarray, dt: float) -> np.ndarray:
        """true = (I + S + M)^-1 (raw - b dt), per sample row."""
        return np.linalg.solve(self.gain, (raw_increments - self.bias * dt).T).T

    @property
    def is_identity(self) -> bool:
        return not (np.any(self.bias) or np.any(self.scale_factor) or np.any(self.misalignment))


@dataclass(frozen=True)
class SiCalibration:
    gyro: SiTriadCalibration = field(default_factory=SiTriadCalibration)
    accel: SiTriadCalibration = field(default_factory=SiTriadCalibration)
    version: int = 0

    def check(self) -> None:
        """Raise ValueError unless both triads' coefficients can be applied (see SiTriadCalibration.check)."""
        self.gyro.check("gyro")
        self.accel.check("accel")
