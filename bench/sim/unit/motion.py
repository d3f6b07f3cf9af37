"""True motion of the unit's body relative to NED, and the ideal sensor increments it implies.

A motion answers ``body_to_ned(times)`` and ``increments(site, t0, n, dt)``: what perfect gyros
and accelerometers would output over each sample period, Earth rate and gravity included.
:func:`increments_from_attitudes` serves any motion (the turntable's among them): the inertial
rotation between two samples is C_bn(t0) . R(omega_ie dt) . C_nb(t1), so whatever shape the
motion has, it is sensed exactly. The per-sample quaternion algebra is compiled (numba): scipy's
``Rotation`` costs some 10 us a call, which at the station's 10-sample steps was most of a
turning unit's time; the formulas are scipy's own (composition, rotation vector), so the
increments agree with it to rounding.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Protocol

import numpy as np
from numba import njit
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
    _constants: tuple = field(init=False, repr=False, compare=False)
    """The start attitude's quaternion and the unit axis: computed once, not every step."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "_constants", (self.attitude.as_quat(), self.axis / np.linalg.norm(self.axis)))

    def body_to_ned(self, times: np.ndarray) -> Rotation:
        angle = np.clip(np.asarray(times) - self.start, 0.0, None) * self.rate
        unit_axis = self.axis / np.linalg.norm(self.axis)
        return self.attitude * Rotation.from_rotvec(angle[:, None] * unit_axis[None, :])

    def increments(self, site: Site, t0: float, n: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
        start, unit_axis = self._constants
        return _tumble_increments(start, unit_axis, self.rate, self.start, t0, n, dt, *_site_constants(site, dt))


def increments_from_attitudes(c_nb: Rotation, site: Site, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Ideal increments (n, 3) between n + 1 body-to-NED attitudes sampled every ``dt``."""
    return increments_from_quaternions(c_nb.as_quat(), site, dt)


def increments_from_quaternions(q_nb: np.ndarray, site: Site, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """As :func:`increments_from_attitudes`, from body-to-NED quaternions (n + 1, 4), scalar last as scipy's."""
    return _increments(np.ascontiguousarray(q_nb, dtype=float), *_site_constants(site, dt), dt)


@lru_cache(maxsize=64)
def _site_constants(site: Site, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The Earth's turn over one sample (a quaternion) and the specific force at rest in NED (read-only)."""
    constants = Rotation.from_rotvec(earth_rate_ned(site.latitude) * dt).as_quat(), specific_force_ned(site.gravity)
    for array in constants:
        array.flags.writeable = False
    return constants


@njit(cache=True)
def _compose(p, q):
    """scipy's quaternion product p * q, scalar last (tuples: no allocation per sample)."""
    px, py, pz, pw = p
    qx, qy, qz, qw = q
    return (pw * qx + qw * px + (py * qz - pz * qy),
            pw * qy + qw * py + (pz * qx - px * qz),
            pw * qz + qw * pz + (px * qy - py * qx),
            pw * qw - (px * qx + py * qy + pz * qz))


@njit(cache=True, nogil=True)
def _increments(q_nb, earth, force_ned, dt):
    n = q_nb.shape[0] - 1
    dtheta = np.empty((n, 3))
    force = np.empty((n + 1, 3))
    earth_q = (earth[0], earth[1], earth[2], earth[3])
    for i in range(n + 1):
        x, y, z, w = -q_nb[i, 0], -q_nb[i, 1], -q_nb[i, 2], q_nb[i, 3]  # c_bn
        vx, vy, vz = force_ned[0], force_ned[1], force_ned[2]
        tx, ty, tz = 2.0 * (y * vz - z * vy), 2.0 * (z * vx - x * vz), 2.0 * (x * vy - y * vx)
        force[i, 0] = vx + w * tx + (y * tz - z * ty)
        force[i, 1] = vy + w * ty + (z * tx - x * tz)
        force[i, 2] = vz + w * tz + (x * ty - y * tx)
        if i < n:
            rx, ry, rz, rw = _compose(_compose((x, y, z, w), earth_q),
                                      (q_nb[i + 1, 0], q_nb[i + 1, 1], q_nb[i + 1, 2], q_nb[i + 1, 3]))
            if rw < 0.0:
                rx, ry, rz, rw = -rx, -ry, -rz, -rw
            angle = 2.0 * np.arctan2(np.sqrt(rx * rx + ry * ry + rz * rz), rw)
            if angle <= 1e-3:
                angle2 = angle * angle
                scale = 2.0 + angle2 / 12.0 + 7.0 * angle2 * angle2 / 2880.0
            else:
                scale = angle / np.sin(angle / 2.0)
            dtheta[i, 0], dtheta[i, 1], dtheta[i, 2] = scale * rx, scale * ry, scale * rz
    dv = np.empty((n, 3))
    for i in range(n):
        for j in range(3):
            dv[i, j] = 0.5 * (force[i, j] + force[i + 1, j]) * dt
    return dtheta, dv


@njit(cache=True)
def _tumble_quaternions(start, unit_axis, rate, begin, times):
    """attitude * R(rate (t - begin)+ about the axis), scalar last, with scipy's rotation-vector formula."""
    out = np.empty((len(times), 4))
    s = (start[0], start[1], start[2], start[3])
    for i in range(len(times)):
        angle = max(times[i] - begin, 0.0) * rate
        rv = angle * unit_axis
        norm = np.sqrt(rv[0] * rv[0] + rv[1] * rv[1] + rv[2] * rv[2])
        if norm <= 1e-3:
            norm2 = norm * norm
            scale = 0.5 - norm2 / 48.0 + norm2 * norm2 / 3840.0
        else:
            scale = np.sin(norm / 2.0) / norm
        out[i] = _compose(s, (scale * rv[0], scale * rv[1], scale * rv[2], np.cos(norm / 2.0)))
    return out


@njit(cache=True, nogil=True)
def _tumble_increments(start, unit_axis, rate, begin, t0, n, dt, earth, force_ned):
    """A tumble's increments of the ``n`` samples after ``t0`` in one call (the two kernels above, in turn)."""
    times = t0 + dt * np.arange(n + 1)
    return _increments(_tumble_quaternions(start, unit_axis, rate, begin, times), earth, force_ned, dt)
