"""What the simulation-only commands (``bench sim serve``, ``bench simulate``) use, reached through
:func:`bench.station.open.simulation_commands`: the seam stays the only importer of ``bench.sim``."""

from bench.sim.serve import ServedStation
from bench.sim.station import default_memory
from bench.sim.unit.definition import load_unit
from bench.sim.unit.static_run import Tumble, alignment_seconds, simulate

__all__ = ["ServedStation", "Tumble", "alignment_seconds", "default_memory", "load_unit", "simulate"]
