"""The station file: which bus, which table, where it stands, how the unit sits on it.

A station file without ``[simulation]`` drives hardware; with it, the same file drives
the simulated twin. See ``fixtures/stations/README.md`` for every key.
"""

from bench.station.loader import DEFAULT_STATION, REPO_ROOT, load_station
from bench.station.model import (
    AXIS_NAMES, AxisConfig, CanConfig, Installation, Mount, ScheduledFault, Simulation, Site,
    Station, TurntableConfig, UnitLink,
)

__all__ = [
    "AXIS_NAMES", "AxisConfig", "CanConfig", "DEFAULT_STATION", "Installation", "Mount", "REPO_ROOT",
    "ScheduledFault", "Simulation", "Site", "Station", "TurntableConfig", "UnitLink", "load_station",
    "open_station", "open_table", "unit_port",
]

_SEAM = ("open_station", "open_table", "unit_port")


def __getattr__(name: str):
    """The seam (:mod:`bench.station.open`) on first use: it imports the drivers, which import this package."""
    if name in _SEAM:
        from bench.station import open as seam

        return getattr(seam, name)
    raise AttributeError(f"module 'bench.station' has no attribute {name!r}")
