"""The turntable over CAN: a CANopen master and CiA 402 axes, and the 3-axis API procedures use.

A station's table, hardware or its simulated twin, is opened by :func:`bench.backends.open_table`.
"""

from bench.turntable.connect import default_log_path
from bench.turntable.errors import SoftLimitError, TurntableFault
from bench.turntable.reference import ReferenceAttitude, reference_attitude
from bench.turntable.table import AxisReading, MoveResult, TableReading, Turntable

__all__ = ["AxisReading", "MoveResult", "ReferenceAttitude", "SoftLimitError", "TableReading", "Turntable",
           "TurntableFault", "default_log_path", "reference_attitude"]
