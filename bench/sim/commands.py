"""What the simulation-only commands (``bench sim serve``, ``bench simulate``) use: the one module of
``bench.sim`` the CLI imports (docs/architecture.md)."""

from bench.sim.serve import ServedStation
from bench.sim.station import default_memory
from bench.sim.unit.definition import load_unit
from bench.sim.unit.static_run import Tumble, alignment_seconds, simulate

__all__ = ["ServedStation", "Tumble", "alignment_seconds", "default_memory", "load_unit", "simulate"]
