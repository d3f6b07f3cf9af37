"""The station file: which bus, which table, where it stands, how the unit sits on it.

Configuration only: a station file without ``[simulation]`` drives hardware, with it the same file drives
the simulated twin; :mod:`bench.backends` opens it. See ``fixtures/stations/README.md`` for every key.
"""

from bench.station.loader import DEFAULT_STATION, REPO_ROOT, load_station
from bench.station.model import (
    AXIS_NAMES, AxisConfig, CanConfig, Installation, Mount, ScheduledFault, Simulation, Site,
    Station, TurntableConfig, UnitLink,
)

__all__ = [
    "AXIS_NAMES", "AxisConfig", "CanConfig", "DEFAULT_STATION", "Installation", "Mount", "REPO_ROOT",
    "ScheduledFault", "Simulation", "Site", "Station", "TurntableConfig", "UnitLink", "load_station",
]
