"""The bench's turntable driver on a simulated table (reached from :mod:`bench.station.open` only)."""

from __future__ import annotations

import uuid
from pathlib import Path

from bench.sim.pacing import lockstep
from bench.sim.table.table import SimulatedTable
from bench.sim.virtual_bus import INTERFACE
from bench.station import Station
from bench.turntable.connect import connect_turntable
from bench.turntable.pacing import Pacing
from bench.turntable.table import Turntable


def virtual_bus(channel: str) -> dict[str, object]:
    return {"interface": INTERFACE, "channel": channel, "ignore_config": True}


def open_simulated_turntable(station: Station, log_path: Path | None = None, *, start: bool = True,
                             simulation: SimulatedTable | None = None, channel: str | None = None,
                             pacing: Pacing | None = None) -> Turntable:
    """A fresh simulated table at home on a virtual channel of its own, paced in lockstep with the master;
    or ``simulation`` and the ``channel`` it listens on, a table someone else owns (not closed here)."""
    owned = simulation is None
    channel = channel or f"{station.can.channel}-{uuid.uuid4().hex[:12]}"
    if owned:
        simulation = SimulatedTable(station, channel)
    pacing = pacing or lockstep(station.turntable.sync_period, station.simulation.speed)
    try:
        return connect_turntable(station, log_path, start=start, pacing=pacing, bus_kwargs=virtual_bus(channel),
                                 companion=simulation, owns_companion=owned)
    except Exception:
        if owned:
            simulation.close()
        raise


__all__ = ["open_simulated_turntable", "virtual_bus"]
