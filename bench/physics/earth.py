"""Earth rate, gravity and the Schuler frequency: the static-base physics every model shares.

Navigation frame NED (x north, y east, z down). Angles in radians inside the code.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

EARTH_RATE = 7.2921150e-5
"""Earth's sidereal rotation rate U, rad/s (WGS-84)."""

STANDARD_GRAVITY = 9.80665
"""Standard gravity, m/s^2; a station's local value overrides it."""

EARTH_RADIUS = 6.371e6
"""Mean Earth radius used for Schuler tuning, m."""

DEG_PER_HOUR = math.radians(1.0) / 3600.0
"""One degree per hour in rad/s."""

MICRO_G = 1e-6 * STANDARD_GRAVITY
"""One micro-g in m/s^2 (referred to standard gravity, as datasheets state it)."""


@dataclass(frozen=True)
class Site:
    """Where a station stands: latitude (rad) and local gravity (m/s^2)."""

    latitude: float
    gravity: float = STANDARD_GRAVITY


def earth_rate_ned(latitude: float) -> np.ndarray:
    """Earth rate resolved in NED at ``latitude`` (rad): [U cos phi, 0, -U sin phi]."""
    return EARTH_RATE * np.array([math.cos(latitude), 0.0, -math.sin(latitude)])


def specific_force_ned(gravity: float = STANDARD_GRAVITY) -> np.ndarray:
    """Specific force sensed at rest in NED: the reaction to gravity, pointing up."""
    return np.array([0.0, 0.0, -gravity])


def schuler_frequency(gravity: float = STANDARD_GRAVITY, radius: float = EARTH_RADIUS) -> float:
    """Undamped Schuler angular frequency sqrt(g/R), rad/s (period about 84.4 min)."""
    return math.sqrt(gravity / radius)
