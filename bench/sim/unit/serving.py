"""The simulated unit on its line as the station file describes it: the server of its protocol (binary
SG or NMEA-only) and, for ``[power] source = "scpi"``, a simulated SCPI supply wired to its power input.

:meth:`ServedUnit.open_unit` gives the bench's driver for it through the same registry as hardware
(bench/unit_interface, bench/unit_drivers), with the simulated supply's resource (or the operator's switch) in place.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from bench.power.operator import Ask, OperatorPower, console_ask
from bench.sim.unit.core_interface import UnitCore
from bench.sim.unit.nmea_server import NmeaSerialServer
from bench.sim.unit.power_supply import SimulatedScpiSupply
from bench.sim.unit.serial_server import SerialServer
from bench.unit_interface.config import UnitLink
from bench.unit_interface.config import PowerConfig, UnitConfig
from bench.unit_drivers.registry import open_unit


class ServedUnit:
    def __init__(self, core: UnitCore, config: UnitLink, *, transport: str = "pty", speed: float | None = None,
                 port: int = 0) -> None:
        self.config = config if isinstance(config, UnitConfig) else UnitConfig(config.port, config.baudrate)
        power = self.config.power
        self.server: SerialServer
        if self.config.protocol == "nmea":
            assert self.config.nmea is not None
            self.server = NmeaSerialServer(core, self.config.nmea, baudrate=config.baudrate, transport=transport,
                                           speed=speed, port=port)
        else:
            self.server = SerialServer(core, transport=transport, baudrate=config.baudrate, speed=speed, port=port)
        self.supply = SimulatedScpiSupply(self._wire) if power.source == "scpi" else None

    def _wire(self, channel: int, on: bool) -> None:
        if channel == self.config.power.channel:
            self.set_power(on)

    def set_power(self, on: bool) -> None:
        """The unit's power input (only the NMEA-only unit has no other way to restart)."""
        setter = getattr(self.server, "set_power", None)
        if setter is None:
            raise RuntimeError("the simulated binary unit restarts by command; its power is not wired")
        setter(on)

    def start(self) -> str:
        url = self.server.start()
        if self.supply is not None:
            self.supply.start()
        return url

    @property
    def power(self) -> PowerConfig:
        """The station's power table, with the simulated supply's resource."""
        power = self.config.power
        if self.supply is not None:
            power = dataclasses.replace(power, resource=self.supply.resource)
        return power

    def open_unit(self, record_to: Path | None = None, ask: Ask | None = None) -> Any:
        config = dataclasses.replace(self.config, power=self.power)
        power = None
        if config.power.source == "operator":
            power = OperatorPower(config.power, ask or console_ask(), switch=self.set_power)
        return open_unit(config, url=self.server.url, record_to=record_to, power=power)

    def stop(self) -> None:
        self.server.stop()
        if self.supply is not None:
            self.supply.stop()
