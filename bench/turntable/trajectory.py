"""Trajectories for the table: harmonic motion (a Scorsby table), rate profiles, tumbling.

A trajectory gives each axis an offset from where it stands when the trajectory starts, as an
analytic function of station time: it starts and ends at rest (smooth quintic ramps, so rate and
acceleration are continuous and the jerk finite), and its rate is known exactly, for the reference
in motion and the rate-of-turn output. Before anything is sent the whole trajectory, sampled at the
interpolation period, is checked against every soft limit of the station file (position, rate,
acceleration, jerk, and the drive's INT32 register): a trajectory that would exceed one is refused
with no frame on the bus. Radians inside, degrees at the constructors' ``*_deg`` helpers.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from bench.station import AxisConfig
from bench.turntable.errors import SoftLimitError

def _step(x: np.ndarray, order: int = 0) -> np.ndarray:
    """The quintic smooth step S(x) (0 -> 1 on [0, 1]; S', S'' zero at both ends) and its derivatives."""
    x = np.clip(x, 0.0, 1.0)
    inside = (x > 0.0) & (x < 1.0)
    if order == 0:
        return x ** 3 * (10.0 - 15.0 * x + 6.0 * x * x)
    if order == 1:
        return np.where(inside, 30.0 * x * x * (1.0 - x) ** 2, 0.0)
    if order == -1:  # its integral from 0, continued at slope 1 beyond x = 1
        return x ** 4 * (2.5 - 3.0 * x + x * x)
    raise ValueError(order)


class Motion:
    """One axis's offset (rad) and rate (rad/s) against time since the trajectory's start (s)."""

    duration: float

    def offset(self, t: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def rate(self, t: np.ndarray) -> np.ndarray:
        raise NotImplementedError


@dataclass(frozen=True)
class Still(Motion):
    duration: float = 0.0

    def offset(self, t: np.ndarray) -> np.ndarray:
        return np.zeros_like(np.asarray(t, dtype=float))

    def rate(self, t: np.ndarray) -> np.ndarray:
        return np.zeros_like(np.asarray(t, dtype=float))


@dataclass(frozen=True)
class Harmonic(Motion):
    """A sin(2 pi t / period + phase) - A sin(phase), its amplitude ramped in and out over ``ramp`` s
    (quintic envelope), for ``duration`` s in all: simple harmonic motion as on a Scorsby table."""

    amplitude: float
    period: float
    duration: float
    phase: float = 0.0
    ramp: float | None = None
    """Envelope ramp, s (default: one period)."""

    def __post_init__(self) -> None:
        if not (self.period > 0.0 and self.duration > 0.0 and math.isfinite(self.amplitude)):
            raise ValueError(f"harmonic motion needs period > 0 and duration > 0 (period {self.period}, "
                             f"duration {self.duration})")
        if 2.0 * self._ramp > self.duration:
            raise ValueError(f"harmonic motion of {self.duration:g} s is shorter than its two ramps of {self._ramp:g} s")

    @property
    def _ramp(self) -> float:
        return self.period if self.ramp is None else self.ramp

    def _envelope(self, t: np.ndarray, order: int) -> np.ndarray:
        r, d = self._ramp, self.duration
        if order == 0:
            return _step(t / r) * _step((d - t) / r)
        return _step(t / r, 1) / r * _step((d - t) / r) - _step(t / r) * _step((d - t) / r, 1) / r

    def offset(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        w = 2.0 * math.pi / self.period
        return self.amplitude * self._envelope(t, 0) * (np.sin(w * t + self.phase) - math.sin(self.phase))

    def rate(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        w = 2.0 * math.pi / self.period
        shape = np.sin(w * t + self.phase) - math.sin(self.phase)
        return self.amplitude * (self._envelope(t, 1) * shape + self._envelope(t, 0) * w * np.cos(w * t + self.phase))


@dataclass(frozen=True)
class RateProfile(Motion):
    """Constant rates held in turn, ``segments`` of (rate rad/s, hold s), from rest and back to rest;
    each change of rate is a quintic step lasting long enough for ``accel`` and ``jerk`` (rad/s^2, rad/s^3)."""

    segments: tuple[tuple[float, float], ...]
    accel: float
    jerk: float | None = None
    _changes: tuple[tuple[float, float, float], ...] = field(init=False, repr=False, compare=False)
    duration: float = field(init=False)

    def __post_init__(self) -> None:
        if not self.segments or not self.accel > 0.0 or (self.jerk is not None and not self.jerk > 0.0):
            raise ValueError("a rate profile needs segments, accel > 0 and jerk > 0 (or None)")
        changes, t, previous = [], 0.0, 0.0
        for rate, hold in [*self.segments, (0.0, 0.0)]:
            if not (math.isfinite(rate) and hold >= 0.0):
                raise ValueError(f"rate-profile segment ({rate}, {hold}): a finite rate and a hold >= 0 s")
            delta = rate - previous
            if delta:
                tau = self.transition(delta, self.accel, self.jerk)
                changes.append((t, tau, delta))
                t += tau
            t += hold
            previous = rate
        object.__setattr__(self, "_changes", tuple(changes))
        object.__setattr__(self, "duration", t)

    @staticmethod
    def transition(delta: float, accel: float, jerk: float | None) -> float:
        """Length of a quintic rate step of ``delta`` whose peak acceleration and jerk stay within limits."""
        tau = 1.875 * abs(delta) / accel  # max S' = 15/8
        if jerk is not None:
            tau = max(tau, math.sqrt(5.7735 * abs(delta) / jerk))  # max S'' = 10/sqrt(3)
        return tau * 1.02

    def offset(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        total = np.zeros_like(t)
        for start, tau, delta in self._changes:
            x = (t - start) / tau
            total += delta * tau * np.where(x > 1.0, 0.5 + (x - 1.0), _step(x, -1))
        return total

    def rate(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        total = np.zeros_like(t)
        for start, tau, delta in self._changes:
            total += delta * _step((t - start) / tau)
        return total


@dataclass(frozen=True)
class Delayed(Motion):
    """``motion`` after ``delay`` s at rest (a record that begins with the table still)."""

    motion: Motion
    delay: float

    @property
    def duration(self) -> float:  # type: ignore[override]
        return self.delay + self.motion.duration

    def offset(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return np.where(t >= self.delay, self.motion.offset(np.maximum(t - self.delay, 0.0)), 0.0)

    def rate(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return np.where(t >= self.delay, self.motion.rate(np.maximum(t - self.delay, 0.0)), 0.0)


@dataclass(frozen=True)
class Trajectory:
    """Offsets of (outer, middle, inner) from their start; an axis holds its end offset after its motion."""

    outer: Motion = Still()
    middle: Motion = Still()
    inner: Motion = Still()
    name: str = "trajectory"

    @property
    def motions(self) -> tuple[Motion, Motion, Motion]:
        return self.outer, self.middle, self.inner

    @property
    def duration(self) -> float:
        return max(m.duration for m in self.motions)

    def offsets(self, t: np.ndarray) -> np.ndarray:
        """(N, 3) offsets, rad."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return np.column_stack([m.offset(np.minimum(t, m.duration)) for m in self.motions])

    def rates(self, t: np.ndarray) -> np.ndarray:
        """(N, 3) axis rates, rad/s."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return np.column_stack([np.where(t <= m.duration, m.rate(t), 0.0) for m in self.motions])

    def samples(self, period: float) -> np.ndarray:
        """Offsets at k * period, k = 1 .. the first sample at or after the end (the drive's points)."""
        count = max(1, math.ceil(self.duration / period - 1e-9))
        return self.offsets(period * np.arange(1, count + 1))


def scorsby(roll: tuple[float, float], pitch: tuple[float, float], yaw: tuple[float, float], duration: float,
            phases: Sequence[float] = (0.0, 0.0, 0.0), ramp: float | None = None, rest: float = 0.0) -> Trajectory:
    """Simultaneous harmonic roll (inner), pitch (middle) and yaw (outer): (amplitude rad, period s) each,
    after ``rest`` s still."""
    motions = [Delayed(Harmonic(a, p, duration, phase, ramp) if a else Still(duration), rest)
               for (a, p), phase in zip((yaw, pitch, roll), phases)]
    return Trajectory(*motions, name="ship motion")


def turn(rate: float, angle: float, accel: float, jerk: float | None = None, dwell: float = 0.0) -> Trajectory:
    """A turn of ``angle`` (rad, sign gives the direction) about the outer (heading) axis at ``rate`` rad/s,
    then ``dwell`` s at rest (the ramps' angle is included: the table turns exactly ``angle``)."""
    rate = math.copysign(abs(rate), angle)
    tau = RateProfile.transition(rate, accel, jerk)
    hold = abs(angle / rate) - tau  # each ramp covers rate * tau / 2
    if hold < 0.0:
        raise ValueError(f"a turn of {math.degrees(angle):g} deg is too short to reach {math.degrees(rate):g} deg/s")
    return Trajectory(outer=RateProfile(((rate, hold), (0.0, dwell)), accel, jerk), name="turn")


def tumble(outer_rate: float, inner_rate: float, middle_amplitude: float, middle_period: float, duration: float,
           accel: float, jerk: float | None = None, rest: float = 0.0) -> Trajectory:
    """Outer and inner turning continuously while the middle axis sweeps ±``middle_amplitude`` (rad): every
    attitude, pitch through ±90 deg (the paper's unlimited turning); after ``rest`` s still."""
    def turning(rate: float) -> Motion:
        hold = max(0.0, duration - 2.0 * RateProfile.transition(rate, accel, jerk))
        return Delayed(RateProfile(((rate, hold),), accel, jerk) if rate else Still(duration), rest)
    middle = Delayed(Harmonic(middle_amplitude, middle_period, duration, ramp=middle_period / 4.0), rest)
    return Trajectory(outer=turning(outer_rate), middle=middle, inner=turning(inner_rate), name="tumbling")


def check_trajectory(axes: Sequence[AxisConfig], starts: Sequence[float], trajectory: Trajectory,
                     period: float) -> np.ndarray:
    """The absolute positions (N, 3) rad the drives will be sent, after checking every sample against each
    axis's travel, max rate, acceleration and jerk (finite differences at ``period``, from rest at the start
    to rest at the end). Raises :class:`SoftLimitError` naming the axis, the limit and the worst value."""
    points = trajectory.samples(period) + np.asarray(starts, dtype=float)
    for k, cfg in enumerate(axes):
        path = np.concatenate([[starts[k]] * 3, points[:, k], [points[-1, k]] * 3])
        if not np.all(np.isfinite(path)):
            raise SoftLimitError(cfg.name, "trajectory", "finite positions", math.nan)
        if cfg.travel is not None:
            low, high = cfg.travel
            worst = path[np.argmax(np.maximum(low - path, path - high))]
            if not low <= worst <= high:
                raise SoftLimitError(cfg.name, "trajectory position", f"within the travel [{math.degrees(low):g}, "
                                     f"{math.degrees(high):g}] deg", _deg(worst))
        for order, what, limit, key in ((1, "rate", cfg.max_rate, "max_rate_deg_s"),
                                        (2, "acceleration", cfg.max_accel, "max_accel_deg_s2"),
                                        (3, "jerk", cfg.max_jerk, "max_jerk_deg_s3")):
            if limit is None:
                continue
            derivative = np.diff(path, order) / period ** order
            worst = float(derivative[np.argmax(np.abs(derivative))])
            if abs(worst) > limit * (1.0 + 1e-9):
                raise SoftLimitError(cfg.name, f"trajectory {what}", f"|{what}| <= {key} = {math.degrees(limit):g}",
                                     _deg(worst))
    return points


def _deg(value: float) -> float:
    return float(f"{math.degrees(value):.9g}")

