"""The simulated turntable: CiA 402 drives on a virtual CAN bus, moving like a real table.

See :class:`bench.sim.table.table.SimulatedTable` for the interface the simulated unit uses.
"""

from bench.sim.table.drive import INJECTABLE, SimulatedDrive
from bench.sim.table.table import HISTORY_SECONDS, INTERNAL_PERIOD, SimulatedTable

__all__ = ["HISTORY_SECONDS", "INJECTABLE", "INTERNAL_PERIOD", "SimulatedDrive", "SimulatedTable"]
