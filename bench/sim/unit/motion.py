"""True motion of the unit's body relative to NED, and the ideal sensor increments it implies.

A motion answers ``body_to_ned(times)`` and ``increments(site, t0, n, dt)``: what perfect gyros
and accelerometers would output over each sample period, Earth rate and gravity included.
:func:`increments_from_attitudes` serves any motion (the turntable's among them): the inertial
rotation between two samples is C_bn(t0) . R(omega_ie dt) . C_nb(t1), so whatever shape the
motion has, it is sensed exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from scipy.spatial.transform import Rotation

from bench.physics.earth import Site, earth_rate_ned, specific_force_ned


class Motion(Protocol):
    def body_to_ned(self, times: np.ndarray) -> Rotation: ...

    def increments(self, site: "Site", t0: float, n: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Ideal gyro (rad) and accelerometer (m/s) increments (n, 3) of the samples after t0."""
        ...


@dataclass(frozen=True)
class Static:
    """At rest at one attitude."""

    attitude: Rotation
    _blocks: dict = field(default_factory=dict, init=False, repr=False, compare=False)
    """(site, dt, n) -> the increments of n samples: the same every step, so computed once (read-only)."""

    def body_to_ned(self, times: np.ndarray) -> Rotation:
        return Rotation.concatenate([self.attitude] * len(times))

    def increments(self, site: Site, t0: float, n: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
        key = (site, dt, n)
        if key not in self._blocks:
            c_bn = self.attitude.inv()
            rate = c_bn.apply(earth_rate_ned(site.latitude))
            force = c_bn.apply(specific_force_ned(site.gravity))
            blocks = np.tile(rate * dt, (n, 1)), np.tile(force * dt, (n, 1))
            for block in blocks:
                block.flags.writeable = False
            self._blocks[key] = blocks
        return self._blocks[key]


@dataclass(frozen=True)
class Tumbling:
    """At rest until ``start``, then turning at ``rate`` (rad/s) about a fixed body axis."""

    attitude: Rotation
    axis: np.ndarray
    rate: float
    start: float

    def body_to_ned(self, times: np.ndarray) -> Rotation:
        angle = np.clip(np.asarray(times) - self.start, 0.0, None) * self.rate
        unit_axis = self.axis / np.linalg.norm(self.axis)
        return self.attitude * Rotation.from_rotvec(angle[:, None] * unit_axis[None, :])

    def increments(self, site: Site, t0: float, n: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
        return increments_from_attitudes(self.body_to_ned(t0 + dt * np.arange(n + 1)), site, dt)


def increments_from_attitudes(c_nb: Rotation, site: Site, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Ideal increments (n, 3) between n + 1 body-to-NED attitudes sampled every ``dt``."""
    earth_turn = Rotation.from_rotvec(earth_rate_ned(site.latitude) * dt)
    c_bn = c_nb.inv()
    dtheta = (c_bn[:-1] * earth_turn * c_nb[1:]).as_rotvec()
    force = c_bn.apply(specific_force_ned(site.gravity))
    return dtheta, 0.5 * (force[:-1] + force[1:]) * dt
