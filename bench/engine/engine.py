"""Runs one procedure on a worker thread, with explicit states, pause at step boundaries and abort.

States: idle -> running <-> pausing -> paused -> running ... -> finished | failed; abort from any
live state goes through aborting to failed, a safe stop through stopping to failed. Pause waits for
the end of the current step; so does a safe stop, which then ends the run without a quick stop. Abort
calls the station's quick stop at once, from the caller's thread, and the procedure stops at its
next step boundary or check; a procedure that fails with an exception is quick-stopped the same way
before its clean-up (a table must never be left turning). The first cause of an abort is the one the
run ends with. Clean-up always runs, whatever the end.
"""

from __future__ import annotations

import threading
import time
import traceback
from collections.abc import Callable, Mapping
from typing import Any, Protocol

from bench.engine.events import (
    EventBus, LogLine, Measurement, Progress, State, StateChanged, StepFinished, StepStarted, verdict,
)
from bench.engine.measurements import Spec
from bench.parameters import Values
from bench.errors import ProcedureError

Procedure = Callable[["StepContext", Values], None]


class Aborted(Exception):
    """Raised inside the procedure at the first boundary after an abort."""


class Stopped(Aborted):
    """Raised inside the procedure at the first step boundary after a safe stop."""


class StepStore(Protocol):
    """Where finished steps are kept (a campaign's :class:`~bench.records.record.Record`)."""

    finished: Mapping[str, dict[str, Any]]

    def add(self, key: str, result: dict[str, Any]) -> None: ...


class MemoryStore:
    """Steps kept in memory only (a run without a record)."""

    def __init__(self) -> None:
        self.finished: dict[str, dict[str, Any]] = {}

    def add(self, key: str, result: dict[str, Any]) -> None:
        self.finished[key] = {"key": key, **result}


class StepContext:
    """What a procedure sees of the engine: keyed steps, measurements, log lines, abort checks.

    A step is keyed; one already in the store (a resumed campaign) is not taken again, and
    counts as done. The plan (every key the procedure will take) makes the total exact from the
    start and after a resume; a step outside the plan is a ProcedureError.
    """

    def __init__(self, engine: Engine, store: StepStore) -> None:
        self._engine = engine
        self.store = store
        self.plan_keys: list[str] = []
        self.total_steps = 0
        self.done_steps = 0
        self.measurements: list[Measurement] = [m for entry in store.finished.values()
                                                for m in map(Measurement.from_dict, entry.get("measurements", ()))]
        """Every measurement of the campaign: those of steps recorded before, then this attempt's."""
        self._step: str | None = None
        self._taken: list[Measurement] | None = None
        self._unit_spent = 0.0
        self._wall_spent = 0.0
        self._ran = 0

    def plan(self, keys: list[str]) -> None:
        """The steps the procedure will take, in order (the engine calls it with the procedure's ``plan(p)``)."""
        if len(set(keys)) != len(keys):
            raise ProcedureError(f"the plan names a step twice: {sorted(k for k in keys if keys.count(k) > 1)[0]!r}")
        self.plan_keys = list(keys)
        self.total_steps = len(keys)
        self.done_steps = sum(1 for key in keys if key in self.store.finished)
        self._publish_progress("")

    def pending(self, keys: list[str]) -> list[str]:
        """Those of ``keys`` not recorded yet (for work that spans steps, e.g. one raw stream)."""
        return [key for key in keys if key not in self.store.finished]

    def step(self, key: str, take: Callable[[], Any], *, repeat: bool = False) -> Any:
        """Take step ``key``: ``take()`` returns its result (a dict), recorded with the measurements taken in it.

        A recorded step is not taken again: its recorded result is returned. A ``repeat`` step
        (positioning the table, aligning, analysing what is recorded) runs at every attempt, records
        nothing and returns what ``take()`` returns. Pause and abort take effect before a step starts,
        never inside it.
        """
        if key not in self.plan_keys:
            raise ProcedureError(f"step {key!r} is not in the procedure's plan")
        if not repeat and key in self.store.finished:
            return self.store.finished[key]
        if self._step is not None:
            raise ProcedureError(f"step {key!r} started inside step {self._step!r}")
        self._engine._boundary()
        index = self.done_steps
        self._engine.bus.publish(StepStarted(key, index))
        unit_start, wall_start = self._engine.unit_clock(), time.monotonic()
        self._step, self._taken = key, []
        try:
            result = take()
            if not repeat:
                if result is not None and not isinstance(result, dict):
                    raise ProcedureError(f"step {key!r} returned {type(result).__name__}, not a dict to record")
                self.store.add(key, {**(result or {}), "measurements": [m.to_dict() for m in self._taken]})
        finally:
            self._step, self._taken = None, None
        self._unit_spent += self._engine.unit_clock() - unit_start
        self._wall_spent += time.monotonic() - wall_start
        self._ran += 1
        self.done_steps += 1
        self._engine.bus.publish(StepFinished(key, index))
        self._publish_progress(key)
        return result if repeat else self.store.finished[key]

    def check(self) -> None:
        """Raise :class:`Aborted` if the run is being aborted (call it inside long waits)."""
        if self._engine.state is State.ABORTING:
            raise Aborted()

    def measure(self, name: str | Spec, value: float, unit: str = "", low: float | None = None,
                high: float | None = None, *, parameters: Any = None, uncertainty: float | None = None,
                expanded_uncertainty: float | None = None, distribution: Any = None, **names: Any) -> Measurement:
        """Take a measurement (a declared :class:`Spec`, or ad hoc by name, unit and limits): its verdict is
        decided here, it is published, and kept with the step it is taken in."""
        spec = name if isinstance(name, Spec) else Spec(name, unit)
        measurement = spec.take(value, parameters, step=self._step, uncertainty=uncertainty,
                                expanded_uncertainty=expanded_uncertainty, distribution=distribution, low=low,
                                high=high, **names)
        if self._taken is not None:
            self._taken.append(measurement)
        self.measurements.append(measurement)
        self._engine.bus.publish(measurement)
        return measurement

    @property
    def verdict(self) -> str:
        """The campaign's verdict, from all its measurements."""
        return verdict(self.measurements)

    def log(self, text: str, level: str = "info") -> None:
        self._engine.bus.publish(LogLine(level, text))

    def _publish_progress(self, phase: str) -> None:
        left = self.total_steps - self.done_steps
        unit_left = wall_left = None
        if self._ran:
            unit_left = self._unit_spent / self._ran * left
            wall_left = self._wall_spent / self._ran * left
        self._engine.bus.publish(Progress(self.done_steps, self.total_steps, unit_left, wall_left, phase))


class Engine:
    """One run of one procedure."""

    def __init__(self, procedure: Procedure, parameters: Values | dict[str, Any], *, bus: EventBus | None = None,
                 quick_stop: Callable[[], None] | None = None, cleanup: Callable[[], None] | None = None,
                 unit_clock: Callable[[], float] = time.monotonic, store: StepStore | None = None) -> None:
        self.procedure = procedure
        self.parameters = parameters
        self.bus = bus or EventBus()
        self.unit_clock = unit_clock
        self._quick_stop = quick_stop
        self._cleanup = cleanup
        self._state = State.IDLE
        self._cond = threading.Condition()
        self._thread = threading.Thread(target=self._run, name="bench-procedure", daemon=True)
        self._no_quick_stop_running = threading.Event()
        self._no_quick_stop_running.set()
        self._ended = threading.Event()
        self._abort_cause: str | None = None
        self.error: BaseException | None = None
        self.detail = ""
        """Why the run is in its state (the last StateChanged's detail), e.g. "stopped by the operator"."""
        self.context = StepContext(self, store if store is not None else MemoryStore())

    @property
    def state(self) -> State:
        return self._state

    def start(self) -> None:
        with self._cond:
            if self._state is not State.IDLE:
                raise RuntimeError(f"a run starts once (it is {self._state.value})")
            self._set(State.RUNNING)
        self._thread.start()

    def pause(self) -> None:
        """Ask to pause at the end of the current step."""
        with self._cond:
            if self._state is State.RUNNING:
                self._set(State.PAUSING)

    def resume(self) -> None:
        with self._cond:
            if self._state in (State.PAUSING, State.PAUSED):
                self._set(State.RUNNING)

    def stop(self) -> None:
        """Safe stop: let the current step finish, then end the run (clean-up runs, no quick stop)."""
        with self._cond:
            if self._state in (State.RUNNING, State.PAUSING, State.PAUSED):
                self._set(State.STOPPING)

    def abort(self, cause: str = "aborted by the operator") -> None:
        """Quick-stop the station now; the procedure stops at its next boundary; clean-up runs.

        ``cause`` is why (a fault's description for a supervisor's abort); the first abort's cause is
        the one the run ends with. A second abort while the first is still stopping the table sends the
        quick stop again.
        """
        with self._cond:
            if self._state is State.ABORTING:
                again = True
            elif self._state in (State.RUNNING, State.PAUSING, State.PAUSED, State.STOPPING):
                again = False
                self._abort_cause = cause
                self._no_quick_stop_running.clear()
                self._set(State.ABORTING, cause)
            else:
                return
        if again:
            self._send_quick_stop()
            return
        try:
            self._send_quick_stop()
        finally:
            self._no_quick_stop_running.set()

    def wait(self, timeout: float | None = None) -> State:
        """Block until the run has ended, clean-up included (or ``timeout``); return its state.

        Waits on an event in short slices rather than ``Thread.join``: on CPython 3.11 a join
        interrupted by Ctrl-C returns at once when called again, before the thread has ended.
        """
        deadline = None if timeout is None else time.monotonic() + timeout
        while not self._ended.is_set():
            remaining = 0.2 if deadline is None else min(0.2, deadline - time.monotonic())
            if remaining <= 0:
                break
            self._ended.wait(remaining)
        return self._state

    @property
    def ended(self) -> bool:
        """The procedure thread has returned and the run's final state is set."""
        return self._ended.is_set()

    def _send_quick_stop(self) -> None:
        try:
            if self._quick_stop is not None:
                self._quick_stop()
        except Exception as exc:  # the stop still happened or the fault says why; the run ends anyway
            self.bus.publish(LogLine("error", f"quick stop: {type(exc).__name__}: {exc}"))

    def _boundary(self) -> None:
        """A step boundary: become paused while asked to, raise Aborted when aborting."""
        with self._cond:
            if self._state is State.PAUSING:
                self._set(State.PAUSED)
            while self._state is State.PAUSED:
                self._cond.wait()
            if self._state is State.ABORTING:
                raise Aborted()
            if self._state is State.STOPPING:
                raise Stopped()

    def _run(self) -> None:
        end, detail = State.FINISHED, ""
        try:
            self.procedure(self.context, self.parameters)
        except Stopped:
            end, detail = State.FAILED, "stopped by the operator"
        except Aborted:
            end, detail = State.FAILED, "aborted by the operator"
        except Exception as exc:  # the run fails; the record keeps why; the table is quick-stopped
            self.error = exc
            end, detail = State.FAILED, f"{type(exc).__name__}: {exc}"
            if self._abort_cause is not None:  # the step ended by the abort itself (a move cut short): no new cause
                self.bus.publish(LogLine("warning", f"the step in progress ended by the abort: {detail}"))
            else:  # one line for the operator; the traceback for the record (events.jsonl)
                self.bus.publish(LogLine("error", detail))
                self.bus.publish(LogLine("debug", "".join(traceback.format_exception(exc)).rstrip()))
            self.abort(detail)
        finally:
            # the procedure may see the abort before the quick stop has done: the station is not
            # cleaned up (or closed by the caller) under a table still stopping
            self._no_quick_stop_running.wait()
            self._run_cleanup()
        with self._cond:
            if self._abort_cause is not None:
                end, detail = State.FAILED, self._abort_cause
            self._set(end, detail)
        self._ended.set()

    def _run_cleanup(self) -> None:
        if self._cleanup is None:
            return
        try:
            self._cleanup()
        except Exception as exc:
            self.bus.publish(LogLine("error", f"clean-up failed: {type(exc).__name__}: {exc}"))

    def _set(self, state: State, detail: str = "") -> None:
        self._state = state
        self.detail = detail
        self._cond.notify_all()
        self.bus.publish(StateChanged(state, detail))
