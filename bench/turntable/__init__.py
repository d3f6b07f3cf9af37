"""The turntable over CAN: a CANopen master and CiA 402 axes, and the 3-axis API procedures use.

``open_turntable(station)`` picks the hardware bus or the simulated twin from the station file.
"""

from bench.turntable.connect import default_log_path, open_turntable
from bench.turntable.errors import SoftLimitError, TurntableFault
from bench.turntable.reference import ReferenceAttitude, reference_attitude
from bench.turntable.table import AxisReading, MoveResult, TableReading, Turntable

__all__ = ["AxisReading", "MoveResult", "ReferenceAttitude", "SoftLimitError", "TableReading", "Turntable",
           "TurntableFault", "default_log_path", "open_turntable", "reference_attitude"]
