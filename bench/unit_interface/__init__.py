"""What every unit driver offers, whatever its protocol: the abstract base, the capabilities and how a procedure
asks for what it needs, the station file's ``[unit]`` and ``[power]`` tables, the NMEA sentences a unit may
speak. The drivers themselves are in :mod:`bench.sgunit` and :mod:`bench.unit_drivers`. See docs/units.md."""

from bench.unit_interface.capabilities import Capability, MissingCapability, require

__all__ = ["Capability", "MissingCapability", "require"]
