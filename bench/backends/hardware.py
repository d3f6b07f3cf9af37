"""A station of real parts: the CAN master on the station's bus, the unit's driver on its serial port."""

from __future__ import annotations

import contextlib
from pathlib import Path

from bench.backends.base import Backend
from bench.checked_toml import ConfigError
from bench.power.operator import Ask
from bench.station.model import Station
from bench.turntable.connect import connect_turntable
from bench.turntable.table import Turntable
from bench.unit_interface.base import UnitDriverABC
from bench.unit_drivers.registry import open_unit


class HardwareBackend(Backend):
    def open_table(self, station: Station, can_log: Path | None, *, start: bool) -> Turntable:
        return connect_turntable(station, can_log, start=start)

    def open_station(self, station: Station, stack: contextlib.ExitStack, *, sim_unit: Path | None,
                     can_log: Path | None, serial_log: Path | None, speed: float | None,
                     ask: Ask | None) -> tuple[Turntable, UnitDriverABC]:
        port = self.unit_port(station, stack, sim_unit=sim_unit)
        table = stack.enter_context(connect_turntable(station, can_log))
        unit = open_unit(station.unit, url=port, record_to=serial_log, ask=ask, source=station.source)
        stack.callback(unit.shutdown)
        return table, unit

    def unit_port(self, station: Station, stack: contextlib.ExitStack, *, sim_unit: Path | None) -> str:
        if station.unit.port is None:
            raise ConfigError(station.source, "unit.port", "the unit's port (pyserial URL or device path) "
                              "for a command that talks to the unit")
        return station.unit.port
