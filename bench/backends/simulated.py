"""A station's simulated twin, built in this process: the simulated table on a virtual CAN bus and the
simulated unit on a pty, reached by the bench's own drivers (``bench.sim``, imported only here)."""

from __future__ import annotations

import contextlib
from pathlib import Path

from bench.backends.base import Backend
from bench.power.operator import Ask
from bench.sim.station import SimulatedStation, default_memory
from bench.sim.table.connect import open_simulated_turntable
from bench.sim.unit.definition import load_unit
from bench.station.model import Station
from bench.turntable.table import Turntable
from bench.unit_interface.base import UnitDriverABC


class SimulatedBackend(Backend):
    def open_table(self, station: Station, can_log: Path | None, *, start: bool) -> Turntable:
        return open_simulated_turntable(station, can_log, start=start)

    def open_station(self, station: Station, stack: contextlib.ExitStack, *, sim_unit: Path | None,
                     can_log: Path | None, serial_log: Path | None, speed: float | None,
                     ask: Ask | None) -> tuple[Turntable, UnitDriverABC]:
        simulated = stack.enter_context(_simulated_station(station, sim_unit, speed))
        table = stack.enter_context(simulated.open_turntable(can_log))
        unit = simulated.open_unit(serial_log, ask)
        stack.callback(unit.shutdown)
        return table, unit

    def unit_port(self, station: Station, stack: contextlib.ExitStack, *, sim_unit: Path | None) -> str:
        return stack.enter_context(_simulated_station(station, sim_unit)).unit_url


def _simulated_station(station: Station, sim_unit: Path | None, speed: float | None = None) -> SimulatedStation:
    """The twin of ``station`` with its unit (or ``sim_unit``), which keeps its coefficients in its memory file."""
    assert station.simulation is not None
    definition = load_unit(sim_unit or station.simulation.unit)
    return SimulatedStation(station, definition, memory=default_memory(definition), speed=speed)
