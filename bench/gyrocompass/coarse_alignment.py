"""Stage 1: the trigonometric alignment from averaged sensor signals on a base at rest.

Averaged specific force gives the vertical; the averaged angular rate, with its vertical part
removed, points north; their angle gives the latitude. Written as a direction-cosine (TRIAD)
construction, it is the paper's trigonometric solution and holds at any attitude, pitch +-90 deg
included, where the Euler-angle form of the same formulas divides by zero.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from bench.physics.attitude import Quaternion


@dataclass(frozen=True)
class CoarseSolution:
    attitude: Quaternion
    """q_nb, body to the estimated geographic (NED) frame."""
    latitude: float
    """rad, from the angle between the Earth rate and the vertical."""
    gravity: float
    """|f|, m/s^2: the unit's own gravity, which sets its Schuler frequency."""
    earth_rate: float
    """|omega|, rad/s."""


def solve(mean_rate: np.ndarray, mean_force: np.ndarray) -> CoarseSolution:
    """Attitude, latitude and gravity from the mean angular rate (rad/s) and specific force (m/s^2), body axes."""
    gravity = float(np.linalg.norm(mean_force))
    up = mean_force / gravity  # specific force at rest points up
    vertical_rate = float(mean_rate @ up)
    horizontal = mean_rate - vertical_rate * up
    horizontal_rate = float(np.linalg.norm(horizontal))
    north = horizontal / horizontal_rate
    down = -up
    east = np.cross(down, north)
    c_nb = np.vstack([north, east, down])  # rows: the NED axes in body coordinates
    x, y, z, w = Rotation.from_matrix(c_nb).as_quat()
    return CoarseSolution(
        attitude=(float(w), float(x), float(y), float(z)),
        latitude=math.atan2(vertical_rate, horizontal_rate),
        gravity=gravity,
        earth_rate=float(np.linalg.norm(mean_rate)),
    )
