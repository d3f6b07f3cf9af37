"""The one seam between hardware and simulation: a station file opened into a table and a unit.

As python-can's ``BACKENDS`` maps an interface name to the module and class that implement it, imported
only when a bus of that kind is opened, :data:`BACKENDS` maps ``"hardware"`` and ``"simulated"`` to the
:class:`~bench.backends.base.Backend` that opens a station of that kind. A station file with
``[simulation]`` is simulated, any other drives hardware, behind the very same drivers; the simulator
(``bench.sim``) is imported only when a simulated station is opened. The CLI, the GUI and the campaign
runner all open stations here.
"""

from __future__ import annotations

import contextlib
import importlib
from pathlib import Path

from bench.backends.base import Backend
from bench.power.operator import Ask
from bench.station.model import Station
from bench.turntable.table import Turntable
from bench.unit_interface.base import UnitDriverABC

BACKENDS: dict[str, tuple[str, str]] = {
    "hardware": ("bench.backends.hardware", "HardwareBackend"),
    "simulated": ("bench.backends.simulated", "SimulatedBackend"),
}
"""Backend name → (module, class), imported on first use."""


def backend_name(station: Station) -> str:
    """``"simulated"`` for a station file with ``[simulation]``, else ``"hardware"``."""
    return "hardware" if station.simulation is None else "simulated"


def backend(name: str) -> Backend:
    """The backend registered as ``name`` (its module imported now)."""
    module, cls = BACKENDS[name]
    return getattr(importlib.import_module(module), cls)()


def open_table(station: Station, can_log: Path | None = None, *, start: bool = True) -> Turntable:
    """The station's table alone (the unit is not needed): started unless ``start`` is False
    (then nothing on the bus changes state; see :meth:`Turntable.status`)."""
    return backend(backend_name(station)).open_table(station, can_log, start=start)


def open_station(station: Station, stack: contextlib.ExitStack, *, sim_unit: Path | None = None,
                 can_log: Path | None = None, serial_log: Path | None = None,
                 speed: float | None = None, ask: Ask | None = None) -> tuple[Turntable, UnitDriverABC]:
    """The station's table (started), then its unit (open, with the driver of its protocol), both closed by
    ``stack``. ``sim_unit``, ``speed``: another unit definition and pace for a simulated station; ``ask``:
    the operator's prompt for a unit whose power the operator switches (the console by default)."""
    return backend(backend_name(station)).open_station(station, stack, sim_unit=sim_unit, can_log=can_log,
                                                       serial_log=serial_log, speed=speed, ask=ask)


def unit_port(station: Station, stack: contextlib.ExitStack, *, sim_unit: Path | None = None) -> str:
    """The pyserial URL of the station's unit: the station file's port, or (a simulated station without
    one) the port of a simulated station started here and closed by ``stack``."""
    if station.unit.port is not None:
        return station.unit.port
    return backend(backend_name(station)).unit_port(station, stack, sim_unit=sim_unit)


__all__ = ["BACKENDS", "Backend", "backend", "backend_name", "open_station", "open_table", "unit_port"]
