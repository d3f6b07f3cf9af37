"""High-rate to low-rate: sensor increments summed per attitude-update block.

The attitude is updated once a block (0.1 s by default) from a rotation vector that
includes the coning correction, and the specific force from a velocity increment with the
rotation and sculling corrections (Savage's two-speed structure), so that turning through
large angles during a block costs no accuracy. All blocks of a chunk are computed at once.
This numpy form is the reference loop's (bench/gyrocompass/reference.py); the unit runs the
compiled one, ``bench.gyrocompass.kernel.block_increments``, checked against it term by term.
"""

from __future__ import annotations

import numpy as np


def block_increments(dtheta: np.ndarray, dv: np.ndarray, per_block: int) -> tuple[np.ndarray, np.ndarray]:
    """Rotation vectors (m, 3) and velocity increments (m, 3, in the body frame at block start).

    ``dtheta`` and ``dv`` are (m * per_block, 3) sample increments (rad, m/s).
    """
    m = len(dtheta) // per_block
    if m * per_block != len(dtheta):
        raise ValueError(f"{len(dtheta)} samples are not a whole number of {per_block}-sample blocks")
    dth = dtheta.reshape(m, per_block, 3)
    dvs = dv.reshape(m, per_block, 3)
    alpha = np.cumsum(dth, axis=1)
    velocity = np.cumsum(dvs, axis=1)
    alpha_prev = alpha - dth
    velocity_prev = velocity - dvs
    coning = 0.5 * np.cross(alpha_prev, dth).sum(axis=1)
    alpha_m = alpha[:, -1]
    velocity_m = velocity[:, -1]
    rotation = 0.5 * np.cross(alpha_m, velocity_m)
    sculling = 0.5 * (np.cross(alpha_prev, dvs) + np.cross(velocity_prev, dth)).sum(axis=1)
    return alpha_m + coning, velocity_m + rotation + sculling
