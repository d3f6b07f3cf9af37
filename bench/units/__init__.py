"""The unit-driver seam: which driver speaks to the unit (station file ``[unit] protocol``), what it can do
(capabilities), and how a procedure asks for what it needs. See docs/units.md."""

from bench.units.capabilities import Capability, MissingCapability, require

__all__ = ["Capability", "MissingCapability", "require"]
