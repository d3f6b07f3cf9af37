"""The error parameters of one sensor triad, in SI units (rad, s, m).

One dataclass serves gyros and accelerometers: for gyros the "signal" is angular rate
(rad/s), for accelerometers specific force (m/s^2). The model is the IEEE one,

    measured = (I + S + M) true + b_fixed + b_turn_on + b_instability(t) + b_rrw(t) + G f + white noise

with S diagonal (scale-factor errors) and M off-diagonal (misalignments).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def _zeros3() -> np.ndarray:
    return np.zeros(3)


def _zeros33() -> np.ndarray:
    return np.zeros((3, 3))


@dataclass(frozen=True)
class TriadErrors:
    """Error parameters of three orthogonal sensors along the body axes."""

    bias: np.ndarray = field(default_factory=_zeros3)
    """Fixed bias, signal units."""
    bias_repeatability: np.ndarray = field(default_factory=_zeros3)
    """1-sigma of the turn-on to turn-on bias, drawn anew at each power-on."""
    bias_instability: np.ndarray = field(default_factory=_zeros3)
    """Flicker floor B (the Allan minimum is 0.664 B), signal units."""
    bias_instability_band: tuple[float, float] = (1.0, 10000.0)
    """Correlation times (s) between which the flicker floor is emulated."""
    white_noise: np.ndarray = field(default_factory=_zeros3)
    """Angle / velocity random walk density, signal units * sqrt(s)."""
    rate_random_walk: np.ndarray = field(default_factory=_zeros3)
    """Random walk of the bias, signal units / sqrt(s)."""
    scale_factor: np.ndarray = field(default_factory=_zeros3)
    """Scale-factor errors (dimensionless), the diagonal of S."""
    misalignment: np.ndarray = field(default_factory=_zeros33)
    """Off-diagonal misalignment matrix M (rad)."""
    g_sensitivity: np.ndarray = field(default_factory=_zeros33)
    """Signal per unit of specific force (gyros: rad/s per m/s^2); zero for accelerometers."""
    quantization: float = 0.0
    """Size of one output increment (rad or m/s); 0 means no quantization."""

    @property
    def gain(self) -> np.ndarray:
        """The matrix I + S + M."""
        return np.eye(3) + np.diag(self.scale_factor) + self.misalignment
