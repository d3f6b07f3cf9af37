"""The one place a campaign's faults go: the first one stops the table and ends the run, with its cause.

Table, unit and engine report here. The first fault anywhere — a latched table fault (EMCY, drive
fault, heartbeat loss, following error, limit switch, a rebooted drive, an SDO time-out), a failed
serial link (silence, a lost port), a procedure that failed, an operator's abort — quick-stops
every axis at once (the CAN master's ``trip``, which sends the quick-stop controlword to every drive
from the thread that saw the fault), aborts the engine with that cause, and is kept as the
campaign's cause: later faults are consequences and change nothing. A campaign with a fault never
finishes: it ends unfinished (exit 2), its record resumable.

The procedure side asks :meth:`check` before and after every measurement window (``Session`` does),
and :meth:`verify_table` after one, so a fault during an alignment or an average can never pass.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from bench.engine.events import Event, LogLine, State, StateChanged
from bench.errors import BenchError
from bench.sgunit.errors import UnitError
from bench.turntable.errors import TurntableFault


FRESH_CYCLES = 2
"""SYNC cycles the master must complete after a window before the table is judged fault-free for it."""


@dataclass(frozen=True)
class Fault:
    """Why a campaign stopped: where the fault came from, what it was, and when."""

    source: str
    """``table``, ``unit``, ``procedure`` or ``operator``."""
    cause: str
    station_time: float | None
    wall_time: float

    def __str__(self) -> str:
        return f"{self.source} fault: {self.cause}" if self.source in ("table", "unit") else self.cause


class CampaignFault(BenchError):
    """Raised inside the procedure once the campaign has a fault: nothing measured after it counts."""

    def __init__(self, fault: Fault) -> None:
        super().__init__(str(fault))
        self.fault = fault


class Supervisor:
    """Watches one open station for one campaign (see the module docstring)."""

    def __init__(self, table, unit, publish: Callable[[Event], None]) -> None:  # noqa: ANN001
        self.table = table
        self.unit = unit
        self._publish = publish
        self._abort: Callable[[str], None] | None = None
        self._lock = threading.Lock()
        self.fault: Fault | None = None
        table.master.add_fault_listener(self._table_fault)
        unit.add_fault_listener(self._unit_fault)

    def attach(self, abort: Callable[[str], None]) -> None:
        """The engine's abort, called (on a thread of its own) with the first fault's cause."""
        self._abort = abort

    def on_event(self, event: Event) -> None:
        """An engine subscriber: an abort the engine began (operator, failed procedure) is a cause too."""
        if isinstance(event, StateChanged) and event.state is State.ABORTING:
            operator = event.detail.startswith(("aborted by the operator", "stopped by the operator"))
            self.report("operator" if operator else "procedure", event.detail or "aborted", abort=False)

    def report(self, source: str, cause: str, *, abort: bool = True) -> Fault:
        """Record ``cause`` if it is the first; the first quick-stops every axis and aborts the run."""
        with self._lock:
            if self.fault is not None:
                return self.fault
            self.fault = Fault(source, cause, self._station_time(), time.time())
        self._publish(LogLine("error", f"campaign stopped: {self.fault}"))
        if source != "table":  # a table fault has already sent the quick stop: it is the master's trip
            self.table.master.trip(None, f"{source}: {cause}" if source == "unit" else cause)
        if abort and self._abort is not None:  # never block the reporting thread (the SYNC or serial one)
            threading.Thread(target=self._abort, args=(str(self.fault),), name="bench-abort", daemon=True).start()
        return self.fault

    def cause(self) -> str:
        """The first fault and what the drives confirmed of its quick stop ("quick stop sent to 3 axes, 3 confirmed
        at rest", or "bus gone: …"): the record claims no stop the bus did not carry."""
        stop = self.table.master.stop_report()
        return f"{self.fault}; {stop}" if stop else str(self.fault)

    def check(self) -> None:
        """Raise :class:`CampaignFault` if the campaign has a fault, or the table or unit has one latched."""
        latched = self.table.master.fault
        if latched is not None:
            self._table_fault(latched)
        if self.unit.failure is not None:
            self._unit_fault(self.unit.failure)
        if self.fault is not None:
            raise CampaignFault(self.fault)

    def verify_table(self) -> None:
        """After a measurement window: the master has sampled the drives after the window's end (two
        fresh SYNC cycles, so a fault up to that end has reached it), and every drive still answers over
        SDO (its error register 0x1001 is read), so a drive that stopped answering — invisible in the
        PDOs — ends the campaign too."""
        self.check()
        try:
            self.table.master.wait_cycles(FRESH_CYCLES)
        except TurntableFault:
            pass  # latched: check() names it
        self.check()
        for name, axis in self.table.axes.items():
            try:
                register = axis.read(0x1001)
            except TurntableFault as exc:
                self.report("table", f"axis {name}: {exc.cause}")
                break
            if register:
                self.report("table", f"axis {name}: error register 0x{register:02X} set")
                break
        self.check()

    def _table_fault(self, fault: TurntableFault) -> None:
        self.report("table", str(fault))

    def _unit_fault(self, error: UnitError) -> None:
        self.report("unit", str(error))

    def _station_time(self) -> float | None:
        try:
            return float(self.table.time)
        except Exception:  # a dead master has no time; the wall time still says when
            return None
