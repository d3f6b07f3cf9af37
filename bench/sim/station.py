"""A whole simulated station: the simulated table on a CAN bus and the simulated unit on it, one clock.

The table runs on its simulated clock, advanced by the master's SYNC (lockstep) or, when no
master paces it, by the unit. The unit needs the table's true motion over each block it
simulates, so it waits for the table to get there; the table, in turn, may run at most
``LEAD_S`` ahead of the unit (its history holds 30 s). With the unit served unthrottled, the
bench's serial reader therefore paces the whole station: nothing queues up, and the bench
sees one consistent station time on both links.
"""

from __future__ import annotations

import math
import threading
import time
import uuid
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from bench.sgunit.driver import UnitDriver
from bench.sim.table import SimulatedTable
from bench.sim.unit.core import SimulatedUnitCore
from bench.sim.unit.definition import UnitDefinition, load_unit
from bench.sim.unit.motion import Site, increments_from_attitudes
from bench.sim.unit.serial_server import SerialServer
from bench.station import Station
from bench.turntable.connect import open_turntable
from bench.turntable.table import Turntable

LEAD_S = 2.0
"""Longest the table may run ahead of the unit, simulated s."""

MASTER_IDLE_S = 0.2
"""Wall seconds without a SYNC-driven advance after which the unit advances the table itself."""


class TableMotion:
    """The unit's true motion, read from the simulated table, with the two clocks kept together."""

    def __init__(self, table: SimulatedTable) -> None:
        self.table = table
        self.unit_time = 0.0
        self.closed = False
        self._cond = threading.Condition()
        self._last_external = -math.inf
        self._advancing = threading.local()
        table.clock.subscribe(self._on_advance)
        table.pace_gate = self._gate

    def body_to_ned(self, times: np.ndarray) -> Rotation:
        return self.table.body_to_ned(times)

    def increments(self, site: Site, t0: float, n: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
        end = t0 + n * dt
        self._catch_up(end)
        increments = increments_from_attitudes(self.table.body_to_ned(t0 + dt * np.arange(n + 1)), site, dt)
        with self._cond:
            self.unit_time = end
            self._cond.notify_all()
        return increments

    def close(self) -> None:
        with self._cond:
            self.closed = True
            self._cond.notify_all()

    def _catch_up(self, t: float) -> None:
        """Wait for the master to bring the table to ``t``; advance it ourselves if nobody does."""
        with self._cond:
            while self.table.clock.now < t - 1e-9 and not self.closed:
                if time.monotonic() - self._last_external > MASTER_IDLE_S:
                    break
                self._cond.wait(0.01)
        if self.table.clock.now < t - 1e-9:
            self._advancing.active = True
            try:
                self.table.advance_at_least(t)
            finally:
                self._advancing.active = False

    def _on_advance(self, t0: float, t1: float) -> None:
        if not getattr(self._advancing, "active", False):
            self._last_external = time.monotonic()
        with self._cond:
            self._cond.notify_all()

    def _gate(self, target: float) -> None:
        """Called by the table before a SYNC advance (outside its lock): hold it near the unit."""
        with self._cond:
            while not self.closed and target - self.unit_time > LEAD_S:
                self._cond.wait(0.05)


class SimulatedStation:
    """The simulated table and unit of a ``[simulation]`` station, ready for the bench's drivers."""

    def __init__(self, station: Station, unit: UnitDefinition | None = None, *, memory: Path | None = None,
                 transport: str = "pty", port: int = 0, speed: float | None = None) -> None:
        sim = station.simulation
        if sim is None:
            raise ValueError(f"{station.source}: no [simulation] section, this station drives hardware")
        self.station = station
        self.channel = f"{station.can.channel}-{uuid.uuid4().hex[:12]}"
        self.table = SimulatedTable(station, self.channel)
        self.motion = TableMotion(self.table)
        definition = unit or load_unit(sim.unit)
        site = Site(station.site.latitude, station.site.gravity)
        self.core = SimulatedUnitCore(definition, site, self.motion, seed=sim.seed, memory=memory)
        pace = speed if speed is not None else (sim.speed or None)
        self.server = SerialServer(self.core, transport=transport, baudrate=station.unit.baudrate, speed=pace,
                                   port=port)
        self.unit_url = self.server.start()

    def open_turntable(self, log_path: Path | None = None, *, start: bool = True) -> Turntable:
        """The bench's turntable driver on this station's CAN channel."""
        return open_turntable(self.station, log_path, start=start, simulation=self.table, channel=self.channel)

    def open_unit(self, record_to: Path | None = None) -> UnitDriver:
        """The bench's unit driver on this station's serial port (opened)."""
        return UnitDriver(self.unit_url, self.station.unit.baudrate, record_to=record_to).open()

    def close(self) -> None:
        self.motion.close()
        self.server.stop()
        self.table.close()

    def __enter__(self) -> "SimulatedStation":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
