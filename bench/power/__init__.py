"""Switching the unit's power: a programmable supply over SCPI, or the operator (docs/units.md)."""

from bench.power.base import PowerCycle, PowerError, PowerSource
from bench.power.factory import open_power

__all__ = ["PowerCycle", "PowerError", "PowerSource", "open_power"]
