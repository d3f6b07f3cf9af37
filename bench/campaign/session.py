"""What a procedure script works with: the station's table and unit in the bench's units (degrees,
°/s, unit seconds), keyed steps and declared measurements through the engine, its parameters."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from bench.sgunit.raw_window import RawWindow
from bench.campaign.supervisor import Supervisor
from bench.campaign.unit_stream import UnitStream
from bench.engine.engine import StepContext
from bench.engine.events import Measurement
from bench.engine.measurements import Spec
from bench.parameters import Values
from bench.errors import ProcedureError
from bench.records.record import Record
from bench.sgunit.driver import UnitDriver
from bench.sgunit.messages import Attitude, RawData, Stage
from bench.station import Station
from bench.turntable.table import Turntable

ATTITUDE_RATE_HZ = 10
"""The unit's attitude output during a campaign (its power-on default)."""


@dataclass(frozen=True)
class MeanAttitude:
    """Circular means of the unit's outputs over a window, degrees."""

    heading_deg: float
    pitch_deg: float
    roll_deg: float
    samples: int
    stage: int


@dataclass(frozen=True)
class Position:
    """Where a move settled: the table's mean actual angles and the unit's true attitude there, degrees."""

    angles_deg: tuple[float, float, float]
    """(outer, middle, inner)."""
    reference: dict[str, float]
    """heading_deg, pitch_deg, roll_deg and their standard uncertainties u_heading_deg, … (k = 1)."""


@dataclass
class Session:
    station: Station
    table: Turntable
    unit: UnitDriver
    record: Record
    ctx: StepContext
    params: Values | None = None
    """The parameters of the procedure (or of the part of a composition) this session serves."""
    supervisor: Supervisor | None = None
    """The campaign's fault supervisor: asked before and after every wait and window."""
    stream: UnitStream | None = None
    """The unit's attitude as this campaign reads it (shared by the parts of a composition)."""

    def __post_init__(self) -> None:
        if self.stream is None:
            self.stream = UnitStream(self.unit)

    def guard(self) -> None:
        """Raise if the run is aborting, the station has a fault or the record's disk is nearly full (call it
        around every window)."""
        self.ctx.check()
        self.record.check_space()
        if self.supervisor is not None:
            self.supervisor.check()

    def step(self, key: str, take: Callable[[], Any], *, repeat: bool = False) -> Any:
        """A keyed step (:meth:`StepContext.step`): skipped and its recorded result returned when recorded.

        A step's first wait or window counts from when the step starts (the newest unit time seen), the
        following ones from the end of the step's previous event: the timeline of a measurement is its step's
        (a step may also start after a resume, at any time)."""
        def fresh() -> Any:
            self.stream.anchor = None
            return take()
        return self.ctx.step(key, fresh, repeat=repeat)

    def measure(self, spec: Spec, value: float, **options: Any) -> Measurement:
        """Take the declared measurement ``spec`` (its limits read from this session's parameters)."""
        return self.ctx.measure(spec, value, parameters=self.params, **options)

    def part(self, params: Values) -> Session:
        """This session for one part of a composition, with that part's parameters."""
        return dataclasses.replace(self, params=params)

    def move_to(self, outer: float | None = None, middle: float | None = None, inner: float | None = None, *,
                rate_deg_s: float | None = None) -> Position:
        """Move the given axes to absolute angles (degrees; shortest way on continuous axes; at most
        ``rate_deg_s``, default the station's) and settle."""
        moved = self.table.move_to(*(None if a is None else math.radians(a) for a in (outer, middle, inner)),
                                   rate=None if rate_deg_s is None else math.radians(rate_deg_s))
        self._caught_up()
        return Position(tuple(float(a) for a in np.degrees(moved.angles)),
                        {k: float(v) for k, v in self.table.reference(moved.angles).as_degrees().items()})

    def angles_deg(self) -> tuple[float, float, float]:
        """The table's actual (outer, middle, inner) now, degrees."""
        return tuple(float(a) for a in np.degrees(self.table.read().angles))

    def run_rate(self, axis: str, rate_deg_s: float) -> float:
        """Turn ``axis`` at the rate nearest ``rate_deg_s`` that is a whole number of encoder counts per
        second (what the drive can hold exactly); returns that rate, °/s."""
        per_count = self.station.turntable.axes[axis].rad_per_count
        commanded = round(math.radians(rate_deg_s) / per_count) * per_count
        self.table.run_rate(axis, commanded)
        self._caught_up()
        return math.degrees(commanded)

    def stop(self, axis: str) -> None:
        self.table.stop(axis)
        self._caught_up()

    def _caught_up(self) -> None:
        """After a table command: waits and windows count from the unit time the bench has caught up to,
        which is after the table's change on the unit's time line too."""
        self.stream.anchor = self.unit.catch_up()

    def now(self) -> float:
        """The newest unit time the bench has seen, s (data time: it moves only as the unit's data arrives)."""
        return self.unit.clock.now() or 0.0

    def wait(self, seconds: float) -> None:
        """Wait ``seconds`` of unit time from the end of the procedure's previous event on the unit's stream
        (:mod:`bench.campaign.unit_stream`), checking for an abort as it goes."""
        self.guard()
        self.stream.skip_to(self.stream.start() + seconds, self.guard)
        self._verify_table()

    def restart_and_align(self, limit_s: float) -> None:
        """Power-cycle the unit and wait for its alignment to finish, at most ``limit_s`` of unit time; the
        next wait or window counts from the unit's first operational output.

        Output from before the restart may still be on its way (stage OPERATIONAL already): the
        alignment counts only once the unit has been seen back in its first stage.
        """
        self.guard()
        self.stream.open()
        self.unit.restart()
        cycles = getattr(self.unit, "power_cycles", None)  # a unit restarted by its power source
        if cycles:
            self.ctx.log(f"power cycle ({cycles[-1].source}): the unit was off {cycles[-1].off_s:.2f} s of wall "
                         f"time from {cycles[-1].off_at:.3f} (Unix time)")
        end = self.now() + limit_s
        restarted = False
        while True:
            self.guard()
            message = self.stream.next()
            restarted = restarted or message.stage == Stage.COARSE_ALIGNMENT
            if restarted and message.stage >= Stage.OPERATIONAL:
                break
            if message.time_s > end:
                raise ProcedureError(f"the unit did not finish its alignment within {limit_s:g} s of unit time")
        self.stream.anchor = message.time_s
        self._verify_table()  # the unit aligned on a table that stayed still and fault-free throughout

    def average(self, seconds: float) -> MeanAttitude:
        """The unit's heading, pitch and roll averaged over ``seconds`` of unit time from the end of the
        procedure's previous event; a fault anywhere on the station before, during or at the end of the
        window raises instead."""
        self.guard()
        window = self.stream.window(self.stream.start(), seconds, self.guard)
        self._verify_table()
        if not window:
            raise ProcedureError("the unit sent no attitude during the averaging window")
        return MeanAttitude(circular_mean_deg([m.heading_deg for m in window]) % 360.0,
                            float(np.mean([m.pitch_deg for m in window])),
                            circular_mean_deg([m.roll_deg for m in window]), len(window), window[-1].stage)

    def _verify_table(self) -> None:
        """The end of a measurement window: no fault, and every drive still answering."""
        self.ctx.check()
        if self.supervisor is not None:
            self.supervisor.verify_table()

    def capture_raw(self, seconds: float, rate_hz: int = 10) -> RawWindow:
        """The unit's raw data over the next ``seconds`` of unit time, ``rate_hz`` periods a second.

        Raw output is switched on for the window only (the attitude output stays on), and off
        again afterwards, also on an abort.
        """
        stream = self.stream_raw(seconds, seconds, rate_hz)
        try:
            return next(stream)
        finally:
            stream.close()

    def stream_raw(self, seconds: float, chunk_s: float, rate_hz: int = 10) -> Iterator[RawWindow]:
        """Like :meth:`capture_raw`, cut into consecutive windows of ``chunk_s`` with no period lost
        between them (raw output stays on), so a long record can be checkpointed as it goes.
        """
        self.guard()
        self.unit.set_output(attitude_rate_hz=ATTITUDE_RATE_HZ, raw_rate_hz=rate_hz)
        try:
            with self.unit.subscribe([RawData]) as subscription:
                start = self.now()
                cut, window = min(start + chunk_s, start + seconds), []
                while True:
                    message = subscription.get(timeout=30.0)
                    if message.time_s - message.period_us * 1e-6 < start - 1e-6:
                        continue  # a period that began before the record
                    if message.time_s > cut + 1e-6:
                        if subscription.dropped:
                            raise ProcedureError(f"{subscription.dropped} raw periods were lost (subscriber too slow)")
                        self._verify_table()
                        self.stream.drain()
                        yield RawWindow.from_messages(window)
                        if cut >= start + seconds - 1e-6:
                            return
                        cut, window = min(cut + chunk_s, start + seconds), []
                    window.append(message)
                    if len(window) % 100 == 0:
                        self.guard()
        finally:
            self.unit.set_output(attitude_rate_hz=ATTITUDE_RATE_HZ)
            self.stream.anchor = None  # the raw window began at the newest time seen: the next wait counts from now


def circular_mean_deg(angles: list[float]) -> float:
    radians = np.radians(angles)
    return math.degrees(math.atan2(np.sin(radians).mean(), np.cos(radians).mean()))


def wrap_deg(angle: float) -> float:
    """An angle difference in (-180, 180]."""
    wrapped = math.remainder(angle, 360.0)
    return 180.0 if wrapped == -180.0 else wrapped
