"""Connecting the CAN master to a station's table.

Which table a station has (hardware or a simulated twin) is decided in one place only,
:mod:`bench.backends`; this module connects the master on the bus it is given.
"""

from __future__ import annotations

import datetime as dt
from pathlib import Path

from bench.station import REPO_ROOT, Station
from bench.turntable.master import Master
from bench.turntable.pacing import Pacing
from bench.turntable.table import Turntable


def default_log_path(station: Station) -> Path:
    stamp = dt.datetime.now(dt.timezone.utc).strftime("%Y%m%dT%H%M%S.%fZ")
    return REPO_ROOT / "reports" / "can" / f"{station.name}-{stamp}.asc"


def connect_turntable(station: Station, log_path: Path | None = None, *, start: bool = True,
                      pacing: Pacing | None = None, bus_kwargs: dict[str, object] | None = None,
                      companion=None, owns_companion: bool = True) -> Turntable:
    """The master on ``bus_kwargs`` (default: the station's ``[can]``), paced by ``pacing`` (default: hardware),
    logging CAN to ``log_path``; started (NMT, configuration, enabled) unless ``start`` is False.
    ``companion``: something to close with the table (a simulated table), closed only if ``owns_companion``."""
    log_path = log_path or default_log_path(station)
    master = Master(station, pacing or Pacing.hardware(station.turntable.sync_period), log_path, bus_kwargs)
    table = Turntable(station, master, companion, owns_simulation=owns_companion)
    if start:
        try:
            table.start()
        except Exception as first:
            _close_after(table, first)
            raise
    return table


def _close_after(table: Turntable, first: Exception) -> None:
    """Close a table whose start failed: a second failure while closing is noted on ``first``, never raised over
    it (a close after a refused SDO write once reported "KeyError: '24640 not found in map'" instead)."""
    try:
        table.close()
    except Exception as second:
        first.add_note(f"closing the table after that also failed: {type(second).__name__}: {second}")
