"""Quaternions and ZYX Euler angles for the hot path of the unit's computer.

Quaternions are Hamilton, scalar first ``(w, x, y, z)``, and rotate a vector from the
frame named second to the frame named first: ``q_nb`` takes body (FRD) vectors to NED.
They are plain float tuples because the gyrocompass updates one every 0.1 s of unit time
and scipy's ``Rotation`` costs ~25 us a call there; the tests check every function here
against ``scipy.spatial.transform.Rotation``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

Quaternion = tuple[float, float, float, float]

IDENTITY: Quaternion = (1.0, 0.0, 0.0, 0.0)

GIMBAL_LOCK_COS_PITCH = 1e-3
"""Below this |cos(pitch)| (|pitch| > 89.94 deg) heading and roll are not separable."""


class Euler(NamedTuple):
    """ZYX Euler angles, rad: heading in [0, 2 pi), pitch in [-pi/2, pi/2], roll in (-pi, pi]."""

    heading: float
    pitch: float
    roll: float
    gimbal_lock: bool


def multiply(a: Quaternion, b: Quaternion) -> Quaternion:
    """Hamilton product ``a * b`` (apply ``b`` first, then ``a``)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def conjugate(q: Quaternion) -> Quaternion:
    return (q[0], -q[1], -q[2], -q[3])


def from_rotation_vector(x: float, y: float, z: float) -> Quaternion:
    """Exact exponential map of a rotation vector (rad); a Taylor series near zero keeps precision."""
    angle_sq = x * x + y * y + z * z
    if angle_sq < 1e-12:
        half_sinc = 0.5 - angle_sq / 48.0
        return (1.0 - angle_sq / 8.0, x * half_sinc, y * half_sinc, z * half_sinc)
    angle = math.sqrt(angle_sq)
    s = math.sin(0.5 * angle) / angle
    return (math.cos(0.5 * angle), x * s, y * s, z * s)


def about_down(angle: float) -> Quaternion:
    """Rotation by ``angle`` about the z (down) axis: positive turns north towards east."""
    return (math.cos(0.5 * angle), 0.0, 0.0, math.sin(0.5 * angle))


def rotate(q: Quaternion, v: tuple[float, float, float]) -> tuple[float, float, float]:
    """``q`` applied to vector ``v`` (from the second frame to the first)."""
    w, x, y, z = q
    vx, vy, vz = v
    # v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return (
        vx + w * tx + (y * tz - z * ty),
        vy + w * ty + (z * tx - x * tz),
        vz + w * tz + (x * ty - y * tx),
    )


def norm(q: Quaternion) -> float:
    return math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])


def to_euler(q: Quaternion) -> Euler:
    """ZYX Euler angles of ``q_nb``; near pitch +-90 deg roll is set to 0 and flagged, never NaN."""
    w, x, y, z = q
    c11 = 1.0 - 2.0 * (y * y + z * z)
    c21 = 2.0 * (x * y + w * z)
    c31 = 2.0 * (x * z - w * y)
    c32 = 2.0 * (y * z + w * x)
    c33 = 1.0 - 2.0 * (x * x + y * y)
    cos_pitch = math.hypot(c32, c33)
    pitch = math.atan2(-c31, cos_pitch)
    if cos_pitch < GIMBAL_LOCK_COS_PITCH:
        c12 = 2.0 * (x * y - w * z)
        c22 = 1.0 - 2.0 * (x * x + z * z)
        return Euler(wrap_2pi(math.atan2(-c12, c22)), pitch, 0.0, True)
    return Euler(wrap_2pi(math.atan2(c21, c11)), pitch, math.atan2(c32, c33), False)


def from_euler(heading: float, pitch: float, roll: float) -> Quaternion:
    """``q_nb`` of ZYX Euler angles (rad)."""
    ch, sh = math.cos(0.5 * heading), math.sin(0.5 * heading)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    return (
        ch * cp * cr + sh * sp * sr,
        ch * cp * sr - sh * sp * cr,
        ch * sp * cr + sh * cp * sr,
        sh * cp * cr - ch * sp * sr,
    )


def wrap_2pi(angle: float) -> float:
    """Angle in [0, 2 pi)."""
    wrapped = math.fmod(angle, 2.0 * math.pi)
    if wrapped < 0.0:
        wrapped += 2.0 * math.pi
    return 0.0 if wrapped >= 2.0 * math.pi else wrapped


def wrap_pi(angle: float) -> float:
    """Angle in (-pi, pi], for differences of headings."""
    wrapped = math.remainder(angle, 2.0 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped
