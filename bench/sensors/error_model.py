"""The error parameters of one sensor triad, in SI units (rad, s, m).

One dataclass serves gyros and accelerometers: for gyros the "signal" is angular rate
(rad/s), for accelerometers specific force (m/s^2). The model is the IEEE one,

    measured = (I + S + M) true + b_fixed + b_turn_on + b_instability(t) + b_rrw(t) + G f + white noise

with S diagonal (scale-factor errors) and M off-diagonal (misalignments).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def zero_vector() -> np.ndarray:
    """Default factory of a 3-vector of errors."""
    return np.zeros(3)


def zero_matrix() -> np.ndarray:
    """Default factory of a 3 x 3 error matrix."""
    return np.zeros((3, 3))


@dataclass(frozen=True)
class TriadErrors:
    """Error parameters of three orthogonal sensors along the body axes."""

    bias: np.ndarray = field(default_factory=zero_vector)
    """Fixed bias, signal units."""
    bias_repeatability: np.ndarray = field(default_factory=zero_vector)
    """1-sigma of the turn-on to turn-on bias, drawn anew at each power-on."""
    bias_instability: np.ndarray = field(default_factory=zero_vector)
    """Flicker floor B (the Allan minimum is 0.664 B), signal units."""
    bias_instability_band: tuple[float, float] = (1.0, 10000.0)
    """Correlation times (s) between which the flicker floor is emulated."""
    white_noise: np.ndarray = field(default_factory=zero_vector)
    """Angle / velocity random walk density, signal units * sqrt(s)."""
    rate_random_walk: np.ndarray = field(default_factory=zero_vector)
    """Random walk of the bias, signal units / sqrt(s)."""
    scale_factor: np.ndarray = field(default_factory=zero_vector)
    """Scale-factor errors (dimensionless), the diagonal of S."""
    misalignment: np.ndarray = field(default_factory=zero_matrix)
    """Off-diagonal misalignment matrix M (rad)."""
    g_sensitivity: np.ndarray = field(default_factory=zero_matrix)
    """Signal per unit of specific force (gyros: rad/s per m/s^2); zero for accelerometers."""
    quantization: float = 0.0
    """Size of one output increment (rad or m/s); 0 means no quantization."""

    @property
    def gain(self) -> np.ndarray:
        """The matrix I + S + M."""
        return np.eye(3) + np.diag(self.scale_factor) + self.misalignment
