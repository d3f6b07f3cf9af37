"""The power source a station's ``[power]`` table names."""

from __future__ import annotations

from bench.checked_toml import ConfigError
from bench.power.base import PowerSource
from bench.power.operator import Ask, OperatorPower, console_ask
from bench.unit_interface.config import PowerConfig


def open_power(config: PowerConfig, *, ask: Ask | None = None, source: str = "station file") -> PowerSource | None:
    """None for ``source = "none"``; ``ask`` is the front end's operator prompt (default: the console)."""
    if config.source == "none":
        return None
    if config.source == "operator":
        return OperatorPower(config, ask or console_ask())
    if config.source == "scpi":
        from bench.power.scpi import ScpiSupply  # pyvisa only for a station that has a supply

        return ScpiSupply(config)
    raise ConfigError(source, "power.source", "'none', 'scpi' or 'operator'", config.source)
