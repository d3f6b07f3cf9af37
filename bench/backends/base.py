"""What a backend does: open a station's table and unit, hardware or simulated, behind the same drivers."""

from __future__ import annotations

import contextlib
from abc import ABC, abstractmethod
from pathlib import Path

from bench.power.operator import Ask
from bench.station.model import Station
from bench.turntable.table import Turntable
from bench.unit_interface.base import UnitDriverABC


class Backend(ABC):
    """One kind of station (see :data:`bench.backends.BACKENDS`)."""

    @abstractmethod
    def open_table(self, station: Station, can_log: Path | None, *, start: bool) -> Turntable:
        """The station's table alone, started unless ``start`` is False."""

    @abstractmethod
    def open_station(self, station: Station, stack: contextlib.ExitStack, *, sim_unit: Path | None,
                     can_log: Path | None, serial_log: Path | None, speed: float | None,
                     ask: Ask | None) -> tuple[Turntable, UnitDriverABC]:
        """The table (started) and the unit (open), both closed by ``stack``."""

    @abstractmethod
    def unit_port(self, station: Station, stack: contextlib.ExitStack, *, sim_unit: Path | None) -> str:
        """The unit's pyserial URL for a station file that names no port."""
