"""What a unit off the table's centre of rotation senses beyond gravity and the Earth's rate: the lever arm.

A point fixed on the inner platform at ``r`` (platform axes, from where the three axes cross) moves with
velocity ``v_n = C_np (ω_p × r)`` relative to the table's base, ``ω_p`` the platform's rate (platform axes).
Its accelerometers integrate that velocity's change over each sample, in body axes at the sample's middle:
``Δv_b = C_bn(t + dt/2) (v_n(t + dt) − v_n(t))``. The velocity is taken from the table's exact step rates and
differenced (not from ω̇, which the table does not keep), so a test can check it against the closed form
``ω̇ × r + ω × (ω × r)`` independently. The Earth's rate acting on the lever arm (Coriolis and centripetal,
below 1e-5 m/s² at a metre) is left out.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from bench.sim.table import SimulatedTable


def lever_arm_increments(table: "SimulatedTable", t0: float, n: int, dt: float) -> np.ndarray | None:
    """(n, 3) velocity increments, m/s, body axes, of the ``n`` samples after ``t0`` from the station's mount lever
    arm; None when the unit sits at the centre of rotation (nothing to add)."""
    r = table.station.mount.lever_arm
    if not np.any(r):
        return None
    edges = t0 + dt * np.arange(n + 1)
    velocity = table.platform_to_ned(edges).apply(np.cross(table.platform_rate(edges), r))
    body_to_ned = table.platform_to_ned(edges[:-1] + 0.5 * dt) * table.mount
    return body_to_ned.inv().apply(np.diff(velocity, axis=0))


def with_lever_arm(table: "SimulatedTable", increments: tuple[np.ndarray, np.ndarray], t0: float,
                   dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The ideal (gyro, accelerometer) increments of a motion with the lever arm's velocity increments added."""
    dtheta, dv = increments
    extra = lever_arm_increments(table, t0, len(dv), dt)
    return (dtheta, dv) if extra is None else (dtheta, dv + extra)
