"""What the station panel shows, as one picklable snapshot of the drivers' cached state.

The idle station is read in the GUI's process; a campaign's station lives in the campaign's child
process, which sends these snapshots over its pipe. Taking one never waits on the bus: the axes'
last TPDO samples, the master's cycle count and fault, the parser's counts.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

from bench.sgunit.parser import ParserStats
from bench.turntable.table import TableReading


@dataclass(frozen=True)
class StationView:
    can: str
    """The bus as "interface channel"."""
    sync_cycles: int
    station_time_s: float
    fault: str | None
    fault_axis: str | None
    reading: TableReading
    """Each axis's state (a CiA 402 power state name), angle, rate, statusword."""
    unit_stats: ParserStats

    @classmethod
    def of(cls, table: Any, unit: Any) -> StationView:
        master = table.master
        fault = master.fault
        return cls(f"{table.station.can.interface} {table.station.can.channel}", master.completed, master.time,
                   str(fault) if fault else None, getattr(fault, "axis", None), table.read(), copy.copy(unit.stats))
