"""The idle station: its table and unit held open on a worker thread of their own, between campaigns.

Every command (open, jog, home, output rates, close) is queued to that thread and answered by a
signal; the GUI thread only ever reads what the drivers have already received. A campaign opens
the station itself, so the window closes this connection before one starts and opens it again
after. A simulated station is paced at ``speed`` times real time here (default 1x: what an
operator watches), where a campaign runs it unthrottled.
"""

from __future__ import annotations

import contextlib
import math
import queue
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import can
from PyQt6.QtCore import QObject, pyqtSignal

from bench.station.diagnose import can_open_failure
from bench.checked_toml import ConfigError
from bench.errors import BenchError
from bench.sgunit.errors import UnitError
from bench.station import load_station
from bench.backends import open_station
from bench.turntable import TurntableFault
from bench.turntable.limits import check_position

IDLE_ATTITUDE_HZ = 10
IDLE_RAW_HZ = 100


class StationUnavailable(BenchError):
    """The station's bus cannot be opened; the message says which, why and what to try."""


class StationConnection(QObject):
    opened = pyqtSignal(object, object, object)
    """(table, unit, identity)"""
    closed = pyqtSignal()
    error = pyqtSignal(str)
    busy = pyqtSignal(str)
    """What the station is doing ("" when it is free for the next command)."""
    done = pyqtSignal(str)
    unavailable = pyqtSignal(str)
    """The station could not be opened: why (a CAN interface names its bus, channel and likely cause)."""

    def __init__(self, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.table: Any = None
        self.unit: Any = None
        self.identity: Any = None
        self.station_path: Path | None = None
        self._listeners: list[Callable[[Any, Any], None]] = []
        self._stack: contextlib.ExitStack | None = None
        self._queue: queue.Queue[tuple[str, Callable[[], str | None]] | None] = queue.Queue()
        self._thread = threading.Thread(target=self._serve, name="bench-gui-station", daemon=True)
        self._thread.start()

    @property
    def is_open(self) -> bool:
        return self.table is not None

    def add_unit_listener(self, attach: Callable[[Any, Any], None]) -> None:
        """``attach(table, unit)`` on the station thread each time the station opens."""
        self._listeners.append(attach)

    # --- commands (any thread; answered by signals) ------------------------------------------------
    def open(self, station_path: Path, *, sim_unit: Path | None = None, speed: float = 1.0,
             raw_rate_hz: int = IDLE_RAW_HZ) -> None:
        def do() -> str:
            self._close()
            station = load_station(station_path)
            stack = contextlib.ExitStack()
            try:
                table, unit = open_station(station, stack, sim_unit=sim_unit, speed=speed)
                identity = unit.identity()
                unit.set_output(attitude_rate_hz=IDLE_ATTITUDE_HZ, raw_rate_hz=raw_rate_hz)
            except (can.CanError, OSError) as exc:  # the unit's port errors are UnitErrors: this is the bus
                stack.close()
                text = can_open_failure(station, exc)
                self.unavailable.emit(text)
                raise StationUnavailable(text) from None
            except BaseException as exc:
                stack.close()
                self.unavailable.emit(str(exc) or type(exc).__name__)
                raise
            self._stack, self.table, self.unit, self.identity = stack, table, unit, identity
            self.station_path = Path(station_path)
            for attach in self._listeners:
                attach(table, unit)
            self.opened.emit(table, unit, identity)
            return f"station {station_path} open: unit {identity.serial_number}"
        self._submit("opening the station", do)

    def close(self) -> None:
        def do() -> None:
            if self._close():
                return "station closed"
            return None
        self._submit("closing the station", do)

    def jog(self, axis: str, delta_deg: float) -> None:
        """Move one axis by ``delta_deg`` (checked against its soft limits first)."""
        table = self._require()
        config = table.axes[axis].config
        base = table.axes[axis].angle()
        check_position(config, base + math.radians(delta_deg))  # SoftLimitError (a ConfigError) at once

        def do() -> str:
            result = self._require().move_by(**{axis: math.radians(delta_deg)})
            return f"{axis} moved by {delta_deg:+g} deg in {result.duration:.2f} s"
        self._submit(f"jogging {axis} by {delta_deg:+g} deg", do)

    def home(self) -> None:
        self._require()

        def do() -> str:
            reading = self._require().home()
            return "homed: " + ", ".join(f"{n} {math.degrees(a.angle):.4f} deg" for n, a in reading.axes.items())
        self._submit("homing", do)

    def reset(self) -> None:
        """After a fault or a quick stop: restart the bus and re-enable the axes."""
        self._require()
        self._submit("resetting the table", lambda: (self._require().reset(), "table reset and enabled")[1])

    def set_output(self, attitude_rate_hz: int, raw_rate_hz: int) -> None:
        self._require()

        def do() -> str:
            self.unit.set_output(attitude_rate_hz=attitude_rate_hz, raw_rate_hz=raw_rate_hz)
            return f"unit output: attitude {attitude_rate_hz} Hz, raw {raw_rate_hz} Hz"
        self._submit("setting the unit's output", do)

    def shutdown(self, timeout: float = 10.0) -> None:
        """Close the station and end the worker thread (on exit)."""
        self._queue.put(None)
        self._thread.join(timeout)

    # --- station thread ----------------------------------------------------------------------------
    def _require(self) -> Any:
        if self.table is None:
            raise ConfigError("station", "connection", "an open station (press Connect)")
        return self.table

    def _submit(self, what: str, action: Callable[[], str | None]) -> None:
        self._queue.put((what, action))

    def _serve(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                self._close()
                return
            what, action = item
            self.busy.emit(what)
            try:
                message = action()
                if message:
                    self.done.emit(message)
            except (ConfigError, StationUnavailable) as exc:
                self.error.emit(str(exc))
            except (UnitError, TurntableFault, can.CanError, OSError, TimeoutError) as exc:
                self.error.emit(f"{what}: {exc}")
            except Exception as exc:  # reported, never a traceback dialog
                self.error.emit(f"{what}: {type(exc).__name__}: {exc}")
            finally:
                self.busy.emit("")

    def _close(self) -> bool:
        stack, self._stack = self._stack, None
        if stack is None:
            return False
        self.table = self.unit = self.identity = None
        try:
            stack.close()
        finally:
            self.closed.emit()
        return True
