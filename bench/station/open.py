"""The one seam between hardware and simulation: a station file opened into a table and a unit.

Like python-can's interface registry, this is the only code outside ``bench/sim`` that imports the
simulation: a station with ``[simulation]`` gets its simulated twin (built in this process), any
other station its hardware, behind the very same drivers. The CLI, the GUI and the campaign runner
all open stations here.
"""

from __future__ import annotations

import contextlib
from pathlib import Path
from types import ModuleType

from bench.config import ConfigError
from bench.sgunit.driver import UnitDriver
from bench.station.model import Station
from bench.turntable.connect import connect_turntable
from bench.turntable.table import Turntable
from bench.power.operator import Ask
from bench.units.registry import open_unit


def open_table(station: Station, can_log: Path | None = None, *, start: bool = True) -> Turntable:
    """The station's table alone (the unit is not needed): started unless ``start`` is False
    (then nothing on the bus changes state; see :meth:`Turntable.status`)."""
    if station.simulation is None:
        return connect_turntable(station, can_log, start=start)
    from bench.sim.table.connect import open_simulated_turntable

    return open_simulated_turntable(station, can_log, start=start)


def open_station(station: Station, stack: contextlib.ExitStack, *, sim_unit: Path | None = None,
                 can_log: Path | None = None, serial_log: Path | None = None,
                 speed: float | None = None, ask: Ask | None = None) -> tuple[Turntable, UnitDriver]:
    """The station's table (started), then its unit (open, with the driver of its protocol), both closed
    by ``stack``. A simulated station is built in-process (``sim_unit``: another unit definition;
    ``speed``: its pace, x real time, default the station file's). ``ask``: the operator's prompt for a
    unit whose power the operator switches (the CLI's console by default, a dialog in the GUI)."""
    if station.simulation is not None:
        from bench.sim.station import SimulatedStation, default_memory
        from bench.sim.unit.definition import load_unit

        definition = load_unit(sim_unit or station.simulation.unit)
        simulated = stack.enter_context(SimulatedStation(station, definition, memory=default_memory(definition),
                                                         speed=speed))
        table = stack.enter_context(simulated.open_turntable(can_log))
        unit = simulated.open_unit(serial_log, ask)
    else:
        port = unit_port(station, stack)
        table = stack.enter_context(connect_turntable(station, can_log))
        unit = open_unit(station.unit, url=port, record_to=serial_log, ask=ask, source=station.source)
    stack.callback(unit.shutdown)
    return table, unit


def unit_port(station: Station, stack: contextlib.ExitStack, *, sim_unit: Path | None = None) -> str:
    """The pyserial URL of the station's unit; a simulated station without a port is started here
    (closed by ``stack``), its unit keeping its coefficients in its memory file."""
    if station.unit.port is not None:
        return station.unit.port
    if station.simulation is None:
        raise ConfigError(station.source, "unit.port", "the unit's port (pyserial URL or device path) "
                          "for a command that talks to the unit")
    from bench.sim.station import SimulatedStation, default_memory
    from bench.sim.unit.definition import load_unit

    definition = load_unit(sim_unit or station.simulation.unit)
    return stack.enter_context(SimulatedStation(station, definition, memory=default_memory(definition))).unit_url


def simulation_commands() -> ModuleType:
    """The simulation's own commands (``bench sim serve``, ``bench simulate``): :mod:`bench.sim.commands`."""
    from bench.sim import commands

    return commands
