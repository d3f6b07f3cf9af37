"""What can go wrong with the table, each error naming the axis and the cause."""

from __future__ import annotations

from bench.checked_toml import ConfigError
from bench.errors import BenchError


class SoftLimitError(ConfigError):
    """A command outside the station's soft limits, refused before any frame was sent."""

    def __init__(self, axis: str, what: str, limit: str, got: float) -> None:
        super().__init__(f"turntable.{axis}", what, limit, got)
        self.axis = axis


class TurntableFault(BenchError, RuntimeError):
    """The table was quick-stopped because of ``cause`` on ``axis`` (None: the bus as a whole); ``stop`` says what
    of that stop was confirmed (:meth:`bench.turntable.master.Master.stop_report`), None before the wait for it."""

    def __init__(self, axis: str | None, cause: str, station_time: float, stop: str | None = None) -> None:
        where = f"axis {axis}" if axis else "turntable bus"
        text = f"{where}: {cause} (station time {station_time:.3f} s)"
        super().__init__(f"{text}; {stop}" if stop else text)
        self.axis = axis
        self.cause = cause
        self.station_time = station_time
        self.stop = stop


class OtherMasterError(BenchError):
    """Another master is on the bus: the bench refused to start, before its first NMT or SYNC."""
