"""The reference loop of the unit's onboard computer, in plain Python, one update a call.

Kept ONLY as the reference that ``benchmarks/model_speed.py`` and ``tests/sim/test_kernel.py``
compare the compiled loop of :mod:`bench.gyrocompass.computer` against (outputs equal to 1e-9 deg);
the simulated unit runs the compiled one. What follows describes both.

The seed paper's three-stage strapdown gyrocompass.

The attitude is the quaternion of the body relative to a modelled horizon frame eta (x, y
level, z down, azimuth Psi_K free), integrated from the gyro increments. Horizontal
correction from the accelerometers keeps eta level; on a base at rest the correction rates
then equal the horizontal Earth rate seen in eta, whose direction gives Psi_K:

    tan Psi_K = -omega_c,y / omega_c,x      (moving averages of the correction rates)
    heading   = psi (body in eta, from the quaternion) + Psi_K

Stages: 1 trigonometric alignment from averaged signals (gives attitude, latitude and the
unit's own gravity); 2 accelerated alignment, the same differential equations with high
gains; 3 operational mode, Schuler-tuned. The vertical correction uses the estimated
latitude. See docs/gyrocompass.md for the loop design.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from bench.gyrocompass import coarse_alignment
from bench.gyrocompass.config import AlgorithmConfig
from bench.gyrocompass.increments import block_increments
from bench.gyrocompass.loop_gains import LoopGains, alignment_gains, operational_gains
from bench.gyrocompass.output import AlignmentStage, Output, Status
from bench.physics import attitude as att
from bench.physics.earth import EARTH_RADIUS, EARTH_RATE, schuler_frequency


class MovingAverage2:
    """Moving average of a 2-vector over a fixed number of updates (fewer until it fills)."""

    def __init__(self, length: int) -> None:
        self.values: deque[tuple[float, float]] = deque(maxlen=length)
        self.sum_x = 0.0
        self.sum_y = 0.0
        self.since_refresh = 0

    def add(self, x: float, y: float) -> tuple[float, float]:
        if len(self.values) == self.values.maxlen:
            old_x, old_y = self.values[0]
            self.sum_x -= old_x
            self.sum_y -= old_y
        self.values.append((x, y))
        self.sum_x += x
        self.sum_y += y
        self.since_refresh += 1
        if self.since_refresh >= self.values.maxlen:  # bound round-off of the running sums
            self.sum_x = math.fsum(v[0] for v in self.values)
            self.sum_y = math.fsum(v[1] for v in self.values)
            self.since_refresh = 0
        n = len(self.values)
        return self.sum_x / n, self.sum_y / n


class ReferenceGyrocompass:
    """The reference loop (see the module docstring). Feed it corrected sensor increments; it returns one :class:`Output` per update."""

    def __init__(self, config: AlgorithmConfig, sample_rate_hz: float) -> None:
        per_block = sample_rate_hz / config.update_rate_hz
        if abs(per_block - round(per_block)) > 1e-9 or per_block < 1:
            raise ValueError(f"sample rate {sample_rate_hz} Hz is not a multiple of the update rate "
                             f"{config.update_rate_hz} Hz")
        self.config = config
        self.per_block = int(round(per_block))
        self.dt = 1.0 / config.update_rate_hz
        self.time = 0.0
        self.stage = AlignmentStage.COARSE_ALIGNMENT
        self.status = Status.NONE
        self.reference_velocity = (0.0, 0.0)
        """External velocity (north, east), m/s: zero on the bench."""
        self._pending = (np.zeros((0, 3)), np.zeros((0, 3)))
        self._coarse_rate = np.zeros(3)
        self._coarse_force = np.zeros(3)
        self._coarse_time = 0.0
        self._motion_limit = math.radians(config.motion_threshold_dps)
        self._fine_end = math.inf
        self.q: att.Quaternion = att.IDENTITY
        self.latitude = 0.0
        self.velocity = [0.0, 0.0]
        self.integral = [0.0, 0.0]
        self.frame_azimuth = 0.0
        self.correction_rate = (0.0, 0.0, 0.0)
        self.gains: LoopGains | None = None
        self.schuler = 0.0
        self._average = MovingAverage2(max(1, int(round(config.moving_average_s / self.dt))))
        self._transport = MovingAverage2(self._average.values.maxlen)

    def process(self, dtheta: np.ndarray, dv: np.ndarray) -> list[Output]:
        """Consume sample increments (n, 3) of gyros (rad) and accelerometers (m/s)."""
        if len(self._pending[0]):
            dtheta = np.concatenate([self._pending[0], dtheta])
            dv = np.concatenate([self._pending[1], dv])
        whole = len(dtheta) // self.per_block * self.per_block
        self._pending = (dtheta[whole:], dv[whole:])
        if whole == 0:
            return []
        rotations, velocities = block_increments(dtheta[:whole], dv[:whole], self.per_block)
        return [self._update(rot, vel) for rot, vel in zip(rotations.tolist(), velocities.tolist())]

    def _update(self, rotation: list[float], dv: list[float]) -> Output:
        self.time += self.dt
        if self.stage is AlignmentStage.COARSE_ALIGNMENT:
            self._coarse_step(rotation, dv)
        else:
            self._correction_step(rotation, dv)
        return self._output()

    def _coarse_step(self, rotation: list[float], dv: list[float]) -> None:
        if math.hypot(*rotation) > self._motion_limit * self.dt:
            self._coarse_rate[:] = 0.0
            self._coarse_force[:] = 0.0
            self._coarse_time = 0.0
            self.status |= Status.MOTION_DETECTED
            return
        self._coarse_rate += rotation
        self._coarse_force += dv
        self._coarse_time += self.dt
        if self._coarse_time < self.config.coarse_alignment_s - 0.5 * self.dt:
            return
        solution = coarse_alignment.solve(self._coarse_rate / self._coarse_time,
                                          self._coarse_force / self._coarse_time)
        self.q = solution.attitude
        self.latitude = solution.latitude
        self.schuler = schuler_frequency(solution.gravity, EARTH_RADIUS)
        self.integral = [EARTH_RATE * math.cos(self.latitude), 0.0]
        self.correction_rate = (self.integral[0], 0.0, -EARTH_RATE * math.sin(self.latitude))
        self.frame_azimuth = 0.0
        self.stage = AlignmentStage.FINE_ALIGNMENT
        self.status |= Status.ATTITUDE_VALID
        self._fine_end = self.time + self.config.fine_alignment_s
        c = self.config
        self.gains = alignment_gains(c.fine_settling_period_s, c.fine_damping, self.schuler)

    def _correction_step(self, rotation: list[float], dv: list[float]) -> None:
        if self.stage is AlignmentStage.FINE_ALIGNMENT and self.time >= self._fine_end - 0.5 * self.dt:
            self.stage = AlignmentStage.OPERATIONAL
            self.status |= Status.ALIGNED
            self.gains = operational_gains(self.schuler)
        g = self.gains
        dt = self.dt
        ux, uy, uz = att.rotate(self.q, (dv[0], dv[1], dv[2]))
        # The frame turns by omega_c dt during the block: resolve the increment at mid-block.
        px, py, pz = self.correction_rate
        fx = (ux - 0.5 * dt * (py * uz - pz * uy)) / dt
        fy = (uy - 0.5 * dt * (pz * ux - px * uz)) / dt
        ref_x, ref_y = self._reference_in_frame()
        vx, vy = self.velocity
        ex, ey = vx - ref_x, vy - ref_y
        # Coriolis and transport: only the vertical part of 2 Omega_ie + Omega_en acts on a level velocity
        sin_lat, tan_lat = math.sin(self.latitude), math.tan(self.latitude)
        east = math.sin(self.frame_azimuth) * vx + math.cos(self.frame_azimuth) * vy
        transport_z = -east * tan_lat / EARTH_RADIUS
        rotation_z = -2.0 * EARTH_RATE * sin_lat + transport_z
        vx, vy = vx + (fx + rotation_z * vy - g.k1 * ex) * dt, vy + (fy - rotation_z * vx - g.k1 * ey) * dt
        ix, iy = self.integral
        ix += g.k3 * ey / EARTH_RADIUS * dt
        iy -= g.k3 * ex / EARTH_RADIUS * dt
        wx = (vy + g.k2 * ey) / EARTH_RADIUS + ix
        wy = -(vx + g.k2 * ex) / EARTH_RADIUS + iy
        mean_x, mean_y = self._average.add(wx, wy)
        # the known transport rate of the external velocity is no part of the Earth's rate: take it out
        transport_x, transport_y = self._transport.add(ref_y / EARTH_RADIUS, -ref_x / EARTH_RADIUS)
        self.frame_azimuth = math.atan2(-(mean_y - transport_y), mean_x - transport_x)
        wz = -EARTH_RATE * sin_lat + transport_z
        self.velocity = [vx, vy]
        self.integral = [ix, iy]
        self.correction_rate = (wx, wy, wz)
        frame_turn = att.from_rotation_vector(-wx * dt, -wy * dt, -wz * dt)
        self.q = att.multiply(frame_turn, att.multiply(self.q, att.from_rotation_vector(*rotation)))

    def _reference_in_frame(self) -> tuple[float, float]:
        north, east = self.reference_velocity
        if north == 0.0 and east == 0.0:
            return 0.0, 0.0
        c, s = math.cos(self.frame_azimuth), math.sin(self.frame_azimuth)
        return c * north + s * east, -s * north + c * east

    def _output(self) -> Output:
        if not self.status & Status.ATTITUDE_VALID:
            return Output(self.time, 0.0, 0.0, 0.0, att.IDENTITY, 0.0, self.stage, self.status, 0.0)
        q_nb = att.multiply(att.about_down(self.frame_azimuth), self.q)
        euler = att.to_euler(q_nb)
        status = self.status | Status.GIMBAL_LOCK if euler.gimbal_lock else self.status & ~Status.GIMBAL_LOCK
        return Output(self.time, euler.heading, euler.pitch, euler.roll, q_nb, self.latitude,
                      self.stage, status, self.frame_azimuth)
