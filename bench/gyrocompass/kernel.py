"""The onboard computer's update loop compiled with numba: a whole chunk of updates in one call.

The loop is recursive (each update's state feeds the next), so numpy cannot vectorise it over
time; compiled, it costs about 1 us an update against about 20 us in Python (measured in
``benchmarks/model_speed.py``). Every line follows :mod:`bench.gyrocompass.reference` operation by
operation, in the same order and without fast-math, so the outputs agree with it to rounding
(the benchmark and ``tests/sim/test_kernel.py`` check 1e-9 deg).

The state is one float vector (indices below) and two moving-average ring buffers; the stage-1
solution (scipy) is left to the caller: :func:`run_updates` returns at the update where the
coarse averaging time is reached.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from bench.physics.earth import EARTH_RADIUS, EARTH_RATE

# state vector layout
TIME, STAGE, STATUS = 0, 1, 2
QW, QX, QY, QZ = 3, 4, 5, 6
LATITUDE, VX, VY, IX, IY, AZIMUTH = 7, 8, 9, 10, 11, 12
WX, WY, WZ = 13, 14, 15
K1, K2, K3 = 16, 17, 18
OPERATIONAL_K1, OPERATIONAL_K2, OPERATIONAL_K3 = 19, 20, 21
FINE_END, REF_NORTH, REF_EAST = 22, 23, 24
COARSE_RATE, COARSE_FORCE, COARSE_TIME = 25, 28, 31
DT, MOTION_LIMIT, COARSE_S = 32, 33, 34
STATE_SIZE = 35

# moving-average counters: [count, oldest, since_refresh] per buffer
COUNT, OLDEST, SINCE_REFRESH = 0, 1, 2

# output row layout
OUTPUT_FIELDS = 12
"""time, heading, pitch, roll, q_nb (w, x, y, z), latitude, stage, status, frame azimuth."""

COARSE, FINE, OPERATIONAL = 1, 2, 3
ATTITUDE_VALID, ALIGNED, GIMBAL_LOCK, MOTION_DETECTED = 1, 2, 4, 8
GIMBAL_LOCK_COS_PITCH = 1e-3
TWO_PI = 2.0 * math.pi


@njit(cache=True)
def exact_sum(values: np.ndarray) -> float:
    """The correctly rounded sum of ``values`` (Shewchuk's algorithm, as CPython's math.fsum)."""
    partials = np.empty(128)
    count = 0
    for k in range(len(values)):
        x = values[k]
        i = 0
        for j in range(count):
            y = partials[j]
            if abs(x) < abs(y):
                x, y = y, x
            hi = x + y
            lo = y - (hi - x)
            if lo != 0.0:
                partials[i] = lo
                i += 1
            x = hi
        partials[i] = x
        count = i + 1
    if count == 0:
        return 0.0
    n = count - 1
    hi = partials[n]
    lo = 0.0
    while n > 0:
        x = hi
        n -= 1
        y = partials[n]
        hi = x + y
        yr = hi - x
        lo = y - yr
        if lo != 0.0:
            break
    if n > 0 and ((lo < 0.0 and partials[n - 1] < 0.0) or (lo > 0.0 and partials[n - 1] > 0.0)):
        y = lo * 2.0
        x = hi + y
        yr = x - hi
        if y == yr:
            hi = x
    return hi


@njit(cache=True)
def average_add(buffer: np.ndarray, counters: np.ndarray, sums: np.ndarray, x: float, y: float):
    """Moving average of a 2-vector (reference: ``MovingAverage2.add``); sums refreshed exactly."""
    length = buffer.shape[0]
    if counters[COUNT] == length:
        oldest = counters[OLDEST]
        sums[0] -= buffer[oldest, 0]
        sums[1] -= buffer[oldest, 1]
        buffer[oldest, 0] = x
        buffer[oldest, 1] = y
        counters[OLDEST] = (oldest + 1) % length
    else:
        buffer[counters[COUNT], 0] = x
        buffer[counters[COUNT], 1] = y
        counters[COUNT] += 1
    sums[0] += x
    sums[1] += y
    counters[SINCE_REFRESH] += 1
    n = counters[COUNT]
    if counters[SINCE_REFRESH] >= length:  # bound round-off of the running sums
        sums[0] = exact_sum(buffer[:n, 0])
        sums[1] = exact_sum(buffer[:n, 1])
        counters[SINCE_REFRESH] = 0
    return sums[0] / n, sums[1] / n


@njit(cache=True)
def quaternion_product(aw, ax, ay, az, bw, bx, by, bz):
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


@njit(cache=True)
def rotation_vector_quaternion(x, y, z):
    angle_sq = x * x + y * y + z * z
    if angle_sq < 1e-12:
        half_sinc = 0.5 - angle_sq / 48.0
        return 1.0 - angle_sq / 8.0, x * half_sinc, y * half_sinc, z * half_sinc
    angle = math.sqrt(angle_sq)
    s = math.sin(0.5 * angle) / angle
    return math.cos(0.5 * angle), x * s, y * s, z * s


@njit(cache=True)
def wrap_2pi(angle):
    wrapped = np.fmod(angle, TWO_PI)
    if wrapped < 0.0:
        wrapped += TWO_PI
    return 0.0 if wrapped >= TWO_PI else wrapped


@njit(cache=True)
def write_output(s: np.ndarray, row: np.ndarray) -> None:
    """One output row from the state (reference: ``ReferenceGyrocompass._output``)."""
    status = int(s[STATUS])
    row[0] = s[TIME]
    row[9] = s[STAGE]
    if not status & ATTITUDE_VALID:
        row[1:9] = 0.0
        row[4] = 1.0
        row[10] = status
        row[11] = 0.0
        return
    half = 0.5 * s[AZIMUTH]
    w, x, y, z = quaternion_product(math.cos(half), 0.0, 0.0, math.sin(half), s[QW], s[QX], s[QY], s[QZ])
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
        heading, roll = wrap_2pi(math.atan2(-c12, c22)), 0.0
        status |= GIMBAL_LOCK
    else:
        heading, roll = wrap_2pi(math.atan2(c21, c11)), math.atan2(c32, c33)
        status &= ~GIMBAL_LOCK
    row[1], row[2], row[3] = heading, pitch, roll
    row[4], row[5], row[6], row[7] = w, x, y, z
    row[8] = s[LATITUDE]
    row[10] = status
    row[11] = s[AZIMUTH]


@njit(cache=True)
def coarse_step(s: np.ndarray, rx, ry, rz, vx, vy, vz) -> bool:
    """Stage 1 averaging; True when the averaging time is reached (the caller then solves)."""
    dt = s[DT]
    if math.sqrt(rx * rx + ry * ry + rz * rz) > s[MOTION_LIMIT] * dt:
        s[COARSE_RATE:COARSE_TIME + 1] = 0.0
        s[STATUS] = int(s[STATUS]) | MOTION_DETECTED
        return False
    s[COARSE_RATE] += rx
    s[COARSE_RATE + 1] += ry
    s[COARSE_RATE + 2] += rz
    s[COARSE_FORCE] += vx
    s[COARSE_FORCE + 1] += vy
    s[COARSE_FORCE + 2] += vz
    s[COARSE_TIME] += dt
    return not s[COARSE_TIME] < s[COARSE_S] - 0.5 * dt


@njit(cache=True)
def correction_step(s, average, average_counters, average_sums, transport, transport_counters, transport_sums,
                    rx, ry, rz, dvx, dvy, dvz) -> None:
    """Stages 2 and 3 (reference: ``ReferenceGyrocompass._correction_step``)."""
    dt = s[DT]
    if s[STAGE] == FINE and s[TIME] >= s[FINE_END] - 0.5 * dt:
        s[STAGE] = OPERATIONAL
        s[STATUS] = int(s[STATUS]) | ALIGNED
        s[K1], s[K2], s[K3] = s[OPERATIONAL_K1], s[OPERATIONAL_K2], s[OPERATIONAL_K3]
    k1, k2, k3 = s[K1], s[K2], s[K3]
    qw, qx, qy, qz = s[QW], s[QX], s[QY], s[QZ]
    tx = 2.0 * (qy * dvz - qz * dvy)
    ty = 2.0 * (qz * dvx - qx * dvz)
    tz = 2.0 * (qx * dvy - qy * dvx)
    ux = dvx + qw * tx + (qy * tz - qz * ty)
    uy = dvy + qw * ty + (qz * tx - qx * tz)
    uz = dvz + qw * tz + (qx * ty - qy * tx)
    px, py, pz = s[WX], s[WY], s[WZ]
    fx = (ux - 0.5 * dt * (py * uz - pz * uy)) / dt
    fy = (uy - 0.5 * dt * (pz * ux - px * uz)) / dt
    azimuth = s[AZIMUTH]
    north, east_ref = s[REF_NORTH], s[REF_EAST]
    if north == 0.0 and east_ref == 0.0:
        ref_x, ref_y = 0.0, 0.0
    else:
        c, sn = math.cos(azimuth), math.sin(azimuth)
        ref_x, ref_y = c * north + sn * east_ref, -sn * north + c * east_ref
    vx, vy = s[VX], s[VY]
    ex, ey = vx - ref_x, vy - ref_y
    latitude = s[LATITUDE]
    sin_lat, tan_lat = math.sin(latitude), math.tan(latitude)
    east = math.sin(azimuth) * vx + math.cos(azimuth) * vy
    transport_z = -east * tan_lat / EARTH_RADIUS
    rotation_z = -2.0 * EARTH_RATE * sin_lat + transport_z
    vx, vy = vx + (fx + rotation_z * vy - k1 * ex) * dt, vy + (fy - rotation_z * vx - k1 * ey) * dt
    ix, iy = s[IX], s[IY]
    ix += k3 * ey / EARTH_RADIUS * dt
    iy -= k3 * ex / EARTH_RADIUS * dt
    wx = (vy + k2 * ey) / EARTH_RADIUS + ix
    wy = -(vx + k2 * ex) / EARTH_RADIUS + iy
    mean_x, mean_y = average_add(average, average_counters, average_sums, wx, wy)
    transport_x, transport_y = average_add(transport, transport_counters, transport_sums,
                                           ref_y / EARTH_RADIUS, -ref_x / EARTH_RADIUS)
    s[AZIMUTH] = math.atan2(-(mean_y - transport_y), mean_x - transport_x)
    wz = -EARTH_RATE * sin_lat + transport_z
    s[VX], s[VY], s[IX], s[IY] = vx, vy, ix, iy
    s[WX], s[WY], s[WZ] = wx, wy, wz
    bw, bx, by, bz = rotation_vector_quaternion(rx, ry, rz)
    mw, mx, my, mz = quaternion_product(qw, qx, qy, qz, bw, bx, by, bz)
    fw, fxq, fyq, fzq = rotation_vector_quaternion(-wx * dt, -wy * dt, -wz * dt)
    s[QW], s[QX], s[QY], s[QZ] = quaternion_product(fw, fxq, fyq, fzq, mw, mx, my, mz)


@njit(cache=True, nogil=True)
def run_updates(s, average, average_counters, average_sums, transport, transport_counters, transport_sums,
                rotations, velocities, out, start) -> int:
    """Updates ``start``.. of a chunk; returns the index of a stage-1 completion, or len(rotations).

    At a stage-1 completion the update's time and averages are done but its output is not: the
    caller solves the alignment, then writes that row and calls again from the next update.
    """
    for k in range(start, len(rotations)):
        s[TIME] += s[DT]
        rx, ry, rz = rotations[k, 0], rotations[k, 1], rotations[k, 2]
        vx, vy, vz = velocities[k, 0], velocities[k, 1], velocities[k, 2]
        if s[STAGE] == COARSE:
            if coarse_step(s, rx, ry, rz, vx, vy, vz):
                return k
        else:
            correction_step(s, average, average_counters, average_sums, transport, transport_counters,
                            transport_sums, rx, ry, rz, vx, vy, vz)
        write_output(s, out[k])
    return len(rotations)


@njit(cache=True, nogil=True)
def block_increments(dtheta: np.ndarray, dv: np.ndarray, per_block: int):
    """Compiled :func:`bench.gyrocompass.increments.block_increments`, term by term in its order."""
    m = len(dtheta) // per_block
    rotations = np.empty((m, 3))
    velocities = np.empty((m, 3))
    for b in range(m):
        a0 = a1 = a2 = 0.0  # alpha before this sample
        v0 = v1 = v2 = 0.0
        c0 = c1 = c2 = 0.0  # coning sum
        s0 = s1 = s2 = 0.0  # sculling sum
        for j in range(per_block):
            i = b * per_block + j
            d0, d1, d2 = dtheta[i, 0], dtheta[i, 1], dtheta[i, 2]
            w0, w1, w2 = dv[i, 0], dv[i, 1], dv[i, 2]
            c0 += 0.5 * (a1 * d2 - a2 * d1)
            c1 += 0.5 * (a2 * d0 - a0 * d2)
            c2 += 0.5 * (a0 * d1 - a1 * d0)
            s0 += 0.5 * ((a1 * w2 - a2 * w1) + (v1 * d2 - v2 * d1))
            s1 += 0.5 * ((a2 * w0 - a0 * w2) + (v2 * d0 - v0 * d2))
            s2 += 0.5 * ((a0 * w1 - a1 * w0) + (v0 * d1 - v1 * d0))
            a0, a1, a2 = a0 + d0, a1 + d1, a2 + d2
            v0, v1, v2 = v0 + w0, v1 + w1, v2 + w2
        rotations[b, 0], rotations[b, 1], rotations[b, 2] = a0 + c0, a1 + c1, a2 + c2
        velocities[b, 0] = v0 + 0.5 * (a1 * v2 - a2 * v1) + s0
        velocities[b, 1] = v1 + 0.5 * (a2 * v0 - a0 * v2) + s1
        velocities[b, 2] = v2 + 0.5 * (a0 * v1 - a1 * v0) + s2
    return rotations, velocities
