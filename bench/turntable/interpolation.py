"""A trajectory run on the drives in CiA 402 interpolated position mode (mode 7).

Why mode 7 and not cyclic synchronous position: the drive keeps a FIFO of set-points (0x60C1:1, one
RPDO each) and takes one per interpolation period (0x60C2) on its own clock, so a host that is late
by a few SYNCs, or a simulated station whose unit runs the clock ahead of the master's samples, does
not starve it; the master keeps the buffer ``LEAD`` seconds ahead of station time. The whole trajectory
is checked against the soft limits first (:func:`check_trajectory`): a refused one sends no frame.
The drives then start together (controlword bit 4, "enable ip mode", acknowledged by statusword bit 12);
every SYNC sample of position actual is kept, the table's readings the reference in motion is built from.
A buffer that would run empty before the last point is a fault (the table quick-stops).
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from bench.station import AXIS_NAMES
from bench.station.model import interpolation_time_objects
from bench.turntable import cia402 as c
from bench.turntable.errors import SoftLimitError
from bench.turntable.trajectory import Trajectory, check_trajectory

LEAD = 1.0
"""Station seconds of set-points the master keeps in each drive's buffer ahead of its clock (a simulated
station's unit may run the table up to 0.5 s past the master's last sample in a trajectory, while the FIFOs hold
0.25 s beyond; a loaded host is late by a few SYNCs)."""

MIN_FIFO = 4
"""Fewest set-points a drive's FIFO (0x60C4:1) must hold for a trajectory: two ahead of its clock, and room for two
more."""

END_TIMEOUT = 2.0
"""Station seconds after the last point for every drive to report it reached (bit 10)."""


@dataclass(frozen=True)
class TrajectoryRun:
    """What the table did: every SYNC sample of position actual during the run, beside the command."""

    trajectory: Trajectory
    period: float
    """Interpolation period (0x60C2), s: the spacing of the set-points, which the drives join by straight lines."""
    start_time: float
    """Station time the drives began interpolating, fitted to the samples (:func:`fitted_start`): the
    command leaves within one SYNC of the drives' clock, and which SYNC is not known to the master."""
    starts: np.ndarray
    """(outer, middle, inner) positions at the start, rad, multi-turn."""
    times: np.ndarray
    """(N,) station time of each sample, s (the drives' sample times)."""
    positions: np.ndarray
    """(N, 3) position actual, rad, multi-turn (unwrapped)."""

    @cached_property
    def knots(self) -> tuple[np.ndarray, np.ndarray]:
        """(K,) station times of the set-points, the start first, and (K, 3) the positions there, rad: the
        drives' demand is the straight line between them (linear interpolation, 0x60C0 = 0)."""
        offsets = np.vstack([np.zeros(3), self.trajectory.samples(self.period)])
        return self.start_time + self.period * np.arange(len(offsets)), self.starts + offsets

    def commanded(self, times: np.ndarray) -> np.ndarray:
        """(N, 3) the drives' demand at station ``times``, rad: the set-points joined by straight lines (at rest
        at the start before it, at the last point after it). Not the analytic path the points sample: at a 50 ms
        interpolation period the drives' chords leave a 10 deg, 8 s oscillation by up to 9 arcsec."""
        knot_times, knot_positions = self.knots
        times = np.asarray(times, dtype=float)
        return np.column_stack([np.interp(times, knot_times, knot_positions[:, k]) for k in range(3)])

    @cached_property
    def track(self) -> tuple[np.ndarray, np.ndarray]:
        """(M,) station times (the set-points' within the samples' span, and its ends) and (M, 3) the table's
        positions there, rad: the drives' demand plus the following error (samples minus demand) interpolated
        between the samples. What the reference in motion is built on, linear between its nodes as the demand
        is. Why not the samples alone: they may be far apart (a simulated station paced by its unit lets the
        master sample the table about every 0.5 s in a trajectory, not every SYNC), and a straight line between
        them cuts the chords of an oscillation (up to 0.044 deg at 0.2 s in the Scorsby motion of
        tests/dynamic/test_reference_motion.py, a few arcsec on the track); the demand is known at every
        instant and the following error is smooth."""
        knot_times = self.knots[0]
        inside = knot_times[(knot_times > self.times[0]) & (knot_times < self.times[-1])]
        grid = np.concatenate([[self.times[0]], inside, [self.times[-1]]])
        following = self.positions - self.commanded(self.times)
        return grid, self.commanded(grid) + np.column_stack([np.interp(grid, self.times, following[:, k])
                                                             for k in range(following.shape[1])])

    @cached_property
    def track_sag(self) -> np.ndarray:
        """(M, 3) at the track's nodes, rad: the sag |alpha| h^2 / 8 of the drives' chords (alpha the demand's
        acceleration, its second difference over the set-points, h the interpolation period). Between two
        set-points the servos carry the table from the chord towards the smooth path it samples, so the track
        (on the chords) errs by up to about this much: 9 arcsec for a 20 deg, 10 s oscillation at 50 ms (6 arcsec
        measured, tests/dynamic/test_reference_motion.py), 0.4 at 10 ms. The reference's uncertainty takes it."""
        knot_times, knot_positions = self.knots
        if len(knot_times) < 3:
            return np.zeros((len(self.track[0]), 3))
        sag = np.abs(np.diff(knot_positions, 2, axis=0)) / 8.0  # |alpha| h^2 / 8 = |second difference| / 8
        sag = np.vstack([sag[:1], sag, sag[-1:]])
        return np.column_stack([np.interp(self.track[0], knot_times, sag[:, k]) for k in range(3)])


def run_trajectory(table, trajectory: Trajectory) -> TrajectoryRun:
    """Run ``trajectory`` on ``table`` (a :class:`bench.turntable.Turntable`), from where it stands, at rest
    at the end; returns the samples. Soft limits are checked for the whole trajectory before any frame."""
    master, axes = table.master, [table.axes[name] for name in AXIS_NAMES]
    period = master.station.turntable.interpolation_period
    missing = [axis.name for axis in axes if axis.setup.interpolation_rpdo is None]
    if missing:
        raise SoftLimitError(missing[0], "trajectory", "a drive with interpolated position mode "
                             "(0x60C1:1 mapped in an RPDO)", math.nan)
    starts_counts = [axis.position if axis.goal is None else axis.goal for axis in axes]
    starts = np.array([n * axis.config.rad_per_count for n, axis in zip(starts_counts, axes)])
    points = check_trajectory([axis.config for axis in axes], starts, trajectory, period)
    counts = np.column_stack([np.round(points[:, k] / axis.config.rad_per_count).astype(np.int64)
                              for k, axis in enumerate(axes)])
    for k, axis in enumerate(axes):
        for extreme in (int(counts[:, k].min()), int(counts[:, k].max())):
            try:
                axis.register_target(extreme)
            except ValueError:
                raise SoftLimitError(axis.name, "trajectory", "positions inside the drive's INT32 register "
                                     "(home the axis first)", float(extreme)) from None
    objects = interpolation_time_objects(period)
    if objects is None:
        raise SoftLimitError("turntable", "interpolation_period_ms", "an interpolation period 0x60C2 holds (whole "
                             "0.1 ms up to 25.5 ms, whole ms up to 255 ms; the SYNC period unless given)",
                             period * 1000.0)
    value, index = objects
    # an axis the trajectory leaves where it stands holds there in its own mode: no set-point stream for it
    moving = [k for k, start in enumerate(starts_counts) if np.any(counts[:, k] != start)]
    lead = _lead(period, [axes[k] for k in moving])
    with master.attention():
        master.fresh_sample()  # station time now, not a sample the unit has since run the table past
        for k, axis in enumerate(axes):
            table._ready(axis)
            if k in moving:
                axis.set_mode(c.INTERPOLATED_POSITION)
                axis.write(c.IP_TIME_PERIOD, value, 1)
                axis.write(c.IP_TIME_PERIOD, index, 2)
        feeder = _Feeder(master, axes, moving, counts, period, lead)
        remove = master.add_sample_listener(feeder.sampled)
        try:
            feeder.send_until(lead)
            for axis in feeder.fed:
                axis.goal = None
                axis.send_controlword(c.CW_ENABLE_OPERATION | c.CW_NEW_SETPOINT)
            feeder.start = master.time
            master.wait_until(lambda: feeder.step() and all(a.statusword & c.SW_SETPOINT_ACK for a in feeder.fed),
                              1.0, lambda: "interpolated position mode not active (bit 12)")
            master.wait_until(feeder.finished, trajectory.duration + END_TIMEOUT,
                              lambda: "trajectory not completed (bit 10)", feeder.lagging)
            for k in moving:
                axes[k].send_controlword(c.CW_ENABLE_OPERATION)  # bit 4 low: hold the last point
                axes[k].goal = int(counts[-1, k])
        finally:
            remove()
    times, positions = feeder.record()
    return TrajectoryRun(trajectory, period, fitted_start(trajectory, starts, times, positions, feeder.start),
                         starts, times, positions)


def _lead(period: float, moving: list) -> int:
    """Set-points to keep in each FIFO ahead of the drives' clock: ``LEAD`` seconds of them, at most half the smallest
    FIFO (0x60C4:1, read at connect: a point sent to a full FIFO is lost, CiA 402 leaves it to the device). The other
    half is the margin for a drive behind the master's count: one that starts at the SYNC after the command, or takes
    its points late on a loaded host (two places were too few: a 16-point drive at 10 ms lost one under a load of 5).
    A drive that does not state its FIFO, or one too small, is refused before any frame."""
    for axis in moving:
        if axis.setup.ip_buffer_size is None or axis.setup.ip_buffer_size < MIN_FIFO:
            stated = math.nan if axis.setup.ip_buffer_size is None else float(axis.setup.ip_buffer_size)
            raise SoftLimitError(axis.name, "trajectory", f"a drive whose interpolation FIFO holds at least {MIN_FIFO} "
                                 "set-points: 0x60C4:1 maximum buffer size, or interpolation_fifo in the station file "
                                 "for a drive that does not state it (nan: neither does)", stated)
    smallest = min((axis.setup.ip_buffer_size for axis in moving), default=MIN_FIFO)
    return min(max(2, math.ceil(LEAD / period)), smallest // 2)


def fitted_start(trajectory: Trajectory, starts: np.ndarray, times: np.ndarray, positions: np.ndarray,
                 guess: float) -> float:
    """The start time that best explains the samples: Gauss-Newton on the time shift, the axis rates
    as its sensitivities (the guess is the station time the command was sent)."""
    start = guess
    for _ in range(4):
        rates = trajectory.rates(times - start)
        residual = positions - starts - trajectory.offsets(times - start)
        weight = float(np.sum(rates * rates))
        if weight == 0.0:
            return guess
        start -= float(np.sum(rates * residual)) / weight
    return start


class _Feeder:
    """Keeps the buffer of each drive in ``moving`` (indices into ``axes``, the columns of ``counts``) ``lead``
    points ahead and records every axis's samples. It tops the buffers up at every drive sample (the notifier
    thread, before the next SYNC) and in the waits' predicates; it only transmits RPDOs, never waits."""

    def __init__(self, master, axes, moving: list[int], counts: np.ndarray, period: float, lead: int) -> None:
        self.master, self.axes, self.period, self.lead = master, axes, period, lead
        self.fed = [axes[k] for k in moving]
        self.counts = counts[:, moving]
        self.sent = 0
        self.start: float | None = None
        self.samples: dict[str, list[tuple[float, float]]] = {axis.name: [] for axis in axes}
        self._by_name = {axis.name: axis for axis in axes}
        self._rpdos = [(axis, axis.setup.interpolation_rpdo, axis.setup.interpolation_rpdo[c.IP_DATA_RECORD])
                       for axis in self.fed]
        self._lock = threading.Lock()

    def send_until(self, upto: int) -> None:
        with self._lock:
            upto = min(upto, len(self.counts))
            while self.sent < upto:
                for (axis, pdo, setpoint), count in zip(self._rpdos, self.counts[self.sent].tolist()):
                    setpoint.raw = axis.register_target(count)
                    pdo.transmit()
                self.sent += 1

    def sampled(self, name: str) -> None:
        """A drive's cycle sample is complete (notifier thread): keep it (from before the start: the record
        begins at rest)."""
        axis = self._by_name.get(name)
        if axis is not None:
            self.samples[name].append((axis.sample_time, axis.position * axis.config.rad_per_count))
            if self.start is not None and self.master.fault is None:
                self.step()

    def record(self) -> tuple[np.ndarray, np.ndarray]:
        """(N,) sample times of the first axis and (N, 3) positions, the others' samples interpolated onto
        them (exact where the drives sample on the same SYNC, as they do)."""
        series = [_distinct(np.array(self.samples[axis.name]).reshape(-1, 2)) for axis in self.axes]
        times = series[0][:, 0]
        return times, np.column_stack([np.interp(times, s[:, 0], s[:, 1]) for s in series])

    def step(self) -> bool:
        """Top the buffers up to station time + lead; a starved drive is a fault."""
        now = self.master.time
        due = math.floor((now - self.start) / self.period + 1e-9)
        if self.fed and self.sent < len(self.counts) and due >= self.sent:
            self.master.trip(self.fed[0].name, f"interpolation buffer ran empty at point {due} of "
                             f"{len(self.counts)} (the master fell behind the drives)")
            return False
        self.send_until(due + self.lead)
        return True

    def finished(self) -> bool:
        if not self.step() or self.sent < len(self.counts):
            return False
        if self.master.time - self.start < len(self.counts) * self.period:
            return False
        return all(axis.statusword & c.SW_TARGET_REACHED for axis in self.fed)

    def lagging(self) -> str | None:
        return next((a.name for a in self.fed if not a.statusword & c.SW_TARGET_REACHED), None)


def _distinct(samples: np.ndarray) -> np.ndarray:
    """(time, position) rows in time order, one per time (a station paced by its unit may answer two SYNCs
    at one instant of its clock: the same sample twice)."""
    samples = samples[np.argsort(samples[:, 0], kind="stable")]
    keep = np.append(np.diff(samples[:, 0]) > 0.0, True)
    return samples[keep]
