"""Opening a session on a station: the one place that tells hardware from simulation."""

from __future__ import annotations

import datetime as dt
import uuid
from pathlib import Path

from bench.station import REPO_ROOT, Station
from bench.turntable.master import Master
from bench.turntable.pacing import Pacing
from bench.turntable.table import Turntable


def default_log_path(station: Station) -> Path:
    stamp = dt.datetime.now(dt.timezone.utc).strftime("%Y%m%dT%H%M%S.%fZ")
    return REPO_ROOT / "reports" / "can" / f"{station.name}-{stamp}.asc"


def open_turntable(station: Station, log_path: Path | None = None, *, start: bool = True,
                   simulation=None, channel: str | None = None, pacing: Pacing | None = None) -> Turntable:
    """Connect (and by default start and enable) the station's table, logging CAN to ``log_path``.

    A simulated station gets a fresh simulated table at home on a virtual channel of its own
    (the station's channel name plus a unique suffix), paced in lockstep with the master; or
    pass ``simulation`` (a :class:`~bench.sim.table.SimulatedTable`) and the virtual
    ``channel`` it listens on, to drive a simulated table someone else owns. Closing the
    turntable closes only a simulated table it created. ``pacing`` overrides the lockstep
    pacing of a simulated station (:meth:`Pacing.sampled` when a simulated unit paces it).
    """
    log_path = log_path or default_log_path(station)
    sim = station.simulation
    if sim is None:
        master = Master(station, Pacing.hardware(station.turntable.sync_period), log_path)
        table = Turntable(station, master)
    else:
        from bench.sim.table import SimulatedTable  # simulation code only for simulated stations

        owned = simulation is None
        channel = channel or f"{station.can.channel}-{uuid.uuid4().hex[:12]}"
        pacing = pacing or Pacing.simulated(station.turntable.sync_period, sim.speed)
        master = Master(station, pacing, log_path,
                        {"interface": "virtual", "channel": channel, "ignore_config": True})
        try:
            simulation = SimulatedTable(station, channel) if owned else simulation
        except Exception:
            master.close()
            raise
        table = Turntable(station, master, simulation, owns_simulation=owned)
    if start:
        try:
            table.start()
        except Exception:
            table.close()
            raise
    return table
