"""The unit's onboard computer: the seed paper's three-stage strapdown gyrocompass.

The algorithm (stages, horizontal correction, the free-azimuth frame and how heading follows
from the correction rates) is described in :mod:`bench.gyrocompass.reference` and
docs/gyrocompass.md; this class runs it with the compiled loop of :mod:`bench.gyrocompass.kernel`,
a chunk of updates a call, and keeps the reference's attributes (q, velocity, integral, ...)
as views of the compiled state.
"""

from __future__ import annotations

import math

import numpy as np

from bench.gyrocompass import coarse_alignment, kernel as k
from bench.gyrocompass.config import AlgorithmConfig
from bench.gyrocompass.loop_gains import LoopGains, alignment_gains, operational_gains
from bench.gyrocompass.output import AlignmentStage, Output, Status
from bench.physics import attitude as att
from bench.physics.earth import EARTH_RADIUS, EARTH_RATE, schuler_frequency

STAGES = {int(s): s for s in AlignmentStage}
STATUSES = {v: Status(v) for v in range(16)}


class Gyrocompass:
    """Feed it corrected sensor increments; it returns one :class:`Output` per update."""

    def __init__(self, config: AlgorithmConfig, sample_rate_hz: float) -> None:
        per_block = sample_rate_hz / config.update_rate_hz
        if abs(per_block - round(per_block)) > 1e-9 or per_block < 1:
            raise ValueError(f"sample rate {sample_rate_hz} Hz is not a multiple of the update rate "
                             f"{config.update_rate_hz} Hz")
        self.config = config
        self.per_block = int(round(per_block))
        self.dt = 1.0 / config.update_rate_hz
        self.schuler = 0.0
        self._pending = (np.zeros((0, 3)), np.zeros((0, 3)))
        s = np.zeros(k.STATE_SIZE)
        s[k.STAGE] = k.COARSE
        s[k.QW] = 1.0
        s[k.FINE_END] = math.inf
        s[k.DT] = self.dt
        s[k.MOTION_LIMIT] = math.radians(config.motion_threshold_dps)
        s[k.COARSE_S] = config.coarse_alignment_s
        self._state = s
        length = max(1, int(round(config.moving_average_s / self.dt)))
        self._averages = tuple(x for _ in range(2) for x in (np.zeros((length, 2)), np.zeros(3, np.int64), np.zeros(2)))

    def process(self, dtheta: np.ndarray, dv: np.ndarray) -> list[Output]:
        """Consume sample increments (n, 3) of gyros (rad) and accelerometers (m/s)."""
        if len(self._pending[0]):
            dtheta = np.concatenate([self._pending[0], dtheta])
            dv = np.concatenate([self._pending[1], dv])
        whole = len(dtheta) // self.per_block * self.per_block
        self._pending = (dtheta[whole:], dv[whole:])
        if whole == 0:
            return []
        rotations, velocities = k.block_increments(np.ascontiguousarray(dtheta[:whole], dtype=float),
                                                   np.ascontiguousarray(dv[:whole], dtype=float), self.per_block)
        out = np.empty((len(rotations), k.OUTPUT_FIELDS))
        done = 0
        while done < len(rotations):
            done = k.run_updates(self._state, *self._averages, rotations, velocities, out, done)
            if done < len(rotations):  # stage 1 has averaged long enough
                self._finish_coarse_alignment()
                k.write_output(self._state, out[done])
                done += 1
        return [Output(t, h, p, r, (qw, qx, qy, qz), lat, STAGES[int(st)], STATUSES[int(fl)], az)
                for t, h, p, r, qw, qx, qy, qz, lat, st, fl, az in out.tolist()]

    def _finish_coarse_alignment(self) -> None:
        s = self._state
        coarse_time = s[k.COARSE_TIME]
        solution = coarse_alignment.solve(s[k.COARSE_RATE:k.COARSE_RATE + 3] / coarse_time,
                                          s[k.COARSE_FORCE:k.COARSE_FORCE + 3] / coarse_time)
        self.q = solution.attitude
        self.latitude = solution.latitude
        self.schuler = schuler_frequency(solution.gravity, EARTH_RADIUS)
        self.integral = [EARTH_RATE * math.cos(self.latitude), 0.0]
        self.correction_rate = (self.integral[0], 0.0, -EARTH_RATE * math.sin(self.latitude))
        self.frame_azimuth = 0.0
        s[k.STAGE] = k.FINE
        s[k.STATUS] = int(s[k.STATUS]) | k.ATTITUDE_VALID
        s[k.FINE_END] = s[k.TIME] + self.config.fine_alignment_s
        c = self.config
        self.gains = alignment_gains(c.fine_settling_period_s, c.fine_damping, self.schuler)
        operational = operational_gains(self.schuler)
        s[k.OPERATIONAL_K1], s[k.OPERATIONAL_K2], s[k.OPERATIONAL_K3] = operational.k1, operational.k2, operational.k3

    # the reference's attributes, as views of the compiled state
    def _get(self, first: int, n: int) -> list[float]:
        return self._state[first:first + n].tolist()

    def _set(self, first: int, values) -> None:
        self._state[first:first + len(values)] = values

    @property
    def time(self) -> float:
        return float(self._state[k.TIME])

    @time.setter
    def time(self, value: float) -> None:
        self._state[k.TIME] = value

    @property
    def stage(self) -> AlignmentStage:
        return STAGES[int(self._state[k.STAGE])]

    @property
    def status(self) -> Status:
        return STATUSES[int(self._state[k.STATUS])]

    @property
    def q(self) -> att.Quaternion:
        return tuple(self._get(k.QW, 4))  # type: ignore[return-value]

    @q.setter
    def q(self, value: att.Quaternion) -> None:
        self._set(k.QW, value)

    @property
    def latitude(self) -> float:
        return float(self._state[k.LATITUDE])

    @latitude.setter
    def latitude(self, value: float) -> None:
        self._state[k.LATITUDE] = value

    @property
    def velocity(self) -> list[float]:
        return self._get(k.VX, 2)

    @velocity.setter
    def velocity(self, value: list[float]) -> None:
        self._set(k.VX, value)

    @property
    def integral(self) -> list[float]:
        return self._get(k.IX, 2)

    @integral.setter
    def integral(self, value: list[float]) -> None:
        self._set(k.IX, value)

    @property
    def frame_azimuth(self) -> float:
        return float(self._state[k.AZIMUTH])

    @frame_azimuth.setter
    def frame_azimuth(self, value: float) -> None:
        self._state[k.AZIMUTH] = value

    @property
    def correction_rate(self) -> tuple[float, float, float]:
        return tuple(self._get(k.WX, 3))  # type: ignore[return-value]

    @correction_rate.setter
    def correction_rate(self, value: tuple[float, float, float]) -> None:
        self._set(k.WX, value)

    @property
    def reference_velocity(self) -> tuple[float, float]:
        """External velocity (north, east), m/s: zero on the bench."""
        return tuple(self._get(k.REF_NORTH, 2))  # type: ignore[return-value]

    @reference_velocity.setter
    def reference_velocity(self, value: tuple[float, float]) -> None:
        self._set(k.REF_NORTH, value)

    @property
    def gains(self) -> LoopGains | None:
        return None if self._state[k.STAGE] == k.COARSE else LoopGains(*self._get(k.K1, 3))

    @gains.setter
    def gains(self, value: LoopGains) -> None:
        self._set(k.K1, (value.k1, value.k2, value.k3))
