"""Circular statistics of headings (degrees): means, deviations, spreads and sigmas that hold across 0/360°.

A heading is an angle: the arithmetic mean of 359.9° and 0.1° is 180°, its circular mean 0°. Every
statistic of headings goes through here: the mean is the direction of the mean unit vector, the
deviations are wrapped to (−180°, 180°] about it, and σ and the spread are those of the deviations
(for a spread well below 180° they equal the linear statistics of an unwrapped series).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def wrap180(angle_deg: np.ndarray | float) -> np.ndarray | float:
    """An angle (or angles) in (−180°, 180°]."""
    return 180.0 - np.mod(180.0 - np.asarray(angle_deg, dtype=float), 360.0)


@dataclass(frozen=True)
class HeadingStatistics:
    mean_deg: float
    """Circular mean, in [0°, 360°)."""
    deviations_deg: tuple[float, ...]
    """Each heading minus the mean, wrapped to (−180°, 180°]."""
    sigma_deg: float
    """Sample standard deviation of the deviations (n − 1)."""
    spread_deg: float
    """Largest minus smallest deviation."""
    resultant_length: float
    """Mean resultant length R in [0, 1]: 1 when every heading is the same, near 0 when they are spread round."""

    @property
    def circular_sigma_deg(self) -> float:
        """The circular standard deviation √(−2 ln R) (Mardia), degrees."""
        return math.degrees(math.sqrt(-2.0 * math.log(self.resultant_length))) if self.resultant_length < 1 else 0.0


def heading_statistics(headings_deg: list[float] | np.ndarray) -> HeadingStatistics:
    """The circular mean of ``headings_deg`` and the spread of the headings about it."""
    angles = np.radians(np.asarray(headings_deg, dtype=float))
    if angles.size == 0:
        raise ValueError("no headings")
    s, c = float(np.mean(np.sin(angles))), float(np.mean(np.cos(angles)))
    length = math.hypot(s, c)
    if length < 1e-9:
        raise ValueError("the headings have no circular mean (they are spread evenly round the circle)")
    mean = math.degrees(math.atan2(s, c)) % 360.0
    mean = 0.0 if mean >= 360.0 else mean  # -1e-15 % 360 is 360.0
    deviations = wrap180(np.degrees(angles) - mean)
    sigma = float(np.std(deviations, ddof=1)) if deviations.size > 1 else 0.0
    return HeadingStatistics(mean, tuple(float(d) for d in deviations), sigma, float(np.ptp(deviations)),
                             min(length, 1.0))
