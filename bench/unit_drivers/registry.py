"""The unit driver a station file names (``[unit] protocol``), as python-can's interface name picks a bus.

:func:`open_unit` is what the campaign runner and the CLI call: it opens the station's unit with the
driver of its protocol, its power source, and the recording, and gives every driver the same
interface (docs/units.md). A binary unit that sends nothing by default is told what to send.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from bench.checked_toml import ConfigError
from bench.power import PowerSource, open_power
from bench.power.operator import Ask
from bench.sgunit.driver import UnitDriver
from bench.unit_interface.base import UnitDriverABC
from bench.unit_interface.config import UnitConfig
from bench.unit_interface.capabilities import Capability
from bench.unit_drivers.nmea_driver import NmeaUnitDriver, nmea_capabilities

def _sg_binary(config: UnitConfig, url: str, record_to: Path | None, power: PowerSource | None) -> UnitDriver:
    driver = UnitDriver(url, config.baudrate, record_to=record_to).open()
    try:
        driver.ensure_streaming()
    except BaseException:
        driver.shutdown()
        raise
    return driver


def _nmea(config: UnitConfig, url: str, record_to: Path | None, power: PowerSource | None) -> NmeaUnitDriver:
    assert config.nmea is not None
    return NmeaUnitDriver(url, config.baudrate, config.nmea, power=power, record_to=record_to).open()


DRIVERS: dict[str, Callable[[UnitConfig, str, Path | None, PowerSource | None], UnitDriverABC]] = {
    "sg-binary": _sg_binary,
    "nmea": _nmea,
}


def capabilities(config: UnitConfig) -> frozenset[str]:
    """What the station's unit driver will be able to do, known from the station file alone: the runner
    checks a procedure's REQUIRES with it before anything is opened or moves."""
    if getattr(config, "protocol", "sg-binary") == "nmea" and config.nmea is not None:
        return nmea_capabilities(config.nmea, config.power.source != "none")
    return frozenset(Capability.ALL)


def open_unit(config: UnitConfig, *, url: str | None = None, record_to: Path | None = None, ask: Ask | None = None,
              power: PowerSource | None = None, source: str | Path = "station file") -> UnitDriverABC:
    """The opened driver of ``config.protocol`` on ``url`` (default the station's port). ``power``: a power
    source already open (a simulated station's); else the station's ``[power]`` is opened here, with
    ``ask`` as the operator prompt."""
    port = url or config.port
    if port is None:
        raise ConfigError(source, "unit.port", "the unit's port (pyserial URL or device path)")
    protocol = getattr(config, "protocol", "sg-binary")
    if protocol not in DRIVERS:
        raise ConfigError(source, "unit.protocol", f"one of {sorted(DRIVERS)}", protocol)
    if power is None and isinstance(config, UnitConfig) and protocol != "sg-binary":
        power = open_power(config.power, ask=ask, source=str(source))
    return DRIVERS[protocol](config, port, record_to, power)


def describe(unit: UnitDriverABC) -> dict[str, Any]:
    """What a record's snapshot says about the unit's driver: its protocol, power source, capabilities and
    (when it has them) its coefficients — the report names protocol and power source from it."""
    from bench.sgunit import calfile

    power = unit.power
    can_calibrate = Capability.CALIBRATION in unit.capabilities
    restart = "restart command" if Capability.RESTART_COMMAND in unit.capabilities else "none"
    return {"protocol": unit.protocol,
            "power_source": power.name if power is not None else restart,
            "power_description": power.description if power is not None else (
                "the unit's RESTART command (docs/sg-protocol.md)" if restart != "none" else "no power cycles"),
            "capabilities": sorted(unit.capabilities),
            "unit_calibration": calfile.to_dict(unit.read_calibration()) if can_calibrate else None}
