"""The unit drivers and their registry: which driver speaks to the unit (station file ``[unit] protocol``): the
binary SG driver of :mod:`bench.sgunit` or the NMEA-only driver here, each behind
:class:`bench.unit_interface.base.UnitDriverABC`. See docs/units.md."""
