"""The 3-axis turntable as procedures use it: move, rate, stop, home, read. Radians inside."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from bench.checked_toml import ConfigError
from bench.station import AXIS_NAMES, Station
from bench.turntable import cia402 as c
from bench.turntable import limits
from bench.turntable.axis import STATE_TIMEOUT, STOPPED_RATE, Axis, profile_time
from bench.turntable.commissioning import RATE_TOLERANCE, velocity_problem
from bench.turntable.cia402 import PowerState
from bench.turntable.master import Master
from bench.turntable.reference import ReferenceAttitude, reference_attitude
from bench.turntable.units import drive_units

T = TypeVar("T")

RATE_WINDOW = 1.0
"""Station seconds of position samples a reached rate is judged on."""

PLAUSIBLE = 0.05
"""Relative deviation of the motion from its command, right after the ramp, beyond which the table is quick-stopped
at once (a drive turning at a wrong speed, whatever it reports), long before the rate check would judge it."""

RAMP_BEGUN = 0.01
"""The share of a rate change at which the drive counts as having begun its ramp."""

GUARD_WINDOW = 0.1
"""Station seconds of position samples the plausibility guard judges the motion on, from the end of the ramp."""

MODULO_LEG = 0.4
"""Longest leg of a move on a modulo drive, revolutions: shortest way is unambiguous below one half."""

LINEAR_LEG = 2**30
"""Longest leg of a move on a linear drive, position units: a displacement (controlword bit 6) fits INT32."""

LEG_HANDOVER = 0.05
"""Distance to a leg's goal (revolutions) at which the next leg is sent: the next goal is then
less than half a revolution away whatever the axis does meanwhile."""

RATE_WINDOW_MAX = 8.0
"""Longest window (station s) a rate is judged on: a window whose own uncertainty exceeds the tolerance is doubled
up to it (sample times scattered by a busy host), rather than the rate refused."""

RATE_TRIES = 5
"""Windows a rate may take to be judged reached after the ramp, before the command faults."""


@dataclass(frozen=True)
class AxisReading:
    name: str
    angle: float
    """Position actual, rad: outer in [0, 2 pi), others in (-pi, pi] for continuous axes."""
    position: float
    """Position actual in the axis's multi-turn frame, rad."""
    rate: float
    state: str
    statusword: int
    time: float
    """Station time of the SYNC at which this drive sampled, s."""


@dataclass(frozen=True)
class TableReading:
    time: float
    """Station time of the SYNC at which the drives sampled (the oldest of the three), s."""
    axes: dict[str, AxisReading]
    fault: str | None

    @property
    def angles(self) -> np.ndarray:
        return np.array([self.axes[name].angle for name in AXIS_NAMES])

    @property
    def rates(self) -> np.ndarray:
        return np.array([self.axes[name].rate for name in AXIS_NAMES])


@dataclass(frozen=True)
class RateResult:
    """A reached rate, judged from position actual and the sample times (not from one velocity sample)."""

    axis: str
    commanded: float
    """rad/s"""
    measured: float
    """Least-squares slope of position actual over the window, rad/s."""
    uncertainty: float
    """Standard uncertainty of ``measured`` from the fit's residuals, rad/s."""
    window: float
    """Station seconds the slope was fitted over."""


@dataclass(frozen=True)
class MoveResult:
    angles: np.ndarray
    """Mean position actual of (outer, middle, inner) over the settle time, rad (wrapped as in AxisReading)."""
    time: float
    """Station time at which every axis had held its window for the settle time, s."""
    duration: float
    """Station seconds from the command to settled."""
    settled: bool = True


def _attended(method: Callable[..., T]) -> Callable[..., T]:
    """Run a command and its waits with the master's attention (see :meth:`Master.attention`)."""
    @functools.wraps(method)
    def attended(self: "Turntable", *args, **kwargs) -> T:
        with self.master.attention():
            return method(self, *args, **kwargs)
    return attended


class Turntable:
    """Procedures' handle on the table; every command checks soft limits before any frame."""

    def __init__(self, station: Station, master: Master, simulation=None, *, owns_simulation: bool = True) -> None:
        self.station = station
        self.master = master
        self.simulation = simulation
        """The simulated table behind a simulated station (closed with this one if owned), else None."""
        self._owns_simulation = owns_simulation
        self.axes: dict[str, Axis] = master.axes

    @property
    def time(self) -> float:
        return self.master.time

    @_attended
    def start(self) -> None:
        """NMT start-up, configuration, and every axis enabled at its present position."""
        self.master.start()
        for axis in self.axes.values():
            axis.fault_reset()
            axis.enable()

    def close(self) -> None:
        try:
            self.master.close()
        finally:
            if self.simulation is not None and self._owns_simulation:
                self.simulation.close()

    def __enter__(self) -> "Turntable":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # --- reading -----------------------------------------------------------------------------------
    def read(self) -> TableReading:
        axes = {name: AxisReading(name, _wrap(name, axis.angle(), axis.config.continuous), axis.angle(),
                                  axis.rate(), axis.state.name, axis.statusword or 0, axis.sample_time)
                for name, axis in self.axes.items()}
        fault = str(self.master.fault) if self.master.fault else None
        return TableReading(min(a.time for a in axes.values()), axes, fault)

    def reference(self, angles: np.ndarray | None = None) -> ReferenceAttitude:
        """The unit's true attitude from the actual table angles (default: now) and the station."""
        return reference_attitude(self.station, self.read().angles if angles is None else angles)

    # --- motion ------------------------------------------------------------------------------------
    def move_to(self, outer: float | None = None, middle: float | None = None, inner: float | None = None, *,
                rate: float | None = None, accel: float | None = None) -> MoveResult:
        """Move the given axes to absolute angles (rad; shortest way on continuous axes) and settle."""
        goals = {}
        for name, target in zip(AXIS_NAMES, (outer, middle, inner)):
            if target is None:
                continue
            axis = self.axes[name]
            current = axis.angle()
            if axis.config.continuous:
                target = current + math.remainder(target - current, 2.0 * math.pi)
            goals[name] = target
        return self._move(goals, rate, accel)

    def move_by(self, outer: float = 0.0, middle: float = 0.0, inner: float = 0.0, *,
                rate: float | None = None, accel: float | None = None) -> MoveResult:
        """Relative move (rad) from each axis's present position, then settle."""
        goals = {}
        for name, delta in zip(AXIS_NAMES, (outer, middle, inner)):
            if delta:
                axis = self.axes[name]
                base = axis.position if axis.goal is None else axis.goal  # not the noisy reading
                goals[name] = base * axis.config.rad_per_count + delta
        return self._move(goals, rate, accel)

    @_attended
    def _move(self, goals: dict[str, float], rate: float | None, accel: float | None) -> MoveResult:
        plan = []
        for name, goal in goals.items():
            axis = self.axes[name]
            cfg = axis.config
            axis_rate = cfg.max_rate if rate is None else rate
            axis_accel = cfg.max_accel if accel is None else accel
            limits.check_position(cfg, goal)
            limits.check_rate(cfg, axis_rate)
            limits.check_accel(cfg, axis_accel)
            _check_register(axis, axis.counts(goal))
            plan.append((axis, axis.counts(goal), abs(axis_rate), axis_accel))
        started = self.master.time
        expected = 0.0
        legs = {}
        for axis, goal_counts, axis_rate, axis_accel in plan:
            self._ready(axis)
            axis.set_profile(axis_rate, axis_accel)
            expected = max(expected, profile_time((goal_counts - axis.position) * axis.config.rad_per_count,
                                                  axis_rate, axis_accel, axis.config.max_jerk))
            legs[axis.name] = _legs(axis, goal_counts)
        for leg in range(max(len(goals) for goals in legs.values())):
            moving = {name: goals[leg] for name, goals in legs.items() if leg < len(goals)}
            if leg:
                self._near({name: legs[name][leg - 1] for name in moving}, expected + 1.0)
            for name, goal_counts in moving.items():
                self.axes[name].start_move(goal_counts)
        angles = self._settle({axis.name: goal for axis, goal, _, _ in plan}, 1.5 * expected + 1.0)
        reading = self.read()
        result = reading.angles
        for name, value in angles.items():
            result[AXIS_NAMES.index(name)] = value
        return MoveResult(result, reading.time, reading.time - started)

    def _near(self, goals: dict[str, int], timeout: float) -> None:
        """Wait until each axis is within :data:`LEG_HANDOVER` of a revolution of its leg's goal."""
        def near(name: str) -> bool:
            axis = self.axes[name]
            return abs(axis.position - goals[name]) <= LEG_HANDOVER * axis.config.counts_per_rev

        self.master.wait_until(lambda: all(near(name) for name in goals), timeout,
                               lambda: "did not reach its leg of a long move",
                               lambda: next((name for name in goals if not near(name)), None))

    def _settle(self, goals: dict[str, int], timeout: float) -> dict[str, float]:
        """Wait until every axis held its position window for its settle time; mean angles then."""
        tracks = {name: {"seen": None, "since": None, "samples": []} for name in goals}

        def settled() -> bool:
            done = True
            for name, goal in goals.items():
                axis, track = self.axes[name], tracks[name]
                if track["seen"] != axis.sample_time:
                    track["seen"] = axis.sample_time
                    window = axis.counts(axis.config.position_window)
                    if axis.target_reached() and abs(axis.position - goal) <= window:
                        if track["since"] is None:
                            track["since"], track["samples"] = axis.sample_time, []
                        track["samples"].append(axis.position)
                    else:
                        track["since"] = None
                since = track["since"]
                if since is None or axis.sample_time - since < axis.config.settle_time - 1e-9:
                    done = False
            return done

        def unsettled() -> str | None:
            waiting = [name for name, track in tracks.items() if track["since"] is None]
            return (waiting or list(tracks) or [None])[0]

        settle = max(self.axes[name].config.settle_time for name in goals) if goals else 0.0
        self.master.wait_until(settled, timeout + settle, lambda: "did not settle in its position window", unsettled)
        return {name: _wrap(name, float(np.mean(track["samples"])) * self.axes[name].config.rad_per_count,
                            self.axes[name].config.continuous)
                for name, track in tracks.items()}

    @_attended
    def run_rate(self, axis_name: str, rate: float, *, accel: float | None = None) -> RateResult:
        """Profile velocity on a continuous axis (rad/s); returns once the rate is reached, judged from
        position actual over :data:`RATE_WINDOW` (a velocity actual scatters, and bit 10 depends on a
        velocity window the drive may not have), with the measured rate and its uncertainty."""
        axis = self.axes[axis_name]
        cfg = axis.config
        axis_accel = cfg.max_accel if accel is None else accel
        limits.check_continuous(cfg)
        limits.check_rate(cfg, rate)
        limits.check_accel(cfg, axis_accel)
        problem = velocity_problem(axis.setup.units, cfg, rate, "rate", c.TARGET_VELOCITY)
        if problem is not None:  # before any frame: the drive would turn at another rate
            raise limits.SoftLimitError(axis_name, "rate", problem, math.degrees(rate))
        self._ready(axis)
        axis.set_profile(cfg.max_rate, axis_accel)
        before = axis.rate()
        ramp = abs(rate - before) / axis_accel + (axis_accel / cfg.max_jerk if cfg.max_jerk else 0.0)
        axis.start_rate(round(rate / cfg.rad_per_count))
        self._ramp_begun(axis, before, rate, ramp)
        self._wait_for(ramp + 2.0 * self.master.sync_period)
        self._guard(axis, rate)
        tolerance = RATE_TOLERANCE * abs(rate) + STOPPED_RATE
        result, window = None, RATE_WINDOW
        for _ in range(RATE_TRIES):
            result = self.measure_rate(axis_name, window)
            result = RateResult(axis_name, rate, result.measured, result.uncertainty, result.window)
            if abs(result.measured - rate) + 2.0 * result.uncertainty <= tolerance:
                return result
            if abs(result.measured - rate) <= tolerance < 2.0 * result.uncertainty + abs(result.measured - rate):
                window = min(2.0 * window, RATE_WINDOW_MAX)  # the check's own scatter decides: measure longer
        raise self.master.fail(axis_name, f"rate {math.degrees(rate):g} deg/s not reached: measured "
                               f"{math.degrees(result.measured):.6f} deg/s (u = {math.degrees(result.uncertainty):.2g}) "
                               f"over {result.window:.3f} s, {RATE_TRIES} windows after the ramp")

    def _ramp_begun(self, axis: Axis, before: float, rate: float, ramp: float) -> None:
        """Wait until the axis's velocity actual has left ``before`` towards ``rate``: the ramp is timed from the
        drive's first response, not from the command (a station may answer a block of SYNC periods later; a
        simulated one stepping in 0.2 s blocks did, and its ramp was judged implausible half-way up)."""
        change = rate - before
        if abs(change) <= STOPPED_RATE:
            return
        self.master.wait_until(lambda: abs(axis.rate() - before) >= RAMP_BEGUN * abs(change), ramp + 1.0,
                               lambda: f"did not begin its ramp to {math.degrees(rate):g} deg/s",
                               lambda: axis.name)

    def _guard(self, axis: Axis, rate: float) -> None:
        """Quick-stop at once if, right after its ramp, the axis turns more than :data:`PLAUSIBLE` off ``rate``
        (rad/s) by its position actual over :data:`GUARD_WINDOW`, or by the mean of its velocity actual 0x606C
        there; each beyond three standard errors of its own estimate (a velocity actual scatters, and position
        samples stamped on arrival at a busy host carry the host's jitter: their slope's residuals show it)."""
        start = axis.sample_time
        samples: list[tuple[float, float]] = []
        velocities: list[float] = []

        def collect() -> bool:
            if not samples or axis.sample_time != samples[-1][0]:
                samples.append((axis.sample_time, axis.position * axis.config.rad_per_count))
                velocities.append(axis.rate())
            return axis.sample_time - start >= GUARD_WINDOW

        self.master.wait_until(collect, GUARD_WINDOW + 1.0, lambda: "no samples to check the motion on",
                               lambda: axis.name)
        slope, slope_u = _slope(samples)
        spread = 3.0 * float(np.std(velocities)) / math.sqrt(len(velocities))
        for measured, what, margin in ((slope, "position actual 0x6064", 3.0 * slope_u),
                                       (float(np.mean(velocities)), "velocity actual 0x606C", spread)):
            if abs(measured - rate) > PLAUSIBLE * abs(rate) + STOPPED_RATE + margin:
                self._fault_reported_since(axis, samples[-1][0])  # a drive that faulted is named for its fault
                raise self.master.fail(axis.name, f"implausible motion: {what} gives {math.degrees(measured):.4g} deg/s "
                                       f"for {math.degrees(rate):g} deg/s commanded (more than {PLAUSIBLE:.0%} off) "
                                       "after the ramp")

    def _fault_reported_since(self, axis: Axis, sample_time: float) -> None:
        """Wait for two SYNC periods of samples after ``sample_time``: a drive whose motion went wrong because it
        faulted (a drive fault, a limit switch) has reported it by then, and the wait ends raising that fault."""
        until = sample_time + 2.0 * self.master.sync_period
        self.master.wait_until(lambda: axis.sample_time >= until, 1.0, lambda: "no samples after the motion check",
                               lambda: axis.name)

    def _wait_for(self, seconds: float) -> None:
        """Let ``seconds`` of station time pass (a fault ends the wait)."""
        until = self.master.time + seconds
        self.master.wait_until(lambda: self.master.time >= until, seconds + 1.0, lambda: "station time stalled")

    @_attended
    def measure_rate(self, axis_name: str, window: float) -> RateResult:
        """The axis's rate over the next ``window`` station seconds: least-squares slope of position actual
        against its sample times (the drive's clock or the host's at reception), with its uncertainty."""
        axis = self.axes[axis_name]
        times: list[float] = []
        positions: list[float] = []

        def collect() -> bool:
            if not times or axis.sample_time != times[-1]:
                times.append(axis.sample_time)
                positions.append(axis.position * axis.config.rad_per_count)
            return len(times) >= 3 and times[-1] - times[0] >= window

        self.master.wait_until(collect, 2.0 * window + 1.0, lambda: "no samples to measure the rate on",
                               lambda: axis_name)
        t = np.array(times) - times[0]
        p = np.array(positions) - positions[0]
        design = np.column_stack([t, np.ones_like(t)])
        coef, *_ = np.linalg.lstsq(design, p, rcond=None)
        residual = p - design @ coef
        dof = max(len(t) - 2, 1)
        sigma = math.sqrt(float(residual @ residual) / dof)
        u = sigma / math.sqrt(float(((t - t.mean()) ** 2).sum())) if len(t) > 2 else math.inf
        return RateResult(axis_name, math.nan, float(coef[0]), u, float(t[-1]))

    @_attended
    def stop(self, *axis_names: str) -> None:
        """Decelerate (profile deceleration) and hold; every axis if none is named."""
        names = axis_names or AXIS_NAMES
        for name in names:
            self.axes[name].halt()
        slowest = max(abs(self.axes[n].rate()) / self.axes[n].config.max_accel for n in names)
        self.master.wait_until(lambda: all(self.axes[n].standing_still() for n in names),
                               slowest + 1.0, lambda: "did not stop",
                               lambda: next((n for n in names if not self.axes[n].standing_still()), None))

    @_attended
    def quick_stop(self) -> None:
        """Quick stop every axis (drives end in SWITCH ON DISABLED); the next command re-enables. Each axis gets
        its stop whatever the others' sends did; a failed send then latches a fault (the master's own stop)."""
        failed = []
        for name, axis in self.axes.items():
            try:
                axis.send_controlword(c.CW_QUICK_STOP)
            except Exception as exc:  # the next axis still gets its stop
                failed.append(f"{name}: {type(exc).__name__}: {exc}")
        if failed:
            raise self.master.fail(None, f"quick stop could not be sent ({'; '.join(failed)})")
        slowest = max(abs(a.rate()) / a.config.max_accel for a in self.axes.values())
        self.master.wait_until(lambda: all(a.state == PowerState.SWITCH_ON_DISABLED for a in self.axes.values()),
                               slowest + STATE_TIMEOUT, lambda: "quick stop did not end in SWITCH ON DISABLED")

    @_attended
    def home(self) -> TableReading:
        """Run each drive's homing method (station file) and restart the multi-turn counts."""
        for axis in self.axes.values():
            self._ready(axis)
            axis.start_homing()
        # a switch search may cover a whole revolution at the switch speed, then the zero search (1/4 of it)
        timeout = max(2.0 * 2.0 * math.pi / a.config.homing_rate for a in self.axes.values()) + 2.0
        self.master.wait_until(lambda: all(a.target_reached() for a in self.axes.values()), timeout,
                               lambda: "homing not attained",
                               lambda: next((n for n, a in self.axes.items() if not a.target_reached()), None))
        for axis in self.axes.values():
            axis.send_controlword(c.CW_ENABLE_OPERATION)  # bit 4 low: homing over, next set-point can rise
            axis.rebase()
        # CiA 402: once homed, position actual equals the home offset 0x607C (read or written at connect)
        self._settle({name: axis.home_offset for name, axis in self.axes.items()}, STATE_TIMEOUT)
        return self.read()

    def status(self) -> TableReading:
        """The drives as they are, read over SDO (statusword, mode, position and velocity actual): no NMT
        command, no controlword, no configuration, so nothing on the bus changes state. Works on a table
        opened with ``start=False``."""
        axes = {}
        for name, axis in self.axes.items():
            word = axis.read(c.STATUSWORD)
            raw = axis.read(c.POSITION_ACTUAL)
            try:
                units = drive_units(axis.probe, axis.config.counts_per_rev)
                velocity = units.velocity_counts(axis.read(c.VELOCITY_ACTUAL))
                angle = units.position_counts(raw) * axis.config.rad_per_count
            except ValueError:  # units the bench does not honour: no angle or rate to show
                velocity = angle = math.nan
            axes[name] = AxisReading(name, _wrap(name, angle, axis.config.continuous), angle,
                                     velocity * axis.config.rad_per_count, PowerState.decode(word).name, word,
                                     self.master.time)
        return TableReading(self.master.time, axes, str(self.master.fault) if self.master.fault else None)

    def drive_identities(self) -> dict[str, dict]:
        """Each axis's drive as read at connect: 0x1018 (vendor, product, revision, serial) and the EDS/DCF it was
        described by with its SHA-256 (for the record's equipment; a resume checks them, :meth:`check_drives`)."""
        return {name: dict(axis.setup.identity) for name, axis in self.axes.items()}

    def check_drives(self, expected: dict[str, dict]) -> None:
        """Refuse (ConfigError naming axis and field) drives other than ``expected`` (:meth:`drive_identities` of
        the campaign's start): a resumed campaign goes on with the drives it started with."""
        found = self.drive_identities()
        differs = [f"{name}.{key} {found.get(name, {}).get(key)!r} (the campaign's: {value!r})"
                   for name, fields in expected.items() for key, value in fields.items()
                   if found.get(name, {}).get(key) != value]
        if differs:
            raise ConfigError(self.master.station.source, "turntable drives", "the drives the campaign started "
                              "with; these differ in " + ", ".join(differs))

    def reset(self) -> None:
        """After a fault: restart the bus from NMT reset communication and re-enable every axis."""
        self.master.clear_fault()
        self.start()

    def _ready(self, axis: Axis) -> None:
        if self.master.fault is not None:
            raise self.master.latched()
        if axis.state != PowerState.OPERATION_ENABLED:
            axis.enable()


def _legs(axis: Axis, goal: int) -> list[int]:
    """The set-points of a move: one on a linear drive; on a modulo drive (shortest way) legs of at most
    :data:`MODULO_LEG` of a revolution, each handed over before the axis stops, so a move of half a
    revolution or more still turns the way it was told."""
    distance = goal - axis.position
    if axis.setup.modulus is None:  # displacements: each leg within INT32
        count = max(1, math.ceil(abs(axis.setup.units.position_value(distance)) / LINEAR_LEG))
        return [axis.position + round(distance * k / count) for k in range(1, count)] + [goal]
    count = max(1, math.ceil(abs(distance) / (MODULO_LEG * axis.config.counts_per_rev)))
    return [axis.position + round(distance * k / count) for k in range(1, count)] + [goal]


def _check_register(axis: Axis, goal: int) -> None:
    """Refuse, before any frame, a target a linear drive's INT32 position register cannot hold (a continuous axis
    gets there by displacements instead: :meth:`Axis.relative`)."""
    if axis.relative(goal):
        return
    try:
        axis.register_target(goal)
    except ValueError as exc:
        raise limits.SoftLimitError(axis.name, "target", "a move that stays inside the drive's INT32 position "
                                    "register (home the axis to bring its count back to zero)",
                                    float(exc.args[0])) from None


def _wrap(name: str, angle: float, continuous: bool) -> float:
    if not continuous:
        return angle
    if name == "outer":  # heading convention, [0, 2 pi)
        return angle % (2.0 * math.pi)
    return -math.remainder(-angle, 2.0 * math.pi)  # (-pi, pi]


def _slope(samples: list[tuple[float, float]]) -> tuple[float, float]:
    """Least-squares slope of (time, value) samples and its standard uncertainty from the residuals (0 with fewer
    than three samples: two define the slope exactly)."""
    t, y = np.asarray(samples, dtype=float).T
    t = t - t.mean()
    sxx = float(np.dot(t, t))
    slope = float(np.dot(t, y - y.mean())) / sxx
    if len(t) < 3:
        return slope, 0.0
    residuals = y - y.mean() - slope * t
    return slope, math.sqrt(float(np.dot(residuals, residuals)) / (len(t) - 2) / sxx)
